#pragma once
// How a set that keeps no velocity columns finds v: smoke follows the air, dx/dt = u(x, t) + b,
// so its v at a frame is the wind at its position then plus the buoyancy. Its simulation lends
// such a set the columns for the length of a frame (the steps sample the wind into them), and
// whoever reads the frame afterwards (the writer, a preview) samples the wind again: 12 bytes per
// particle less between frames, in the state, and in the copy of a frame being written. The wind
// gives every point the same bits in any batch, so the v found is the one the steps sampled.
#include <cstddef>

#include "core/parallel.h"
#include "core/vec3.h"
#include "fields/wind_field.h"

namespace windfx {

struct WindVelocity {
    const WindField* wind = nullptr;   // null: not known yet (a set read from a resume state)
    Vec3f buoyancy{0.0f, 0.0f, 0.0f};  // m/s
    double time = 0.0;                 // s, the frame's

    /// velocities[i] = u(positions[i], time) + buoyancy, as SmokeIntegrator samples it.
    void sample(Vec3Span<const float> positions, Vec3Span<float> velocities) const
    {
        wind->sample<float>(time, positions, velocities);
        if (buoyancy.x == 0.0f && buoyancy.y == 0.0f && buoyancy.z == 0.0f) return;
        for (std::size_t i = 0; i < velocities.size; ++i)
            velocities.x[i] += buoyancy.x, velocities.y[i] += buoyancy.y, velocities.z[i] += buoyancy.z;
    }
    /// The same over a whole set's columns, in parallel, a chunk at a time.
    void sampleInParallel(Vec3Span<const float> positions, Vec3Span<float> velocities) const
    {
        forEachChunk(positions.size, 512, [&](std::size_t begin, std::size_t end) {
            sample(positions.subspan(begin, end - begin), velocities.subspan(begin, end - begin));
        });
    }
    friend bool operator==(const WindVelocity&, const WindVelocity&) = default;
};

}  // namespace windfx
