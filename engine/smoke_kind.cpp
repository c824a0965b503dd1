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

// An explicit Runge–Kutta scheme as its Butcher tableau: stage s is evaluated at
//   y_s = x₀ + h Σ_{j<s} a_sj k_j,  t₀ + c_s h,   k_s = u(y_s, t),   and x₁ = x₀ + h Σ_s b_s k_s.
template <int Stages>
struct Tableau {
    float a[Stages][Stages];
    float b[Stages];
    float c[Stages];
};

// Forward Euler: first order.
constexpr Tableau<1> kEuler{{{0}}, {1}, {0}};
// Explicit midpoint: second order.
constexpr Tableau<2> kMidpoint{{{0, 0}, {0.5f, 0}}, {0, 1}, {0, 0.5f}};
// Kutta's third-order method.
constexpr Tableau<3> kKutta3{{{0, 0, 0}, {0.5f, 0, 0}, {-1, 2, 0}}, {1.0f / 6, 4.0f / 6, 1.0f / 6}, {0, 0.5f, 1}};
// The classical fourth-order method.
constexpr Tableau<4> kClassic4{{{0, 0, 0, 0}, {0.5f, 0, 0, 0}, {0, 0.5f, 0, 0}, {0, 0, 1, 0}},
                               {1.0f / 6, 2.0f / 6, 2.0f / 6, 1.0f / 6},
                               {0, 0.5f, 0.5f, 1}};

template <Scheme S>
constexpr const auto& tableau()
{
    if constexpr (S == Scheme::Euler) return kEuler;
    if constexpr (S == Scheme::RK2) return kMidpoint;
    if constexpr (S == Scheme::RK3) return kKutta3;
    if constexpr (S == Scheme::RK4) return kClassic4;
}

// One step for positions p (n ≤ kChunk) with per-particle durations h(i); stage s is sampled
// at time stageTime(c_s).
template <Scheme S, class Duration, class StageTime>
void stepChunk(const WindField& wind, Vec3Span<float> p, Duration h, StageTime stageTime)
{
    constexpr auto& tab = tableau<S>();
    constexpr int stages = sizeof(tab.b) / sizeof(tab.b[0]);
    const std::size_t n = p.size;
    Stage k[stages], y;
    for (int s = 0; s < stages; ++s) {
        for (std::size_t i = 0; i < n; ++i) {
            float dx = 0, dy = 0, dz = 0;
            for (int j = 0; j < s; ++j) {
                dx += tab.a[s][j] * k[j].x[i], dy += tab.a[s][j] * k[j].y[i], dz += tab.a[s][j] * k[j].z[i];
            }
            y.x[i] = p.x[i] + h(i) * dx, y.y[i] = p.y[i] + h(i) * dy, y.z[i] = p.z[i] + h(i) * dz;
        }
        wind.sample<float>(stageTime(tab.c[s]), y.span(n), k[s].span(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
        float dx = 0, dy = 0, dz = 0;
        for (int s = 0; s < stages; ++s)
            dx += tab.b[s] * k[s].x[i], dy += tab.b[s] * k[s].y[i], dz += tab.b[s] * k[s].z[i];
        p.x[i] += h(i) * dx, p.y[i] += h(i) * dy, p.z[i] += h(i) * dz;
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
        case Scheme::RK3:
            body.template operator()<Scheme::RK3>();
            break;
        case Scheme::RK4:
            body.template operator()<Scheme::RK4>();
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
                wind, positions.subspan(begin, end - begin), [h](std::size_t) { return h; },
                [t0, dt](float c) { return t0 + double(c) * dt; });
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
                wind, positions.subspan(begin, end - begin), [h](std::size_t i) { return h[i]; },
                [time](float) { return time; });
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
