#pragma once
// Test points for the benchmarks: a cloud spread over a preset's smoke plume, so the wind is
// evaluated where a simulation evaluates it.
//
// The plume is traced in the preset's own wind: kTracers tracers start uniformly in the
// emitter balls (round-robin over the emitters) at t = 0, each with a lifetime drawn as its
// emitter draws them, and are carried by advanceSmoke (RK2, the preset's Δt), their positions
// kept at every step. Point i then takes a random tracer k and a step s within its life, sits
// at that tracer's position after s steps moved by ξ r_e (ξ uniform in the unit ball, r_e the
// emitter's radius: the tracers only sample the plume, which is at least as wide as the
// source), and has age s Δt.
//
// Only the public sampling API is used, so the helper does not change when the wind's
// primitives do. Where exactly the points lie barely matters for the timings (a field
// evaluation costs the same everywhere: no tables, no branches on position); it makes them
// realistic.
//
// The randomness is counter-based on (seed, emitter, index), like the emitters', so a point
// set depends only on the scene, its size and the seed.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/vec3.h"
#include "emitters/counter_rng.h"
#include "engine/scene/scene.h"
#include "engine/sim/kinds/smoke_kind.h"

namespace windfx::bench {

template <class T>
struct PlumePoints {
    std::vector<T> x, y, z;  // m
    std::vector<T> age;      // s since the point's notional birth

    std::size_t size() const { return x.size(); }
    Vec3Span<T> span() { return {x.data(), y.data(), z.data(), size()}; }
    Vec3Span<const T> span() const { return {x.data(), y.data(), z.data(), size()}; }
};

namespace detail {

inline constexpr std::size_t kTracers = 256;

/// Uniform in the unit ball: radius ∝ cube root (volume grows as r³), direction uniform on S².
inline Vec3d unitBall(CounterRng& rng)
{
    const double r = std::cbrt(rng.uniform());
    const double cosTheta = rng.uniform(-1.0, 1.0);
    const double sinTheta = std::sqrt(1.0 - cosTheta * cosTheta);
    const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
    return r * Vec3d{sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}

// A birth point of a source: the sphere's own formula (so the data set stays what it was), any
// other shape sampled as the emitter samples it.
inline Vec3d sourcePoint(const EmitterShape& shape, CounterRng& rng)
{
    if (const auto* ball = std::get_if<SphereShape>(&shape)) return ball->center + ball->radius * unitBall(rng);
    return sampleShape(shape, rng);
}

// The size of the jitter around a tracer: the source's radius, or 0.2 m for shapes without one.
inline double sourceRadius(const EmitterShape& shape)
{
    if (const auto* ball = std::get_if<SphereShape>(&shape)) return ball->radius;
    if (const auto* disc = std::get_if<DiscShape>(&shape)) return disc->radius;
    return 0.2;
}

}  // namespace detail

/// `n` points over the plume of `scene` (see the file comment). A scene without emitters gets
/// one default source at the origin.
template <class T>
PlumePoints<T> plumePoints(const SceneDef& scene, std::size_t n, std::uint64_t seed = 1)
{
    std::vector<EmitterDef> sources;
    for (const EmitterEntry& entry : scene.simulation.emitters) sources.push_back(entry.def);
    if (sources.empty()) sources.emplace_back();
    const double dt = 1.0 / (scene.simulation.fps * scene.simulation.substeps);  // s

    // Tracer k belongs to emitter k mod (number of emitters) and lives lastStep[k] steps.
    const std::size_t tracers = detail::kTracers;
    std::vector<float> x(tracers), y(tracers), z(tracers);
    std::vector<std::size_t> lastStep(tracers);
    std::size_t steps = 0;
    for (std::size_t k = 0; k < tracers; ++k) {
        const std::uint32_t e = static_cast<std::uint32_t>(k % sources.size());
        const EmitterDef& source = sources[e];
        CounterRng rng(seed, e, k);
        const Vec3d at = detail::sourcePoint(source.shape, rng);
        x[k] = static_cast<float>(at.x), y[k] = static_cast<float>(at.y), z[k] = static_cast<float>(at.z);
        const double life = source.lifetime * rng.uniform(1.0 - source.lifetimeSpread, 1.0 + source.lifetimeSpread);
        lastStep[k] = static_cast<std::size_t>(life / dt);
        steps = std::max(steps, lastStep[k]);
    }
    // track[s] holds every tracer after s steps, all x, then all y, then all z.
    std::vector<std::vector<float>> track;
    track.reserve(steps + 1);
    for (std::size_t s = 0; s <= steps; ++s) {
        std::vector<float> positions(3 * tracers);
        std::copy(x.begin(), x.end(), positions.begin());
        std::copy(y.begin(), y.end(), positions.begin() + tracers);
        std::copy(z.begin(), z.end(), positions.begin() + 2 * tracers);
        track.push_back(std::move(positions));
        if (s < steps) {
            advanceSmoke(FirstOrderScheme::RK2, scene.simulation.wind,
                         Vec3Span<float>{x.data(), y.data(), z.data(), tracers}, static_cast<double>(s) * dt, dt);
        }
    }

    PlumePoints<T> points;
    for (auto* column : {&points.x, &points.y, &points.z, &points.age}) column->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        CounterRng rng(seed + 1, /*emitter=*/0, i);
        const auto k = static_cast<std::size_t>(rng.nextBits() % tracers);
        const auto s = static_cast<std::size_t>(rng.nextBits() % (lastStep[k] + 1));
        const double radius = detail::sourceRadius(sources[k % sources.size()].shape);  // m
        const Vec3d jitter = radius * detail::unitBall(rng);
        const std::vector<float>& at = track[s];
        points.x[i] = static_cast<T>(at[k] + jitter.x);
        points.y[i] = static_cast<T>(at[tracers + k] + jitter.y);
        points.z[i] = static_cast<T>(at[2 * tracers + k] + jitter.z);
        points.age[i] = static_cast<T>(static_cast<double>(s) * dt);
    }
    return points;
}

}  // namespace windfx::bench
