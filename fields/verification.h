#pragma once
// Proof that a wind is incompressible and respects its obstacles, measured, not assumed.
// verifyWind samples a field over a box on an N³ lattice and reports
//  - |∇·u| from the analytic Jacobian (its trace), max and mean;
//  - |∇·u| from second-order central differences of u with step δ, max and mean, and the
//    observed order of that finite-difference divergence as δ halves. For a divergence-free
//    field it is pure truncation error, O(δ²), so the order is about 2; a compressible field's
//    finite-difference divergence converges to its true divergence instead (order about 0);
//  - max |u·n| on every obstacle surface, relative to the mean speed.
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
    double normalFlow = 1e-6;          // max |u·n| / mean |u| on obstacle surfaces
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
    int surfaceSamples = 0;
    double normalFlowMax = 0.0;  // max |u·n| / mean speed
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

VerifyReport verifyWind(const WindField& wind, const VerifyOptions& options);

}  // namespace windfx
