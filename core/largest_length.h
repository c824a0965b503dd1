#pragma once
// The largest |v| over a span of vectors, in parallel. A maximum does not depend on the order
// it is taken in, so the result is the same whatever the thread count.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/parallel.h"
#include "core/vec3.h"

namespace windfx {

template <class T>
double largestLength(Vec3Span<const T> v)
{
    constexpr std::size_t chunk = 4096;
    std::vector<double> largest((v.size + chunk - 1) / chunk, 0.0);
    forEachChunk(v.size, chunk, [&](std::size_t begin, std::size_t end) {
        T m = 0;
        for (std::size_t i = begin; i < end; ++i) m = std::max(m, v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i]);
        largest[begin / chunk] = std::sqrt(double(m));
    });
    return largest.empty() ? 0.0 : *std::max_element(largest.begin(), largest.end());
}

}  // namespace windfx
