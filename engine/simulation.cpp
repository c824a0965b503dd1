#include "engine/simulation.h"

#include "core/parallel.h"
#include "engine/smoke_kind.h"

namespace windfx {

Simulation::Simulation(SceneDef scene) : mScene(std::move(scene)), mClock(mScene.fps, mScene.substeps)
{
    for (std::size_t e = 0; e < mScene.emitters.size(); ++e) {
        mEmitters.emplace_back(mScene.emitters[e].sphere, static_cast<std::uint32_t>(e), mScene.seed);
    }
}

std::uint64_t Simulation::totalBorn() const
{
    std::uint64_t born = 0;
    for (const SphereEmitter& e : mEmitters) born += e.state().born;
    return born;
}

void Simulation::advanceFrame()
{
    const std::int64_t next = mFrame + 1;
    for (int s = 0; s < mScene.substeps; ++s) {
        step(mClock.substepTime(next, s), mClock.substepTime(next, s + 1));
    }
    mFrame = next;
    sampleWind(mScene.wind, mParticles.positions(), mParticles.velocities(), time());
}

void Simulation::step(double t0, double t1)
{
    integrate(t0, t1);
    age(t1 - t0);
    emit(t0, t1);
    reap();
}

void Simulation::integrate(double t0, double t1)
{
    advanceSmoke(mScene.scheme, mScene.wind, mParticles.positions(), t0, t1 - t0);
}

void Simulation::age(double dt)
{
    const float h = static_cast<float>(dt);
    float* age = mParticles.age.data();
    forEachChunk(mParticles.size(), 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) age[i] += h;
    });
}

void Simulation::emit(double t0, double t1)
{
    mBirths.clear();
    for (SphereEmitter& e : mEmitters) e.emit(t0, t1, mBirths);
    const std::size_t n = mBirths.size();
    if (n == 0) return;

    const std::size_t first = mParticles.size();
    mParticles.resize(first + n);
    std::vector<float>& duration = mBirthDurations;
    duration.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t p = first + i;
        mParticles.px[p] = mBirths.px[i], mParticles.py[p] = mBirths.py[i], mParticles.pz[p] = mBirths.pz[i];
        mParticles.vx[p] = mParticles.vy[p] = mParticles.vz[p] = 0.0f;
        duration[i] = static_cast<float>(t1 - mBirths.birthTime[i]);
        mParticles.age[p] = duration[i];
        mParticles.life[p] = mBirths.life[i];
        mParticles.pscale[p] = mBirths.pscale[i];
        mParticles.id[p] = mBirths.id[i];
        mParticles.emitter[p] = mBirths.emitter[i];
    }
    // Newborns move for the part of the step they were alive, sampled at mid-step.
    advanceSmokePartial(mScene.scheme, mScene.wind, mParticles.positions().subspan(first, n), duration.data(),
                        0.5 * (t0 + t1));
}

void Simulation::reap()
{
    const std::size_t n = mParticles.size();
    mDead.resize(n);
    const float* age = mParticles.age.data();
    const float* life = mParticles.life.data();
    std::uint8_t* dead = mDead.data();
    forEachChunk(n, 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) dead[i] = age[i] >= life[i] ? 1 : 0;
    });
    mDied += mParticles.removeIf(mDead);
}

}  // namespace windfx
