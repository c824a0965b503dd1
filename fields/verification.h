#pragma once
// Proof that a wind is incompressible and respects its obstacles, measured, not assumed.
// verifyWind samples a field over a box on an N³ lattice and reports
//  - |∇·u| from the analytic Jacobian (its trace), max and mean;
//  - |∇·u| from second-order central differences of u with step δ, max and mean, and the
//    observed order of that finite-difference divergence as δ halves. For a divergence-free
//    field it is pure truncation error, O(δ²), so the order is about 2; a compressible field's
//    finite-difference divergence converges to its true divergence instead (order about 0);
//  - the same finite-difference divergence at the lattice points where it is largest, at δ, δ/2
//    and δ/4: the smallest of their local orders. A mean hides a jump or a kink in one corner
//    of the box (the difference there does not shrink as δ halves); the worst points do not;
//  - max |u·n| on every obstacle surface, relative to the mean speed;
//  - for a WindField, the obstacles' speed-up, the fastest wind with the obstacles over the
//    fastest without them (the same lattice, the same time: the obstacles deflect the wind and
//    must not make it), and the largest wind inside a solid (zero for still obstacles).
// Divergences are normalised by the mean |∇×u| over the lattice (by mean |u| / (domain size)
// where the wind has no curl, as a uniform flow), so the figures are dimensionless.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fields/wind_field.h"

namespace windfx {

struct VerifyOptions {
    Vec3d min{-5.0, -5.0, 0.0}, max{5.0, 5.0, 5.0};  // m, the box sampled
    double time = 0.0;                               // s
    int resolution = 32;                             // lattice points per axis
};

/// Pass/fail tolerances, stated so a report can quote them.
struct VerifyTolerances {
    double analyticDivergence = 1e-6;  // max |∇·u| / mean |∇×u|, analytic
    double minimumOrder = 1.5;         // observed order of the finite-difference divergence
    // The least order at the worst points. There a difference may straddle the edge of a ramp
    // (Bridson's ramp is C², so the wind's second derivatives jump there and the difference
    // converges at first order); a kink in the wind gives 0, a jump −1, a compressible field 0.
    double minimumLocalOrder = 0.5;
    double normalFlow = 1e-6;                // max |u·n| / mean |u| on obstacle surfaces
    double maximumSpeedUp = 2.5;             // fastest |u| with the obstacles / fastest without
    double interiorWind = 1e-6;              // max |u − the solid's own| inside a solid / fastest without obstacles
    static constexpr int kWorstPoints = 16;  // where the local finite-difference order is checked
};

struct VerifyReport {
    int samples = 0;          // lattice points in the air
    double meanCurl = 0.0;    // 1/s
    double meanSpeed = 0.0;   // m/s
    double normaliser = 0.0;  // 1/s, what divergences are divided by
    double analyticMax = 0.0, analyticMean = 0.0;
    double step = 0.0;                 // m, the finite-difference step δ
    double fdMax = 0.0, fdMean = 0.0;  // at δ
    double fdMeanHalf = 0.0;           // at δ/2
    std::optional<double> order;       // empty when the differences are exact (≤ 1e-12)
    // The least local order over the points of largest finite-difference divergence, from the
    // differences at δ/2 and δ/4, and where it is; empty when every difference is at rounding.
    std::optional<double> worstLocalOrder;
    Vec3d worstLocalAt{0.0, 0.0, 0.0};
    int surfaceSamples = 0;
    double normalFlowMax = 0.0;  // max |u·n| / mean speed
    // The obstacles' effect (WindField only; speedUp stays empty for a bare sampler).
    std::optional<double> speedUp;   // fastest with / fastest without
    double fastest = 0.0;            // m/s, with the obstacles, over the air
    Vec3d fastestAt{0.0, 0.0, 0.0};  // m
    double freeFastest = 0.0;        // m/s, without them, over the whole lattice
    int interiorSamples = 0;         // lattice points inside solids
    double interiorMax = 0.0;        // m/s, the largest wind there relative to the solid's own
    Vec3d interiorAt{0.0, 0.0, 0.0};
    VerifyTolerances tolerances;
    std::vector<std::string> failures;  // one line per failed check; empty = passed

    bool passed() const { return failures.empty(); }
};

/// Any velocity field with its Jacobian, for verification (tests feed deliberately wrong ones).
using VelocitySampler = std::function<WindSample(const Vec3d& x)>;

/// Verifies `sampler` over the box; `obstacles` give the surfaces to check and the solid
/// regions to leave out of the lattice.
VerifyReport verifyWind(const VelocitySampler& sampler, const std::vector<Obstacle>& obstacles,
                        const VerifyOptions& options, double smallestFeature);

/// The obstacles' effect on the wind over the box's N³ lattice at one time.
struct ObstacleEffect {
    double fastest = 0.0;  // m/s, with the obstacles, over the lattice points in the air
    Vec3d fastestAt{0.0, 0.0, 0.0};
    double freeFastest = 0.0;  // m/s, the same terms without obstacles, over every lattice point
    int interiorSamples = 0;   // lattice points inside a solid
    double interiorMax = 0.0;  // m/s
    Vec3d interiorAt{0.0, 0.0, 0.0};

    double speedUp() const { return freeFastest > 0.0 ? fastest / freeFastest : 0.0; }
};

ObstacleEffect measureObstacleEffect(const WindField& wind, const VerifyOptions& options);

VerifyReport verifyWind(const WindField& wind, const VerifyOptions& options);

}  // namespace windfx
