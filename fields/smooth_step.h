#pragma once
// Smooth one-dimensional profiles with their first two derivatives, shared by masks, time
// windows and obstacle ramps. Each is C² where it joins its constant parts, so fields built
// from them have continuous Jacobians.
#include <cmath>

namespace windfx {

/// f, f', f'' of a profile at one argument.
template <class T>
struct Profile {
    T f, df, ddf;
};

/// Perlin's smootherstep: 0 for t ≤ 0, 1 for t ≥ 1, 6t⁵ − 15t⁴ + 10t³ between. C².
template <class T>
inline Profile<T> smootherstep(T t)
{
    if (t <= T(0)) return {T(0), T(0), T(0)};
    if (t >= T(1)) return {T(1), T(0), T(0)};
    const T s = t * (T(1) - t);
    return {t * t * t * (t * (t * T(6) - T(15)) + T(10)), T(30) * s * s, T(60) * s * (T(1) - T(2) * t)};
}

/// Bridson's distance ramp (Curl-noise, 2007): r for small r, ±1 beyond |r| ≥ 1, odd, C².
///   ramp(r) = (15r − 10r³ + 3r⁵)/8,  ramp' = 15/8 (1 − r²)²,  ramp'' = −15/2 r (1 − r²).
template <class T>
inline Profile<T> distanceRamp(T r)
{
    if (r >= T(1)) return {T(1), T(0), T(0)};
    if (r <= T(-1)) return {T(-1), T(0), T(0)};
    const T r2 = r * r, q = T(1) - r2;
    return {r * (T(15) - r2 * (T(10) - T(3) * r2)) / T(8), T(15) / T(8) * q * q, T(-7.5) * r * q};
}

/// An obstacle's ramp: Bridson's for 0 ≤ r < 1, 1 beyond, and 0 inside the solid (r < 0), so the
/// potential and the wind vanish there. C² where it meets 1; at the surface the value is
/// continuous (0) and the slope jumps, so the wind keeps its tangential slip outside and is
/// still inside: a jump along the surface, which adds no divergence (u·n is 0 on both sides).
template <class T>
inline Profile<T> obstacleRamp(T r)
{
    if (r < T(0)) return {T(0), T(0), T(0)};
    return distanceRamp(r);  // on the surface itself, the limit from the air: the slip
}

}  // namespace windfx
