#pragma once
// Obstacles the wind flows around and never through (Bridson, Hourihan & Nordenstam 2007,
// §2.4). Each obstacle has a signed distance d(x) (negative inside). The summed potential is
// multiplied by A(x) = Π_i ramp(d_i(x) / d0_i) with Bridson's C² ramp (smooth_step.h,
// obstacleRamp): A = 0 on every surface, so there ψ' = Aψ = 0, and the normal velocity
// n·∇×ψ' — which depends only on ψ' tangent to the surface — vanishes: no wind through solids.
// Inside a solid A = 0 too, so a still obstacle holds still air. Beyond the ramp distance d0 of
// every obstacle A = 1 and the wind is untouched. A product rather than Bridson's min of
// distances keeps A smooth where two obstacles' ramp zones meet.
//
// The wind the ramp makes at a surface is ∇A × ψ = ramp'(0)/d0 · n × ψ: the flux that would have
// crossed the obstacle, turned aside within d0. Over an obstacle of size R that flux is about
// U R, so a thin ramp round a large obstacle makes a jet (U R / d0). The ramp distance is
// therefore set so that the potential a breeze leaves on the surface after the gauge
// (obstacle_gauge.h) is at most kRampPerSize · d0 per m/s (fields/wind_field.cpp): potential
// flow round a body is disturbed over its own size too. `influence` is the least ramp distance;
// larger obstacles get more (a sphere of radius R about 0.7 R, a long column of half-width h 1.3 h).
//
// The ground plane is not part of A: the wind meets it by images (wind_field.h).
//
// Preset table [[wind.obstacle]]
// | key       | type   | unit | default   | range                          | meaning                         |
// |-----------|--------|------|-----------|--------------------------------|---------------------------------|
// | shape     | string | —    | "sphere"  | sphere, box, ground, level_set | obstacle kind                   |
// | influence | number | m    | 1.0       | > 0                            | least ramp distance d0 (a large obstacle gets more, about its size) |
// | center    | vec3   | m    | [0, 0, 0] |                                | sphere or box centre            |
// | radius    | number | m    | 1.0       | > 0                            | sphere radius                   |
// | half_size | vec3   | m    | [1, 1, 1] | > 0                            | box half extents (axis-aligned; edges rounded by the smooth distance) |
// | height    | number | m    | 0.0       |                                | ground plane height (z); one ground per wind |
// | file      | string | —    | —         | a .vdb path or pattern         | level set file (relative to the preset); a run of '#' in its name makes it a file sequence |
// | source_fps   | number | 1/s    | the scene's fps | (0, 1000]      | a sequence's frames per second  |
// | frame_offset | number | frames | 0         | [−1e9, 1e9]                 | the sequence's frame at t = 0: frame f is at (f − frame_offset)/source_fps |
// | grid      | string | —    | first float grid |                         | level set grid name             |
// | center_keys   | array of [t, [x, y, z]]       | s, m    | none | times increasing | the sphere's, box's or level set's path (core/motion_track.h) |
// | rotation_keys | array of [t, [ax, ay, az], a] | s, —, ° | none | times increasing | its orientation about its centre |
//
// A moving obstacle (center_keys or rotation_keys; not the ground) keeps its shape in its rest
// pose, and the wind and the collisions take points there (Obstacle::posedAt). A level set's
// centre is the centre of its solid's bounding box in the file.
//
// A level-set sequence ("walker.####.vdb": every frame from the first on disk to the last, no gap)
// moves too: its shape is the two frames about the time blended (LevelSetObstacle), its surface
// moves at a frame's `v`/`vel` grid's velocity or at the normal speed of the blend, and the wind
// carries the rigid motion (V, ω) fitted to that over its surface (Obstacle::carriedMotion), so
// u·n = V·n + (ω × r)·n of the fit, which is the surface's own to the fit's accuracy. Its ramp
// distance and gauge lattice are sized from its first frame; keys move it rigidly on top.
//
//   [[wind.obstacle]]
//   shape = "sphere"
//   center = [2, 0, 1]
//   radius = 0.8
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/motion_track.h"
#include "core/vec3.h"
#include "fields/rest_pose.h"
#include "fields/scalar_jet.h"
#include "fields/smooth_step.h"

namespace windfx {

class PresetTable;

struct SphereObstacle {
    Vec3d center{0.0, 0.0, 0.0};  // m
    double radius = 1.0;          // m

    /// d = |x − c| − R,  ∇d = n,  ∇²d = (I − n nᵀ)/|x − c|.
    template <class T>
    void signedDistance(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d) const;
};

struct BoxObstacle {
    Vec3d center{0.0, 0.0, 0.0};    // m
    Vec3d halfSize{1.0, 1.0, 1.0};  // m

    /// A C² distance to the box. With q = |x − c| − h per axis and q⁺ = max(q, 0), outside
    /// d = (Σ q⁺⁴)^(1/4): exactly the distance in front of a face, rounded near edges and
    /// corners. (The exact box distance is only C¹ — its Hessian jumps where the nearest
    /// feature changes — which would make the wind's Jacobian jump there too.) Inside,
    /// d = max q, minus the distance to the nearest face.
    ///   ∂_j d = σ_j q⁺_j³ / d³ = n_j,   ∂_j∂_k d = 3 (δ_jk q⁺_j² / d² − n_j n_k) / d.
    template <class T>
    void signedDistance(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d) const;
};

struct GroundObstacle {
    double height = 0.0;  // m, the plane z = height; the air is above

    template <class T>
    void signedDistance(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d) const;
};

/// Where the frames of a level-set file sequence are and when each is shown.
struct LevelSetSequenceDef {
    std::string pattern;               // a path whose file name's run of '#' is the frame number
    std::int64_t first = 0, last = 0;  // the frames on disk, every one between present
    double fps = 24.0;                 // source frames per second
    double offset = 0.0;               // the source frame shown at t = 0: frame f is at (f − offset)/fps
};

/// A signed-distance level set from a .vdb file (an OpenVDB FloatGrid), sampled with a cubic
/// B-spline so that d, ∇d and ∇²d are exact derivatives of one C² interpolant; the band is
/// widened on load to cover the influence distance. Its surface is the interpolant's zero set.
///
/// Or a file sequence: between the times of source frames f and f + 1 the distance is
/// d = (1 − α) d_f + α d_{f+1}, α linear in time, still C² in space and continuous in time; before
/// the first frame and after the last the shape is held. Frames are read when first needed and a
/// few are kept, shared by every copy (the wind samples from many threads); a copy made by at()
/// holds its two frames. The unposed obstacle holds the first frame (its rest shape).
class LevelSetObstacle {
public:
    /// Loads `grid` (or the first float grid) from `file`; throws InputError naming the file.
    LevelSetObstacle(const std::string& file, const std::string& grid, double influence);
    /// A sequence: checks every frame's file (the level set is there; a `v` or `vel` velocity grid,
    /// when there is one, is vec3s with the level set's transform) and loads the first; throws
    /// InputError naming the file and frame.
    LevelSetObstacle(const LevelSetSequenceDef& sequence, const std::string& grid, double influence);
    ~LevelSetObstacle();
    LevelSetObstacle(const LevelSetObstacle&);
    LevelSetObstacle& operator=(const LevelSetObstacle&);

    struct Grid;      // the loaded grid, shared (read-only) by copies
    struct Sequence;  // a sequence's frames on disk and the few in memory, shared by copies

    void signedDistance(const PositionBlock<float>& x, JetOrder order, ScalarJetBlock<float>& d) const;
    void signedDistance(const PositionBlock<double>& x, JetOrder order, ScalarJetBlock<double>& d) const;

    /// The file, or a sequence's pattern.
    const std::string& file() const { return mFile; }
    double voxelSize() const;
    /// World-space bounds of the grid's active voxels (the surface and its band).
    void bounds(Vec3d& min, Vec3d& max) const;
    /// World-space bounds of the solid: the active voxels at or inside the surface (between two
    /// frames of a sequence, their bounds blended as the distance is: continuous in time).
    void surfaceBounds(Vec3d& min, Vec3d& max) const;
    /// Rebuilds the narrow band, if it is narrower, so that it holds true distances out to
    /// `distance` (the ramp distance) plus the B-spline's reach; a sequence's frames read later too.
    void widenBand(double distance);

    // ---- sequences ----
    bool isSequence() const { return mSequence != nullptr; }
    const LevelSetSequenceDef* sequence() const;
    /// The shape at `time`: a copy holding the two frames about it (itself when not a sequence).
    LevelSetObstacle at(double time) const;
    /// The times of the source frames strictly between t0 and t1 (none when not a sequence).
    std::vector<double> frameTimesBetween(double t0, double t1) const;
    /// Both frames' solid bounds together: the blended solid lies inside them.
    void sweptSurfaceBounds(Vec3d& min, Vec3d& max) const;
    /// The velocity of the surface at x (this shape's own frame), zero when it is held or not a
    /// sequence: from the frames' `v` or `vel` grids (trilinear, blended as the distance) when both
    /// have one, else the normal speed of the moving zero set, −(∂d/∂t) ∇d/|∇d|².
    Vec3d surfaceVelocity(const Vec3d& x) const;
    /// The rigid motion that best fits the surface's velocity (least squares over points on the
    /// blended surface: the whole velocity from velocity grids, its normal part otherwise, a
    /// rotation the surface cannot show damped), about `centre`, in this shape's own frame.
    struct RigidFit {
        Vec3d centre{0.0, 0.0, 0.0}, velocity{0.0, 0.0, 0.0}, spin{0.0, 0.0, 0.0};
    };
    RigidFit fitRigidMotion() const;

private:
    std::string mFile;
    std::shared_ptr<const Grid> mGrid;          // the frame (or the file)
    std::shared_ptr<const Grid> mNext;          // a sequence's next frame, blended by mAlpha
    double mAlpha = 0.0;                        // 0 ≤ α < 1
    double mRate = 0.0;                         // dα/dt: the source fps between frames, 0 when held
    double mTime = 0.0;                         // the time at() placed it at
    std::shared_ptr<const Sequence> mSequence;  // none for a single file
};

using ObstacleShape = std::variant<SphereObstacle, BoxObstacle, GroundObstacle, LevelSetObstacle>;

/// A signed distance and its gradient at one point.
struct DistanceSample {
    double distance;  // m, negative inside
    Vec3d gradient;
};

/// The most potential a breeze of 1 m/s may leave on an obstacle's surface per metre of ramp
/// distance (obstacles.h): the ramp's profile then peaks at 2.1 U round a long column and 1.5 U
/// round a sphere (potential flow: 2 U and 1.5 U).
inline constexpr double kRampPerSize = 0.65;

/// The widest ramp a level set gets for its size, in its voxels (its band is rebuilt that wide):
/// 64 voxels of 5 cm is 3.2 m. A larger level set keeps its influence, or this, whichever is
/// more, and `windfx verify` reports the speed-up that leaves.
inline constexpr double kLevelSetRampVoxels = 64.0;

/// Where a moving obstacle is at one time: a world point x is at x₀ = Rᵀ(x − c) + c₀ in the
/// rest pose, where the shape is defined.
struct ObstaclePose {
    RigidState state;  // c, R, V, ω at that time
    Vec3d restCentre;  // c₀
    bool turned;       // R is not the identity (a rotation key)
};

struct Obstacle {
    ObstacleShape shape;                 // in its rest pose
    double influence = 1.0;              // m, the least ramp distance (the preset's `influence`)
    double rampLength = 0.0;             // m, the ramp distance d0 in use, ≥ influence; 0 until the wind sets it
    MotionTrack motion{};                // still unless the preset keys it
    std::optional<ObstaclePose> pose{};  // set on the copies posedAt returns, for moving obstacles

    /// d0: rampLength once the wind has set it, else the influence.
    double rampDistance() const { return rampLength > 0.0 ? rampLength : influence; }
    /// Keyed, or a level-set file sequence (whose shape changes in time).
    bool moves() const;
    /// When a moving obstacle's motion begins: its first key, or a still sequence's first frame.
    double startTime() const;
    /// The obstacle where it is at `time`: a copy carrying its pose (itself when it is still).
    Obstacle posedAt(double time) const;
    /// The velocity of the obstacle's material at world point x (zero when it is still or unposed);
    /// a sequence's surface velocity (LevelSetObstacle::surfaceVelocity) on top of its keyed motion.
    Vec3d velocityAt(const Vec3d& x) const;
    /// The rigid motion the wind gives a posed moving obstacle: its keyed motion, and for a level-set
    /// sequence the fit to its surface's velocity on top, about the centre of its solid's box then
    /// (for a keyed one, its keyed centre: the pose's state itself).
    RigidState carriedMotion() const;

    /// d and ∇d at one point, in double: for verification, pictures and tests, not hot loops.
    DistanceSample distanceAt(const Vec3d& x) const;
    /// Whether world point x is inside, exactly as distanceAt(x).distance < 0 says, without the
    /// distance and normal (the collisions' test of every point near an obstacle).
    bool contains(const Vec3d& x) const;

    /// d, ∇d and ∇²d at the block's points, in its pose.
    template <class T>
    void signedDistance(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d) const;

    /// A = ramp(d/d0) and its derivatives at the block's points.
    template <class T>
    void ramp(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& a) const;
    std::string describe() const;
};

/// The obstacle as the SIMD kernel takes it (simd_kernels.h), in its pose; none for a level set
/// or a turned box.
std::optional<ObstacleKernel> obstacleKernel(const Obstacle& o);

/// The solid's axis-aligned bounding box in its pose (centre and half extents); false for the
/// ground.
bool obstacleBox(const Obstacle& o, Vec3d& centre, Vec3d& halfSize);
/// The same, but for a level-set sequence between two frames the box of both frames' solids
/// (which holds the blended solid), for tests that must not miss it.
bool obstacleSweptBox(const Obstacle& o, Vec3d& centre, Vec3d& halfSize);

/// `presetDirectory` resolves relative level-set paths; `fps` (the scene's) is a sequence's
/// default `source_fps`.
Obstacle parseObstacle(const PresetTable& table, const std::string& presetDirectory, double fps = 24.0);

/// a ← a · b, by the product rule.
template <class T>
void multiplyScalarJet(ScalarJetBlock<T>& a, const ScalarJetBlock<T>& b, std::size_t n, JetOrder order)
{
    for (std::size_t p = 0; p < n; ++p) {
        if (order == JetOrder::Second) {
            for (int i = 0; i < 3; ++i) {
                for (int j = i; j < 3; ++j) {
                    const int h = hessianIndex(i, j);
                    a.hess[h][p] = a.value[p] * b.hess[h][p] + b.value[p] * a.hess[h][p] + a.grad[i][p] * b.grad[j][p] +
                                   b.grad[i][p] * a.grad[j][p];
                }
            }
        }
        for (int i = 0; i < 3; ++i) a.grad[i][p] = a.value[p] * b.grad[i][p] + b.value[p] * a.grad[i][p];
        a.value[p] *= b.value[p];
    }
}

// ---- inline definitions --------------------------------------------------------------------

template <class T>
void SphereObstacle::signedDistance(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d) const
{
    const T cx = T(center.x), cy = T(center.y), cz = T(center.z), R = T(radius);
    for (std::size_t p = 0; p < x.count; ++p) {
        const T y[3] = {x.x[p] - cx, x.y[p] - cy, x.z[p] - cz};
        const T r = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
        const T safe = r > T(0) ? r : T(1);
        const T n[3] = {y[0] / safe, y[1] / safe, y[2] / safe};
        d.value[p] = r - R;
        for (int a = 0; a < 3; ++a) d.grad[a][p] = n[a];
        if (order == JetOrder::Second) {
            for (int a = 0; a < 3; ++a)
                for (int b = a; b < 3; ++b)
                    d.hess[hessianIndex(a, b)][p] = ((a == b ? T(1) : T(0)) - n[a] * n[b]) / safe;
        }
    }
}

template <class T>
void BoxObstacle::signedDistance(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d) const
{
    const T c[3] = {T(center.x), T(center.y), T(center.z)};
    const T h[3] = {T(halfSize.x), T(halfSize.y), T(halfSize.z)};
    for (std::size_t p = 0; p < x.count; ++p) {
        const T y[3] = {x.x[p] - c[0], x.y[p] - c[1], x.z[p] - c[2]};
        T q[3], sign[3];
        for (int a = 0; a < 3; ++a) {
            sign[a] = y[a] < T(0) ? T(-1) : T(1);
            q[a] = std::abs(y[a]) - h[a];
        }
        for (int s = 0; s < 6; ++s) d.hess[s][p] = T(0);
        const bool outside = q[0] > T(0) || q[1] > T(0) || q[2] > T(0);
        if (outside) {
            T qp[3], q4 = T(0);
            for (int a = 0; a < 3; ++a) {
                qp[a] = q[a] > T(0) ? q[a] : T(0);
                q4 += qp[a] * qp[a] * qp[a] * qp[a];
            }
            const T dist = std::sqrt(std::sqrt(q4));
            const T inv = T(1) / dist, inv3 = inv * inv * inv;
            d.value[p] = dist;
            T n[3];
            for (int a = 0; a < 3; ++a) n[a] = sign[a] * qp[a] * qp[a] * qp[a] * inv3;
            for (int a = 0; a < 3; ++a) d.grad[a][p] = n[a];
            if (order == JetOrder::Second) {
                for (int a = 0; a < 3; ++a) {
                    for (int b = a; b < 3; ++b) {
                        const T diagonal = a == b ? qp[a] * qp[a] * inv * inv : T(0);
                        d.hess[hessianIndex(a, b)][p] = T(3) * (diagonal - n[a] * n[b]) * inv;
                    }
                }
            }
        } else {
            int m = 0;
            for (int a = 1; a < 3; ++a)
                if (q[a] > q[m]) m = a;
            d.value[p] = q[m];
            for (int a = 0; a < 3; ++a) d.grad[a][p] = a == m ? sign[a] : T(0);
        }
    }
}

template <class T>
void GroundObstacle::signedDistance(const PositionBlock<T>& x, JetOrder, ScalarJetBlock<T>& d) const
{
    for (std::size_t p = 0; p < x.count; ++p) {
        d.value[p] = x.z[p] - T(height);
        d.grad[0][p] = T(0), d.grad[1][p] = T(0), d.grad[2][p] = T(1);
        for (int s = 0; s < 6; ++s) d.hess[s][p] = T(0);
    }
}

template <class T>
void Obstacle::signedDistance(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d) const
{
    if (!pose) {
        std::visit([&](const auto& s) { s.signedDistance(x, order, d); }, shape);
        return;
    }
    evaluateInRestPose(pose->state, pose->restCentre, pose->turned, x, order, d,
                       [&](const PositionBlock<T>& rest, JetOrder o, ScalarJetBlock<T>& out) {
                           std::visit([&](const auto& shapeAtRest) { shapeAtRest.signedDistance(rest, o, out); },
                                      shape);
                       });
}

template <class T>
void Obstacle::ramp(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& a) const
{
    ScalarJetBlock<T> d;
    signedDistance(x, order, d);
    // A = ramp(d/d0):  ∇A = ramp'/d0 ∇d,  ∇²A = ramp''/d0² ∇d ∇dᵀ + ramp'/d0 ∇²d
    const T inv = T(1) / T(rampDistance());
    for (std::size_t p = 0; p < x.count; ++p) {
        const Profile<T> r = obstacleRamp(d.value[p] * inv);
        a.value[p] = r.f;
        for (int i = 0; i < 3; ++i) a.grad[i][p] = r.df * inv * d.grad[i][p];
        if (order == JetOrder::Second) {
            for (int i = 0; i < 3; ++i)
                for (int j = i; j < 3; ++j) {
                    const int h = hessianIndex(i, j);
                    a.hess[h][p] = r.ddf * inv * inv * d.grad[i][p] * d.grad[j][p] + r.df * inv * d.hess[h][p];
                }
        }
    }
}

}  // namespace windfx
