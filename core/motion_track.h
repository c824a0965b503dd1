#pragma once
// A rigid motion from keyframes, for obstacles, emitters and region bounds that move: the centre
// follows c(t) through `center_keys = [[t, [x, y, z]], …]` and the body turns by R(t) through
// `rotation_keys = [[t, [ax, ay, az], degrees], …]` (each key an orientation from the rest pose,
// a turn of `degrees` about the axis). A point fixed in the body at x₀ (in the rest pose, about
// the rest centre c₀) is at c(t) + R(t)(x₀ − c₀).
//
// Both are cubic Hermite splines through their keys — the centre in space, the orientation as a
// unit quaternion (normalised after interpolation, consecutive keys taken in the same
// hemisphere) — with Catmull–Rom tangents at the inner keys and zero tangents at the first and
// last: the path is C¹, so the velocity V = ċ and the spin ω are continuous in time, and the
// motion is held before the first key and after the last without a jolt. (A path that must not
// slow down at its ends gets a key beyond each end.)
//
// Preset keys, in every table that can move:
// | key           | type                          | unit    | default | meaning                          |
// |---------------|-------------------------------|---------|---------|----------------------------------|
// | center_keys   | array of [t, [x, y, z]]       | s, m    | none    | the centre's path; times strictly increasing |
// | rotation_keys | array of [t, [ax, ay, az], a] | s, —, ° | none    | the orientation about the centre; the axis not zero |
#include <vector>

#include "core/vec3.h"

namespace windfx {

class PresetTable;

/// Where a moving body is at one time, and how fast it moves there.
struct RigidState {
    Vec3d centre;    // c(t), m
    double R[3][3];  // R(t): rest-pose directions to world directions
    Vec3d velocity;  // V = ċ(t), m/s
    Vec3d spin;      // ω(t), rad/s, world axes: a body point moves at V + ω × (x − c)

    // Inline: collisions ask these for every particle near a moving obstacle.
    /// Rest-pose direction to world, and back.
    Vec3d turn(const Vec3d& v) const
    {
        return {R[0][0] * v.x + R[0][1] * v.y + R[0][2] * v.z, R[1][0] * v.x + R[1][1] * v.y + R[1][2] * v.z,
                R[2][0] * v.x + R[2][1] * v.y + R[2][2] * v.z};
    }
    Vec3d turnBack(const Vec3d& v) const
    {
        return {R[0][0] * v.x + R[1][0] * v.y + R[2][0] * v.z, R[0][1] * v.x + R[1][1] * v.y + R[2][1] * v.z,
                R[0][2] * v.x + R[1][2] * v.y + R[2][2] * v.z};
    }
    /// The world position of a rest-pose point x₀ of a body whose rest centre is c₀.
    Vec3d place(const Vec3d& rest, const Vec3d& restCentre) const { return centre + turn(rest - restCentre); }
    /// A world point back in the rest pose: Rᵀ(x − c) + c₀.
    Vec3d toRest(const Vec3d& x, const Vec3d& restCentre) const { return restCentre + turnBack(x - centre); }
    /// The velocity of the body at world point x: V + ω × (x − c).
    Vec3d velocityAt(const Vec3d& x) const { return velocity + cross(spin, x - centre); }
};

class MotionTrack {
public:
    struct CentreKey {
        double time;  // s
        Vec3d centre;
    };
    struct RotationKey {
        double time;  // s
        Vec3d axis;   // not zero
        double degrees;
    };

    MotionTrack() = default;
    /// Still, at `restCentre`.
    explicit MotionTrack(const Vec3d& restCentre) : mRestCentre(restCentre) {}
    /// Keys in strictly increasing time; either list may be empty (no motion of that kind).
    MotionTrack(const Vec3d& restCentre, std::vector<CentreKey> centres, std::vector<RotationKey> rotations);

    bool moves() const { return !mCentres.empty() || !mRotations.empty(); }
    bool turns() const { return !mRotations.empty(); }
    const Vec3d& restCentre() const { return mRestCentre; }
    /// The times over which it moves (first key to last over both lists); empty when still.
    double firstKey() const;
    double lastKey() const;

    RigidState at(double time) const;

private:
    struct Quaternion {
        double w, x, y, z;
    };
    Vec3d mRestCentre{0.0, 0.0, 0.0};
    std::vector<CentreKey> mCentres;
    std::vector<RotationKey> mRotations;
    std::vector<Quaternion> mQuaternions;  // one per rotation key, each in the previous one's hemisphere
};

/// Reads `center_keys` and `rotation_keys` from a table whose rest centre is `restCentre`;
/// throws InputError naming the file, line and key for keys out of order, non-finite values, a
/// zero axis or a malformed key.
MotionTrack parseMotionTrack(const PresetTable& table, const Vec3d& restCentre);

}  // namespace windfx
