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
    /// The obstacles in their rest poses (a moving one's shape is where its motion starts from).
    const std::vector<Obstacle>& obstacles() const { return mObstacles; }
    /// Every obstacle where it is at `time` (obstacles.h: posedAt), in the same order.
    std::vector<Obstacle> posedObstacles(double time) const;
    bool hasMovingObstacles() const { return !mMoving.empty(); }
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
    /// A moving obstacle's rigid motion as the wind takes it (Bridson et al. 2007): near it the
    /// potential blends towards ψ_r = ½ V' × (x − o) − ½ |x − o|² ω, whose curl is the body's own
    /// velocity V + ω × (x − c). The origin o is the centre c, or its foot on the ground for an
    /// obstacle whose ramp reaches the ground (then ψ_r of a horizontal V and a vertical ω has no
    /// part tangent to the ground, and no wind crosses it); V' = V + ω × (o − c).
    struct RigidMotion {
        std::size_t solid;  // index into ObstaclesAt::solids
        Vec3d origin;       // o, m
        Vec3d velocity;     // V', m/s
        Vec3d spin;         // ω, rad/s
    };
    /// The obstacles at one evaluation time: the gauge fits about every centre (obstacle_gauge.h),
    /// in double whatever the sampling precision and in float for the SIMD kernels, and every
    /// solid where it is then.
    struct ObstaclesAt {
        std::vector<GaugeExpansion> expansions;
        std::vector<GaugeKernel> kernels;
        std::vector<Obstacle> solids;                 // every obstacle but the ground, posed
        std::vector<ObstacleKernel> obstacleKernels;  // the solids the SIMD kernel ramps
        std::vector<std::size_t> rampedApart;         // the others (level sets, turned boxes): into solids
        std::vector<RigidMotion> rigid;               // the moving solids
    };
    /// The obstacles at `time`: computed once per evaluation time and kept for the next call.
    std::shared_ptr<const ObstaclesAt> obstaclesAt(double time) const;
    ObstaclesAt computeObstaclesAt(double time) const;
    /// jet += Σ_i B_i ψ_r,i over the moving solids, B_i = (1 − a_i) Π_{j≠i} a_j: each moving solid's
    /// rigid potential where its ramp a_i < 1, kept out of the other solids. Returns false when no
    /// point of the block is that near a moving solid (then the jet is unchanged).
    template <class T>
    bool addRigidMotion(const ObstaclesAt& at, const PositionBlock<T>& block, JetOrder order,
                        PotentialJetBlock<T>& jet) const;
    /// sample<float> without the Jacobian, the advection path: the free jet, then one SIMD
    /// kernel for the uniform flows, the ground, the obstacles and the curl (simd_kernels.h).
    void sampleVelocity(double time, Vec3Span<const float> x, Vec3Span<float> u, const ObstaclesAt& at) const;
    /// The final potential jet of one block: free jet, minus the gauge, times the obstacles' A,
    /// plus the moving obstacles' rigid motion, zero below the ground.
    template <class T>
    void evaluateJet(double time, const PositionBlock<T>& block, JetOrder order, const ObstaclesAt& at,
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
    std::vector<GaugeCentre> mGaugeCentres;  // where the still obstacles re-centre the potential
    std::vector<std::size_t> mSolids;        // every obstacle but the ground, indices into mObstacles
    // A moving solid re-centres the potential about where it is: a lattice that moves with it
    // (its own, never a cluster's; a cube of its bounding radius when it turns).
    struct MovingGauge {
        std::size_t solid;  // index into mSolids
        Vec3d latticeHalf;  // m
        double radius;      // bounding radius, m
        // The lattice solves it has needed, by lattice shape (usually one: its lattice moves
        // but keeps its shape), shared by the field's copies.
        struct Solves {
            std::mutex mutex;
            std::vector<GaugeCentre> shapes;  // centre ignored; fit set
        };
        std::shared_ptr<Solves> solves = std::make_shared<Solves>();
    };
    std::vector<MovingGauge> mMoving;

    // The obstacles at the last few evaluation times. They are a function of the time alone, so
    // sharing them between threads and calls changes no result; a copy of the field starts empty.
    // Several: the cohorts (engine/sim/cohort.h) step one after another and side by side, each
    // through its own stage times, and one entry was refitted at nearly every call.
    struct GaugeCache {
        static constexpr std::size_t kEntries = 32;
        std::mutex mutex;
        std::array<double, kEntries> times{};
        std::array<std::shared_ptr<const ObstaclesAt>, kEntries> fits;
        std::size_t next = 0;  // the entry replaced next: the oldest
        GaugeCache() = default;
        GaugeCache(const GaugeCache&) {}
        GaugeCache& operator=(const GaugeCache&) { return *this; }
    };
    mutable GaugeCache mGaugeCache;
};

/// Builds the wind from a preset's [wind] table; throws InputError on a bad key or value.
/// `presetDirectory` resolves relative file paths (level sets); `fps`, the scene's, is a level-set
/// sequence's default `source_fps`.
WindField parseWindField(const PresetTable& wind, const std::string& presetDirectory = "", double fps = 24.0);

}  // namespace windfx
