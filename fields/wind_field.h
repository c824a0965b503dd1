#pragma once
// The wind: u(x,t) = ∇×ψ, ψ = A(x) · Σ_k w_k(t) m_k(x) ψ_k(x,t), where each term k is a
// primitive potential ψ_k with a time window w_k (time_window.h) and an optional region mask m_k
// (region_mask.h), and A is the product of the obstacles' distance ramps (obstacles.h). Every
// factor is a scalar, so the sum stays a vector potential and the wind is divergence-free by
// construction. The primitive set is closed (a std::variant) and dispatched once per block of
// points, not once per point.
//
// Near each obstacle the summed potential is re-centred by a gradient before A multiplies it
// (obstacle_gauge.h), so the wind does not depend on where a primitive's potential has its zero.
//
// The ground (one plane z = h per wind) is met by images rather than by a ramp, because a ramp
// across an infinite plane turns aside every flux that meets it, however far away: a roll
// vortex along the ground has a potential that grows like ln ρ, and ∇A × ψ grew with it into a
// jet of ten times the breeze metres from the vortex. Mirroring in the plane, x' = M x with
// M = diag(1, 1, −1) about z = h, maps a potential to its image ψ'(x) = −M ψ(M x), whose wind is
// M u(M x): the sum ψ + ψ' has no tangential part on the plane, so no wind crosses it, and its
// speed is never more than twice the primitive's own. Each kind meets the ground as it should:
//  - vortices, rings and dust devils get their image (the image vortex of a vortex near a wall
//    is the textbook solution). A vortex or column that crosses the ground is first cut at it
//    (AxialCut, axisymmetric_potential.h: its profile fades out over one core radius below the
//    plane), so an upright vortex and its image add up to the vortex itself, and a tilted one
//    to the vortex above the ground and its reflection;
//  - a uniform flow blows along the ground: its vertical part, which would have to come out of
//    the ground, is dropped (ψ = ½ U_h × (x − o), o on the ground, already has no tangential
//    part there). With curl noise it is multiplied by the ground's ramp over its `influence`,
//    the layer of still air at the ground; noise is bounded and zero-mean, so the flux its ramp
//    turns aside stays small;
//  - below the ground the wind is zero.
//
// Preset table [wind] holds arrays of tables, one per primitive or obstacle:
//   [[wind.uniform]]      uniform flow with gusts     (fields/uniform_flow.h)
//   [[wind.curl_noise]]   curl noise                  (fields/curl_noise.h)
//   [[wind.vortex]]       line vortex                 (fields/line_vortex.h)
//   [[wind.vortex_ring]]  vortex ring                 (fields/vortex_ring.h)
//   [[wind.dust_devil]]   dust-devil column           (fields/dust_devil.h)
//   [[wind.obstacle]]     sphere, box, ground, level set (fields/obstacles.h)
// Every primitive table also takes start, end, fade (time_window.h) and a `bounds` table
// (region_mask.h). With no primitive at all the air is still (u = 0).
#include <Eigen/Core>
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/vec3.h"
#include "fields/curl_noise.h"
#include "fields/dust_devil.h"
#include "fields/line_vortex.h"
#include "fields/obstacle_gauge.h"
#include "fields/obstacles.h"
#include "fields/region_mask.h"
#include "fields/time_window.h"
#include "fields/uniform_flow.h"
#include "fields/vortex_ring.h"

namespace windfx {

class PresetTable;

using WindPrimitive = std::variant<UniformFlow, CurlNoise, LineVortex, VortexRing, DustDevil>;

/// One primitive with when and where it acts.
struct WindTerm {
    WindPrimitive primitive;
    TimeWindow window;
    std::optional<RegionMask> bounds;
};

/// The velocity and its Jacobian J(i,k) = ∂u_i/∂x_k at one point.
struct WindSample {
    Eigen::Vector3d velocity;
    Eigen::Matrix3d jacobian;
};

class WindField {
public:
    WindField() = default;
    /// Primitives that act always and everywhere, without obstacles.
    explicit WindField(std::vector<WindPrimitive> primitives);
    WindField(std::vector<WindTerm> terms, std::vector<Obstacle> obstacles);

    /// u(x, t) for every point of `x`, written to `u`. When `jacobian` is non-null it holds nine
    /// arrays, jacobian[3i+k][p] = ∂u_i/∂x_k at point p. Instantiated for float and double.
    template <class T>
    void sample(double time, Vec3Span<const T> x, Vec3Span<T> u, T* const* jacobian = nullptr) const;

    /// One point in double precision: for verification, tests and tools, not for hot loops.
    WindSample sampleAt(const Vec3d& x, double time) const;

    /// The summed, masked potential ψ at one point (u = ∇×ψ): for tests and verification.
    Vec3d potentialAt(const Vec3d& x, double time) const;

    const std::vector<WindTerm>& terms() const { return mTerms; }
    const std::vector<Obstacle>& obstacles() const { return mObstacles; }
    /// The smallest length over which the wind changes (core radii, noise octaves, ramps), for
    /// step-size limits and verification spacing; +∞ for a uniform wind.
    double smallestFeature() const;
    std::string describe() const;

private:
    /// Sets the obstacles' ramp distances, the terms as they meet the ground, the gauge centres
    /// and the SIMD kernels' obstacle lists.
    void prepare();
    /// The summed, windowed, masked potential jet of one block (n ≤ kJetBlock), before the
    /// gauge and the obstacles other than the ground; without the curl noise for the gauge's
    /// fit, and without the unbounded uniform flows when the SIMD finish adds them
    /// (FirstFinish). With a ground and `ramped` non-null the terms the ground ramps go there,
    /// unramped, for the SIMD finish; with `ramped` null they are ramped and added to `jet`.
    template <class T>
    void evaluateFreeJet(double time, const PositionBlock<T>& block, JetOrder order, PotentialJetBlock<T>& jet,
                         PotentialJetBlock<T>* ramped = nullptr, bool withNoise = true,
                         bool withUnboundedUniform = true) const;
    template <class T>
    void accumulateTerms(const std::vector<WindTerm>& terms, double time, const PositionBlock<T>& block, JetOrder order,
                         PotentialJetBlock<T>& jet, bool withNoise, bool withUnboundedUniform) const;
    /// The gauge fits about every centre at one time (obstacle_gauge.h), in double whatever the
    /// sampling precision, and the same in float for the SIMD kernels.
    struct GaugeFits {
        std::vector<GaugeExpansion> expansions;
        std::vector<GaugeKernel> kernels;
    };
    /// The fits at `time`: computed once per evaluation time and kept for the next call.
    std::shared_ptr<const GaugeFits> gaugeAt(double time) const;
    GaugeFits fitGauges(double time) const;
    /// sample<float> without the Jacobian, the advection path: the free jet, then one SIMD
    /// kernel for the uniform flows, the ground, the obstacles and the curl (simd_kernels.h).
    void sampleVelocity(double time, Vec3Span<const float> x, Vec3Span<float> u, const GaugeFits& gauge) const;
    /// The final potential jet of one block: free jet, minus the gauge, times the obstacles' A,
    /// zero below the ground.
    template <class T>
    void evaluateJet(double time, const PositionBlock<T>& block, JetOrder order, const GaugeFits& gauge,
                     PotentialJetBlock<T>& jet) const;

    /// The ground plane, when the wind has one.
    struct Ground {
        double height;  // m
        double ramp;    // m, the still layer's depth (its `influence`)
    };

    std::vector<WindTerm> mTerms;      // as the preset gave them
    std::vector<Obstacle> mObstacles;  // with their ramp distances set
    std::optional<Ground> mGround;
    // The terms as they are evaluated: with a ground, vortices, rings and dust devils cut at it
    // with their images (walled), and the uniform flows made horizontal and the curl noise
    // (ramped by the ground). Without a ground every term is walled and none is ramped.
    std::vector<WindTerm> mWalled, mRamped;
    std::vector<GaugeCentre> mGaugeCentres;  // where obstacles re-centre the potential
    // The analytic obstacles but the ground as the SIMD kernel takes them; the level sets are
    // ramped apart.
    std::vector<ObstacleKernel> mObstacleKernels;
    std::vector<std::size_t> mLevelSets;  // indices into mObstacles
    std::vector<std::size_t> mSolids;     // every obstacle but the ground, indices into mObstacles

    // The fits of the last few evaluation times. They are a function of the time alone, so
    // sharing them between threads and calls changes no result; a copy of the field starts empty.
    // Several: the cohorts (engine/sim/cohort.h) step one after another and side by side, each
    // through its own stage times, and one entry was refitted at nearly every call.
    struct GaugeCache {
        static constexpr std::size_t kEntries = 32;
        std::mutex mutex;
        std::array<double, kEntries> times{};
        std::array<std::shared_ptr<const GaugeFits>, kEntries> fits;
        std::size_t next = 0;  // the entry replaced next: the oldest
        GaugeCache() = default;
        GaugeCache(const GaugeCache&) {}
        GaugeCache& operator=(const GaugeCache&) { return *this; }
    };
    mutable GaugeCache mGaugeCache;
};

/// Builds the wind from a preset's [wind] table; throws InputError on a bad key or value.
/// `presetDirectory` resolves relative file paths (level sets).
WindField parseWindField(const PresetTable& wind, const std::string& presetDirectory = "");

}  // namespace windfx
