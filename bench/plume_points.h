#pragma once
// Test points for the benchmarks: a snapshot-like cloud spread over a preset's plume, so the
// wind is evaluated where a simulation would evaluate it.
//
// Point i of emitter e (taken round-robin) gets an age a uniform in [0, T), T the emitter's
// longest lifetime, and sits at
//   c_e + U a + (r_e + ½ A a) ξ,
// where c_e, r_e are the emitter ball's centre and radius, U the sum of the uniform winds, A the
// sum of the curl-noise speed scales (the plume widens as the eddies spread it), and ξ uniform in
// the unit ball. The envelope is a rough picture of the plume, not a simulation; it is enough
// because a field evaluation costs the same wherever it is made (no tables, no branches on
// position), so where exactly the points lie only matters to make them realistic.
//
// The randomness is counter-based on (seed, emitter, i), like the emitters', so a point set
// depends only on its size and seed.
#include <cmath>
#include <cstddef>
#include <numbers>
#include <variant>
#include <vector>

#include "core/vec3.h"
#include "emitters/counter_rng.h"
#include "engine/scene.h"

namespace windfx::bench {

template <class T>
struct PlumePoints {
    std::vector<T> x, y, z;  // m
    std::vector<T> age;      // s since the point's notional birth

    std::size_t size() const { return x.size(); }
    Vec3Span<T> span() { return {x.data(), y.data(), z.data(), size()}; }
    Vec3Span<const T> span() const { return {x.data(), y.data(), z.data(), size()}; }
};

/// `n` points over the plume of `scene` (see the file comment). Throws nothing; a scene
/// without emitters gets points around the origin.
template <class T>
PlumePoints<T> plumePoints(const SceneDef& scene, std::size_t n, std::uint64_t seed = 1)
{
    Vec3d meanWind{0.0, 0.0, 0.0};  // m/s
    double noiseSpeed = 0.0;        // m/s
    for (const WindPrimitive& primitive : scene.wind.primitives()) {
        if (const auto* uniform = std::get_if<UniformFlow>(&primitive)) {
            meanWind = meanWind + uniform->def().velocity;
        } else if (const auto* noise = std::get_if<CurlNoise>(&primitive)) {
            noiseSpeed += noise->def().amplitude;
        }
    }
    std::vector<SphereEmitterDef> sources;
    for (const EmitterEntry& entry : scene.emitters) sources.push_back(entry.sphere);
    if (sources.empty()) sources.emplace_back();

    PlumePoints<T> points;
    for (auto* column : {&points.x, &points.y, &points.z, &points.age}) column->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t e = static_cast<std::uint32_t>(i % sources.size());
        const SphereEmitterDef& source = sources[e];
        CounterRng rng(seed, e, i);
        const double oldest = source.lifetime * (1.0 + source.lifetimeSpread);  // s
        const double age = rng.uniform(0.0, oldest);
        // Uniform in the ball: radius ∝ cube root (volume grows as r³), direction uniform on S².
        const double radius = (source.radius + 0.5 * noiseSpeed * age) * std::cbrt(rng.uniform());
        const double cosTheta = rng.uniform(-1.0, 1.0);
        const double sinTheta = std::sqrt(1.0 - cosTheta * cosTheta);
        const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
        const Vec3d at = source.center + age * meanWind +
                         radius * Vec3d{sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
        points.x[i] = static_cast<T>(at.x);
        points.y[i] = static_cast<T>(at.y);
        points.z[i] = static_cast<T>(at.z);
        points.age[i] = static_cast<T>(age);
    }
    return points;
}

}  // namespace windfx::bench
