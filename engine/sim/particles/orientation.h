#pragma once
// Unit quaternions for particles that turn (leaves): q = (w, x, y, z) rotates the body frame into
// the world; the body's z axis is the leaf's normal. Angular velocity ω is in the world frame,
// so a step of length h turns q by the rotation of angle |ω|h about ω: q ← exp(½ h ω) ⊗ q.
#include <cmath>

#include "core/vec3.h"

namespace windfx {

struct Quatf {
    float w = 1.0f, x = 0.0f, y = 0.0f, z = 0.0f;
};

/// The body z axis in the world: the third column of q's rotation matrix.
inline Vec3f bodyNormal(const Quatf& q)
{
    return {2.0f * (q.x * q.z + q.w * q.y), 2.0f * (q.y * q.z - q.w * q.x), 1.0f - 2.0f * (q.x * q.x + q.y * q.y)};
}

/// a ⊗ b: first b, then a.
inline Quatf multiply(const Quatf& a, const Quatf& b)
{
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

/// q turned by the world-frame angular velocity ω for h seconds, renormalised so rounding never
/// accumulates into a scale.
inline Quatf turned(const Quatf& q, const Vec3f& omega, float h)
{
    const float speed = length(omega);
    const float half = 0.5f * speed * h;
    Quatf r;
    if (speed > 0.0f) {
        const float s = std::sin(half) / speed;
        r = {std::cos(half), s * omega.x, s * omega.y, s * omega.z};
    }
    Quatf out = multiply(r, q);
    const float norm = std::sqrt(out.w * out.w + out.x * out.x + out.y * out.y + out.z * out.z);
    out.w /= norm, out.x /= norm, out.y /= norm, out.z /= norm;
    return out;
}

/// A rotation uniform over SO(3) from three uniforms in [0, 1) (Shoemake's subgroup method).
inline Quatf uniformOrientation(double u1, double u2, double u3)
{
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    const double t1 = 2.0 * 3.14159265358979323846 * u2, t2 = 2.0 * 3.14159265358979323846 * u3;
    return {float(b * std::cos(t2)), float(a * std::sin(t1)), float(a * std::cos(t1)), float(b * std::sin(t2))};
}

}  // namespace windfx
