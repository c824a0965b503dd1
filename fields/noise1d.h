#pragma once
// One-dimensional gradient noise of time, for gusts: smooth (C², quintic fade), roughly in
// [−1, 1], reproducible from a seed.
#include <cmath>
#include <cstdint>

#include "fields/gradient_noise.h"

namespace windfx {

inline double gradientNoise1d(double t, std::uint32_t seed)
{
    const double cell = std::floor(t);
    const double r = t - cell;
    const auto i = static_cast<std::int32_t>(cell);
    auto slope = [seed](std::int32_t k) {
        return double(detail::hash32(static_cast<std::uint32_t>(k) * 0x9e3779b9U ^ seed) >> 8) * (2.0 / 16777215.0) -
               1.0;
    };
    const double f = r * r * r * (r * (r * 6.0 - 15.0) + 10.0);
    // Perlin's 1-D noise peaks near ±0.5; doubling brings its range to about ±1.
    return 2.0 * ((1.0 - f) * slope(i) * r + f * slope(i + 1) * (r - 1.0));
}

}  // namespace windfx
