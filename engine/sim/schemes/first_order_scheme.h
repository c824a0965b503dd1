#pragma once
// Time-integration schemes for first-order motion dx/dt = f(x, t). Chosen at run time once,
// then dispatched into a compile-time loop (see smoke_kind.cpp).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace windfx {

enum class FirstOrderScheme {
    Euler,  // forward Euler: x += Δt f(x, t). First order.
    RK2,    // explicit midpoint: x += Δt f(x + ½Δt f(x,t), t + ½Δt). Second order.
    RK3,    // Kutta's third-order method.
    RK4,    // the classical fourth-order Runge–Kutta method.
};

std::string_view firstOrderSchemeName(FirstOrderScheme scheme);
std::optional<FirstOrderScheme> firstOrderSchemeFromName(std::string_view name);
std::vector<std::string> firstOrderSchemeNames();

}  // namespace windfx
