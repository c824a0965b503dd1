#pragma once
// The up axis of what windfx writes. The engine is z-up (gravity along −z); pipelines that expect
// y-up (Houdini's default, Maya, most renderers) get every written position, vector and rotation
// turned by the same proper rotation, −90° about x: (x, y, z) → (x, z, −y). It keeps handedness,
// so curls, orientations and the grids' transforms stay right-handed.
#include <string_view>

#include "core/vec3.h"
#include "engine/sim/particles/orientation.h"

namespace windfx {

enum class UpAxis { Z, Y };

inline std::string_view upAxisName(UpAxis axis) { return axis == UpAxis::Y ? "y" : "z"; }

/// A world (z-up) position or vector in the written frame.
template <class T>
inline Vec3<T> toUpAxis(UpAxis axis, const Vec3<T>& v)
{
    return axis == UpAxis::Y ? Vec3<T>{v.x, v.z, -v.y} : v;
}

/// A vector of the written frame back in the engine's z-up world (the inverse of toUpAxis).
template <class T>
inline Vec3<T> fromUpAxis(UpAxis axis, const Vec3<T>& v)
{
    return axis == UpAxis::Y ? Vec3<T>{v.x, -v.z, v.y} : v;
}

/// A body-to-world rotation in the written frame: the axis rotation applied after q.
inline Quatf toUpAxis(UpAxis axis, const Quatf& q)
{
    if (axis == UpAxis::Z) return q;
    constexpr float h = 0.70710678118654752f;  // cos 45° = sin 45°
    return multiply(Quatf{h, -h, 0.0f, 0.0f}, q);
}

inline Quatf fromUpAxis(UpAxis axis, const Quatf& q)
{
    if (axis == UpAxis::Z) return q;
    constexpr float h = 0.70710678118654752f;
    return multiply(Quatf{h, h, 0.0f, 0.0f}, q);
}

}  // namespace windfx
