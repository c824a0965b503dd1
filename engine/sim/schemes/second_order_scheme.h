#pragma once
// Time-integration schemes for second-order motion dx/dt = v, dv/dt = a(x, v, t), all from the
// lecture notes (../shared/seed, "Second Order Particle Motion" onwards). Each is one formula in
// second_order_step.h; what each does on the notes' test equations is measured by
// scheme_measurement.h and documented in docs/INTEGRATORS.md.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace windfx {

enum class SecondOrderScheme {
    ForwardEuler,               // x += Δt v₀, v += Δt a₀
    SymplecticEuler,            // v += Δt a₀, then x += Δt v₁
    StaggeredSymplecticEuler,   // leapfrog: v at half steps, half kicks at frame start and end
    CommonExplicit,             // x += Δt v₀ + ½Δt² a₀, v += Δt a₀: unstable on springs
    RK3,                        // Kutta's third-order method on (x, v)
    RK4,                        // classical fourth-order Runge–Kutta on (x, v)
    BackwardEuler,              // x₁ = x₀ + Δt v₁, v₁ = v₀ + Δt a(x₁, v₁): implicit
    Trapezoidal,                // Newmark β = ¼, γ = ½: implicit
    ImplicitCompromise,         // trapezoidal in x, backward Euler in v, a at the midpoint
    CentralDifferencing,        // Newmark β = 0, γ = ½: implicit in v only
    StaggeredImplicitExplicit,  // staggered, backward Euler in v
    Newmark,                    // the general family with the preset's β and γ
};

/// Newmark's parameters: x₁ = x₀ + Δt v₀ + ½Δt²[(1−2β)a₀ + 2βa₁], v₁ = v₀ + Δt[(1−γ)a₀ + γa₁].
struct NewmarkParameters {
    double beta = 0.25;
    double gamma = 0.5;
};

/// A scheme with its parameters: what a preset's `integrator` (and newmark_beta/gamma) selects.
struct SecondOrderMethod {
    SecondOrderScheme scheme = SecondOrderScheme::StaggeredSymplecticEuler;
    NewmarkParameters newmark;  // read only for SecondOrderScheme::Newmark

    /// The Newmark parameters this method uses when it is a member of the family.
    std::optional<NewmarkParameters> newmarkForm() const;
    /// Velocity is kept at half steps between the frame times.
    bool staggered() const;
    /// Needs a solve for the new acceleration; `positionImplicit` when the solve also moves x.
    bool implicit() const;
    bool positionImplicit() const;
};

std::string_view secondOrderSchemeName(SecondOrderScheme scheme);
std::optional<SecondOrderScheme> secondOrderSchemeFromName(std::string_view name);
std::vector<std::string> secondOrderSchemeNames();
/// All twelve, in the notes' order.
const std::vector<SecondOrderScheme>& allSecondOrderSchemes();

}  // namespace windfx
