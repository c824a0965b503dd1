#pragma once
// Measures what every second-order scheme does on the notes' test equations, by running the
// scheme's own step code (second_order_step.h, in double precision) — never by quoting theory:
//
// - order of accuracy in x and v from the errors against the exact solution at Δt, Δt/2, Δt/4
//   (constant acceleration, the undamped spring and a damped spring);
// - stability limits by bisection on Δt: a spring is stable while the spectral radius of the
//   measured one-step map (x, v) → (x', v') is at most 1; damping is monotone while the
//   measured one-step factor v'/v stays in [0, 1] and stable while |v'/v| ≤ 1;
// - the amplitude change per period of the undamped spring at 64 steps per period.
//
// For the staggered schemes the one-step map is a step in the middle of a frame (the kick
// ½(Δt + Δt) and the drift), the map a long run repeats.
#include <optional>
#include <string>

#include "engine/sim/schemes/second_order_scheme.h"

namespace windfx {

/// Limits in the notes' dimensionless units. nullopt: no limit up to Δt·rate = 10³
/// (unconditional); 0: already failing at the smallest step tried, 10⁻³ (never).
struct SchemeLimits {
    std::optional<double> springStability;   // Δt·√K
    std::optional<double> dampingMonotone;   // Δt·D
    std::optional<double> dampingStability;  // Δt·D
};

struct AccuracyMeasurement {
    std::optional<double> orderX, orderV;  // nullopt when the error is at rounding level
    bool exactX = false, exactV = false;   // error below 1e-12 (relative) at every Δt
    double errorX = 0.0, errorV = 0.0;     // at the finest Δt
};

struct SchemeMeasurement {
    SecondOrderMethod method;
    AccuracyMeasurement constantAcceleration;  // a = g
    AccuracyMeasurement spring;                // a = −Kx
    AccuracyMeasurement dampedSpring;          // a = −Kx − Dv with D = ½√K (under-damped)
    SchemeLimits limits;
    double springAmplitudeChangePerPeriod = 0.0;  // relative, at Δt·√K = 2π/64
};

SchemeLimits measureLimits(const SecondOrderMethod& method);
SchemeMeasurement measureScheme(const SecondOrderMethod& method);

/// The smallest and largest Δt·rate the limit searches try.
inline constexpr double kSmallestLimitTried = 1e-3;
inline constexpr double kLargestLimitTried = 1e3;

}  // namespace windfx
