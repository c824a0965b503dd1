#include "engine/sim/kinds/smoke_kind.h"

#include <algorithm>

#include <bit>
#include <utility>

#include "core/largest_length.h"
#include "core/parallel.h"
#include "engine/sim/particles/wind_velocity.h"
#include "engine/sim/schemes/butcher_tableau.h"

namespace windfx {

namespace {

// Particles per parallel task; stage buffers for a chunk live on the stack.
constexpr std::size_t kChunk = 512;

struct Stage {
    float x[kChunk], y[kChunk], z[kChunk];
    Vec3Span<float> span(std::size_t n) { return {x, y, z, n}; }
};

template <FirstOrderScheme S>
constexpr const auto& tableau()
{
    if constexpr (S == FirstOrderScheme::Euler) return kForwardEulerTableau;
    if constexpr (S == FirstOrderScheme::RK2) return kMidpointTableau;
    if constexpr (S == FirstOrderScheme::RK3) return kKutta3Tableau;
    if constexpr (S == FirstOrderScheme::RK4) return kClassic4Tableau;
}

// One step for positions p (n ≤ kChunk) with per-particle durations h(i); stage s is sampled
// at time stageTime(c_s). When `first` is given it is stage 0, u(p, t₀), already sampled.
template <FirstOrderScheme S, class Duration, class StageTime>
void stepChunk(const WindField& wind, Vec3f buoyancy, Vec3Span<float> p, Duration h, StageTime stageTime,
               Vec3Span<const float> first = {}, Vec3Span<float> start = {})
{
    if (start.x) {
        // The chunk's positions before the step, copied while they are in cache.
        std::copy(p.x, p.x + p.size, start.x);
        std::copy(p.y, p.y + p.size, start.y);
        std::copy(p.z, p.z + p.size, start.z);
    }
    constexpr auto& tab = tableau<S>();
    constexpr int stages = tab.kStages;
    const std::size_t n = p.size;
    Stage k[stages], y;
    for (int s = 0; s < stages; ++s) {
        if (s == 0 && first.x) {
            for (std::size_t i = 0; i < n; ++i) k[0].x[i] = first.x[i], k[0].y[i] = first.y[i], k[0].z[i] = first.z[i];
            continue;
        }
        for (std::size_t i = 0; i < n; ++i) {
            float dx = 0, dy = 0, dz = 0;
            for (int j = 0; j < s; ++j) {
                const float a = static_cast<float>(tab.a[s][j]);
                dx += a * k[j].x[i], dy += a * k[j].y[i], dz += a * k[j].z[i];
            }
            y.x[i] = p.x[i] + h(i) * dx, y.y[i] = p.y[i] + h(i) * dy, y.z[i] = p.z[i] + h(i) * dz;
        }
        WindVelocity{&wind, buoyancy, stageTime(tab.c[s])}.sample(y.span(n), k[s].span(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
        float dx = 0, dy = 0, dz = 0;
        for (int s = 0; s < stages; ++s) {
            const float b = static_cast<float>(tab.b[s]);
            dx += b * k[s].x[i], dy += b * k[s].y[i], dz += b * k[s].z[i];
        }
        p.x[i] += h(i) * dx, p.y[i] += h(i) * dy, p.z[i] += h(i) * dz;
    }
}

template <class Body>
void dispatch(FirstOrderScheme scheme, const Body& body)
{
    switch (scheme) {
        case FirstOrderScheme::Euler:
            body.template operator()<FirstOrderScheme::Euler>();
            break;
        case FirstOrderScheme::RK2:
            body.template operator()<FirstOrderScheme::RK2>();
            break;
        case FirstOrderScheme::RK3:
            body.template operator()<FirstOrderScheme::RK3>();
            break;
        case FirstOrderScheme::RK4:
            body.template operator()<FirstOrderScheme::RK4>();
            break;
    }
}

}  // namespace

void advanceSmoke(FirstOrderScheme scheme, const WindField& wind, Vec3Span<float> positions, double t0, double dt,
                  Vec3Span<const float> windAtStart, Vec3f buoyancy, Vec3Span<float> start)
{
    const float h = static_cast<float>(dt);
    dispatch(scheme, [&]<FirstOrderScheme S>() {
        forEachChunk(positions.size, kChunk, [&](std::size_t begin, std::size_t end) {
            stepChunk<S>(
                wind, buoyancy, positions.subspan(begin, end - begin), [h](std::size_t) { return h; },
                [t0, dt](double c) { return t0 + c * dt; },
                windAtStart.x ? windAtStart.subspan(begin, end - begin) : Vec3Span<const float>{},
                start.x ? start.subspan(begin, end - begin) : Vec3Span<float>{});
        });
    });
}

void advanceSmokePartial(FirstOrderScheme scheme, const WindField& wind, Vec3Span<float> positions,
                         const float* duration, double time, Vec3f buoyancy)
{
    dispatch(scheme, [&]<FirstOrderScheme S>() {
        forEachChunk(positions.size, kChunk, [&](std::size_t begin, std::size_t end) {
            const float* h = duration + begin;
            stepChunk<S>(
                wind, buoyancy, positions.subspan(begin, end - begin), [h](std::size_t i) { return h[i]; },
                [time](double) { return time; });
        });
    });
}

void sampleWind(const WindField& wind, Vec3Span<const float> positions, Vec3Span<float> velocities, double time)
{
    forEachChunk(positions.size, kChunk, [&](std::size_t begin, std::size_t end) {
        wind.sample<float>(time, positions.subspan(begin, end - begin), velocities.subspan(begin, end - begin));
    });
}

StepLimits SmokeIntegrator::beginStep(ParticleSet& particles, double t)
{
    if (!(mVelocityCurrent && mVelocityTime == t)) sampleVelocity(particles, t);
    mVelocityCurrent = true, mVelocityTime = t;
    StepLimits limits;
    limits.speed = largestLength<float>(particles.velocities());
    return limits;
}

void SmokeIntegrator::step(ParticleSet& particles, const Step& step)
{
    advanceSmoke(mScheme, mWind, particles.positions(), step.t0, step.duration(), particles.velocities(), mBuoyancy);
    mVelocityCurrent = false;
}

void SmokeIntegrator::stepRecordingStart(ParticleSet& particles, const Step& step, Vec3Span<float> start)
{
    advanceSmoke(mScheme, mWind, particles.positions(), step.t0, step.duration(), particles.velocities(), mBuoyancy,
                 start);
    mVelocityCurrent = false;
}

void SmokeIntegrator::stepNewborns(ParticleSet& particles, std::size_t first, const float* durations, double time)
{
    const std::size_t n = particles.size() - first;
    advanceSmokePartial(mScheme, mWind, particles.positions().subspan(first, n), durations, time, mBuoyancy);
    mVelocityCurrent = false;
}

void SmokeIntegrator::sampleVelocity(ParticleSet& particles, double t)
{
    WindVelocity{&mWind, mBuoyancy, t}.sampleInParallel(std::as_const(particles).positions(), particles.velocities());
}

void SmokeIntegrator::finishFrame(ParticleSet& particles, double t)
{
    mVelocityCurrent = false;
    if (!particles.keepsVelocity()) return;  // found from P when read (ParticleSet::velocityAt)
    sampleVelocity(particles, t);
    mVelocityCurrent = true, mVelocityTime = t;
}

void SmokeIntegrator::saveKindState(std::vector<std::uint64_t>& words) const
{
    words.push_back(mVelocityCurrent ? 1 : 0);
    words.push_back(std::bit_cast<std::uint64_t>(mVelocityTime));
}

bool SmokeIntegrator::restoreKindState(std::span<const std::uint64_t> words)
{
    if (words.size() != 2 || words[0] > 1) return false;
    // Sampled again rather than trusted: a state written before smoke kept no v between frames
    // says v is current, but the restored set holds no velocity columns. The wind gives the same
    // bits again.
    mVelocityCurrent = false;
    mVelocityTime = std::bit_cast<double>(words[1]);
    return true;
}

}  // namespace windfx
