#include "engine/smoke_kind.h"

#include "core/parallel.h"

namespace windfx {

namespace {

// Particles per parallel task; stage buffers for a chunk live on the stack.
constexpr std::size_t kChunk = 512;

struct Stage {
    float x[kChunk], y[kChunk], z[kChunk];
    Vec3Span<float> span(std::size_t n) { return {x, y, z, n}; }
};

// One step for positions p (n ≤ kChunk) with per-particle durations h(i).
template <Scheme S, class Duration>
void stepChunk(const WindField& wind, Vec3Span<float> p, double t0, Duration h, double stageTime)
{
    const std::size_t n = p.size;
    Stage k;
    if constexpr (S == Scheme::Euler) {
        // x₁ = x₀ + h u(x₀, t₀)
        wind.sample<float>(t0, p, k.span(n));
        for (std::size_t i = 0; i < n; ++i) {
            p.x[i] += h(i) * k.x[i], p.y[i] += h(i) * k.y[i], p.z[i] += h(i) * k.z[i];
        }
    } else if constexpr (S == Scheme::RK2) {
        // Midpoint: k₁ = u(x₀, t₀), x½ = x₀ + ½h k₁, x₁ = x₀ + h u(x½, t₀ + ½h)
        Stage mid;
        wind.sample<float>(t0, p, k.span(n));
        for (std::size_t i = 0; i < n; ++i) {
            const float half = 0.5f * h(i);
            mid.x[i] = p.x[i] + half * k.x[i], mid.y[i] = p.y[i] + half * k.y[i], mid.z[i] = p.z[i] + half * k.z[i];
        }
        wind.sample<float>(stageTime, mid.span(n), k.span(n));
        for (std::size_t i = 0; i < n; ++i) {
            p.x[i] += h(i) * k.x[i], p.y[i] += h(i) * k.y[i], p.z[i] += h(i) * k.z[i];
        }
    }
}

template <class Body>
void dispatch(Scheme scheme, const Body& body)
{
    switch (scheme) {
        case Scheme::Euler:
            body.template operator()<Scheme::Euler>();
            break;
        case Scheme::RK2:
            body.template operator()<Scheme::RK2>();
            break;
    }
}

}  // namespace

void advanceSmoke(Scheme scheme, const WindField& wind, Vec3Span<float> positions, double t0, double dt)
{
    const float h = static_cast<float>(dt);
    dispatch(scheme, [&]<Scheme S>() {
        forEachChunk(positions.size, kChunk, [&](std::size_t begin, std::size_t end) {
            stepChunk<S>(
                wind, positions.subspan(begin, end - begin), t0, [h](std::size_t) { return h; }, t0 + 0.5 * dt);
        });
    });
}

void advanceSmokePartial(Scheme scheme, const WindField& wind, Vec3Span<float> positions, const float* duration,
                         double time)
{
    dispatch(scheme, [&]<Scheme S>() {
        forEachChunk(positions.size, kChunk, [&](std::size_t begin, std::size_t end) {
            const float* h = duration + begin;
            stepChunk<S>(
                wind, positions.subspan(begin, end - begin), time, [h](std::size_t i) { return h[i]; }, time);
        });
    });
}

void sampleWind(const WindField& wind, Vec3Span<const float> positions, Vec3Span<float> velocities, double time)
{
    forEachChunk(positions.size, kChunk, [&](std::size_t begin, std::size_t end) {
        wind.sample<float>(time, positions.subspan(begin, end - begin), velocities.subspan(begin, end - begin));
    });
}

}  // namespace windfx
