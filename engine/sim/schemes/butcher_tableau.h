#pragma once
// Explicit Runge–Kutta schemes as Butcher tableaux, shared by first-order (smoke_kind.cpp) and
// second-order (second_order_step.h) motion. Stage s of a step of length h from (t₀, y₀) is
//   Y_s = y₀ + h Σ_{j<s} a_sj K_j at time t₀ + c_s h,  K_s = f(Y_s, t₀ + c_s h),
// and the step ends at y₁ = y₀ + h Σ_s b_s K_s. Coefficients are double so that double-precision
// measurements see the scheme's true order; float code casts them once.
namespace windfx {

template <int Stages>
struct ButcherTableau {
    static constexpr int kStages = Stages;
    double a[Stages][Stages];
    double b[Stages];
    double c[Stages];
};

// Forward Euler: first order.
inline constexpr ButcherTableau<1> kForwardEulerTableau{{{0}}, {1}, {0}};
// Explicit midpoint: second order.
inline constexpr ButcherTableau<2> kMidpointTableau{{{0, 0}, {0.5, 0}}, {0, 1}, {0, 0.5}};
// Kutta's third-order method.
inline constexpr ButcherTableau<3> kKutta3Tableau{
    {{0, 0, 0}, {0.5, 0, 0}, {-1, 2, 0}}, {1.0 / 6, 4.0 / 6, 1.0 / 6}, {0, 0.5, 1}};
// The classical fourth-order method.
inline constexpr ButcherTableau<4> kClassic4Tableau{{{0, 0, 0, 0}, {0.5, 0, 0, 0}, {0, 0.5, 0, 0}, {0, 0, 1, 0}},
                                                    {1.0 / 6, 2.0 / 6, 2.0 / 6, 1.0 / 6},
                                                    {0, 0.5, 0.5, 1}};

}  // namespace windfx
