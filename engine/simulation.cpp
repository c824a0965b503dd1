#include "engine/simulation.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/errors.h"
#include "core/parallel.h"
#include "engine/dust_kind.h"
#include "engine/leaf_kind.h"
#include "engine/smoke_kind.h"
#include "fields/simd_kernels.h"

namespace windfx {

namespace {

std::unique_ptr<KindIntegrator> makeIntegrator(ParticleKind kind, const SceneDef& scene)
{
    switch (kind) {
        case ParticleKind::Smoke:
            return std::make_unique<SmokeIntegrator>(
                scene.smoke.scheme, scene.wind,
                Vec3f{float(scene.smoke.buoyancy.x), float(scene.smoke.buoyancy.y), float(scene.smoke.buoyancy.z)});
        case ParticleKind::Dust:
            return std::make_unique<DustIntegrator>(scene.dust, scene.wind, scene.seed, scene.forces);
        case ParticleKind::Leaves:
            return std::make_unique<LeafIntegrator>(scene.leaves, scene.wind, scene.seed, scene.forces);
    }
    return nullptr;
}

CollisionDef collisionOf(ParticleKind kind, const SceneDef& scene)
{
    switch (kind) {
        case ParticleKind::Smoke:
            return scene.smoke.collision;
        case ParticleKind::Dust:
            return scene.dust.collision;
        case ParticleKind::Leaves:
            return scene.leaves.collision;
    }
    return {};
}

}  // namespace

Simulation::Simulation(SceneDef scene) : mScene(std::move(scene)), mClock(mScene.fps, mScene.substeps)
{
    const double maxStep = 1.0 / (mScene.fps * mScene.substeps);
    for (ParticleKind kind : {ParticleKind::Smoke, ParticleKind::Dust, ParticleKind::Leaves}) {
        std::vector<Emitter> emitters;
        for (std::size_t e = 0; e < mScene.emitters.size(); ++e) {
            if (mScene.emitters[e].kind != kind) continue;
            emitters.emplace_back(mScene.emitters[e].def, static_cast<std::uint32_t>(e), mScene.seed);
        }
        if (emitters.empty()) continue;
        std::unique_ptr<KindIntegrator> integrator = makeIntegrator(kind, mScene);
        StepController controller(mScene.timeStep, integrator->schemeLimits(), maxStep, mScene.wind.smallestFeature());
        ParticleSet particles(integrator->tracksDrift(), integrator->tracksRotation());
        mPopulations.push_back(Population{kind, std::move(particles), std::move(emitters), std::move(integrator),
                                          controller, collisionOf(kind, mScene), 0});
    }
}

const ParticleSet& Simulation::particles(ParticleKind kind) const
{
    static const ParticleSet empty;
    for (const Population& p : mPopulations)
        if (p.kind == kind) return p.particles;
    return empty;
}

std::vector<const ParticleSet*> Simulation::particleSets() const
{
    std::vector<const ParticleSet*> sets;
    for (const Population& p : mPopulations) sets.push_back(&p.particles);
    return sets;
}

std::size_t Simulation::particleCount() const
{
    std::size_t n = 0;
    for (const Population& p : mPopulations) n += p.particles.size();
    return n;
}

FrameStats Simulation::lastFrameStats() const
{
    FrameStats stats;
    for (const Population& p : mPopulations) {
        stats.steps.push_back(p.stepsLastFrame);
        stats.solves += p.integrator->solveCounts().solves;
        stats.unconvergedSolves += p.integrator->solveCounts().unconverged;
    }
    return stats;
}

std::uint64_t Simulation::totalBorn() const
{
    std::uint64_t born = 0;
    for (const Population& p : mPopulations)
        for (const Emitter& e : p.emitters) born += e.state().born;
    return born;
}

SimulationState Simulation::stateWithoutParticles() const
{
    SimulationState state;
    state.frame = mFrame, state.time = time(), state.collisions = mCollisions, state.deaths = mDeaths;
    for (const Population& p : mPopulations) {
        PopulationState& s = state.populations.emplace_back();
        s.kind = p.kind;
        for (const Emitter& e : p.emitters) s.born.push_back(e.state().born);
        s.previousStep = p.controller.previousStep();
        s.integrator = p.integrator->saveState();
    }
    return state;
}

SimulationState Simulation::captureState() const
{
    SimulationState state = stateWithoutParticles();
    for (std::size_t i = 0; i < mPopulations.size(); ++i) state.populations[i].particles = mPopulations[i].particles;
    return state;
}

SimulationState Simulation::lendState()
{
    SimulationState state = stateWithoutParticles();
    for (std::size_t i = 0; i < mPopulations.size(); ++i)
        state.populations[i].particles = std::exchange(mPopulations[i].particles, ParticleSet());
    return state;
}

void Simulation::takeBackState(SimulationState&& state)
{
    if (state.frame != mFrame || state.populations.size() != mPopulations.size())
        throw std::logic_error("takeBackState: not the state lent at this frame");
    for (std::size_t i = 0; i < mPopulations.size(); ++i)
        mPopulations[i].particles = std::move(state.populations[i].particles);
}

void Simulation::restoreState(SimulationState state)
{
    auto mismatch = [](const std::string& what) {
        throw InputError("the saved state does not fit this preset (" + what + ")");
    };
    if (state.frame < 0 || state.time != mClock.frameTime(state.frame)) mismatch("another frame rate");
    if (state.populations.size() != mPopulations.size()) mismatch("another set of particle kinds");
    for (std::size_t i = 0; i < mPopulations.size(); ++i) {
        const Population& p = mPopulations[i];
        const PopulationState& s = state.populations[i];
        if (s.kind != p.kind) mismatch("another set of particle kinds");
        if (s.born.size() != p.emitters.size())
            mismatch("another number of " + std::string(particleKindName(p.kind)) + " emitters");
        if (s.particles.tracksDrift() != p.particles.tracksDrift() ||
            s.particles.tracksRotation() != p.particles.tracksRotation())
            mismatch("another " + std::string(particleKindName(p.kind)) + " integrator");
    }
    for (std::size_t i = 0; i < mPopulations.size(); ++i) {
        Population& p = mPopulations[i];
        PopulationState& s = state.populations[i];
        if (!p.integrator->restoreState(s.integrator))
            mismatch("another " + std::string(particleKindName(p.kind)) + " integrator");
        p.particles = std::move(s.particles);
        for (std::size_t e = 0; e < p.emitters.size(); ++e) p.emitters[e].restoreState(EmitterState{s.born[e]});
        p.controller.resumeAfter(s.previousStep);
        p.stepsLastFrame = 0;
    }
    mFrame = state.frame, mCollisions = state.collisions, mDeaths = state.deaths;
}

std::vector<const ParticleSet*> SimulationState::particleSets() const
{
    std::vector<const ParticleSet*> sets;
    for (const PopulationState& p : populations) sets.push_back(&p.particles);
    return sets;
}

std::size_t SimulationState::particleCount() const
{
    std::size_t n = 0;
    for (const PopulationState& p : populations) n += p.particles.size();
    return n;
}

void Simulation::advanceFrame()
{
    const std::int64_t next = mFrame + 1;
    for (Population& p : mPopulations) advance(p, mClock.frameTime(mFrame), mClock.frameTime(next));
    mFrame = next;
}

void Simulation::advance(Population& p, double t0, double tFrame)
{
    double t = t0;
    for (bool landed = false; !landed;) {
        const StepLimits limits = p.integrator->beginStep(p.particles, t);
        const Step step = p.controller.next(t, tFrame, limits);
        p.integrator->step(p.particles, step);
        age(p, step.duration());
        emit(p, step.t0, step.t1);
        collide(p);
        reap(p);
        t = step.t1, landed = step.landsOnFrame;
    }
    p.integrator->finishFrame(p.particles, tFrame);
    p.stepsLastFrame = p.controller.takeStepCount();
}

void Simulation::age(Population& population, double dt)
{
    const float h = static_cast<float>(dt);
    float* age = population.particles.age.data();
    forEachChunk(population.particles.size(), 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) age[i] += h;
    });
}

void Simulation::emit(Population& population, double t0, double t1)
{
    mBirths.clear();
    for (Emitter& e : population.emitters) e.emit(t0, t1, mBirths);
    std::size_t n = mBirths.size();
    // The cap: births beyond it are counted as dropped (ids stay those of the uncapped run).
    const std::uint64_t alive = particleCount();
    const std::uint64_t room = alive < mScene.maxParticles ? mScene.maxParticles - alive : 0;
    if (n > room) mDeaths.dropped += n - room, n = static_cast<std::size_t>(room);
    if (n == 0) return;

    ParticleSet& particles = population.particles;
    const std::size_t first = particles.size();
    particles.resize(first + n);
    std::vector<float>& duration = mBirthDurations;
    duration.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t p = first + i;
        particles.px[p] = mBirths.px[i], particles.py[p] = mBirths.py[i], particles.pz[p] = mBirths.pz[i];
        particles.vx[p] = mBirths.vx[i], particles.vy[p] = mBirths.vy[i], particles.vz[p] = mBirths.vz[i];
        duration[i] = static_cast<float>(t1 - mBirths.birthTime[i]);
        particles.age[p] = duration[i];
        particles.life[p] = mBirths.life[i];
        particles.pscale[p] = mBirths.pscale[i];
        particles.cr[p] = mBirths.cr[i], particles.cg[p] = mBirths.cg[i], particles.cb[p] = mBirths.cb[i];
        particles.id[p] = mBirths.id[i];
        particles.emitter[p] = mBirths.emitter[i];
    }
    if (population.kind != ParticleKind::Smoke) inheritWind(population, first, 0.5 * (t0 + t1));
    // Newborns move for the part of the step they were alive, sampled at mid-step.
    population.integrator->stepNewborns(particles, first, duration.data(), 0.5 * (t0 + t1));
}

void Simulation::inheritWind(Population& population, std::size_t first, double time)
{
    ParticleSet& particles = population.particles;
    const std::size_t n = particles.size() - first;
    bool any = false;
    for (const EmitterEntry& e : mScene.emitters) any = any || (e.kind == population.kind && e.def.inheritWind > 0.0);
    if (!any) return;
    std::vector<float> ux(n), uy(n), uz(n);
    sampleWind(mScene.wind, particles.positions().subspan(first, n),
               Vec3Span<float>{ux.data(), uy.data(), uz.data(), n}, time);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t p = first + i;
        const auto fraction = static_cast<float>(mScene.emitters[particles.emitter[p]].def.inheritWind);
        particles.vx[p] += fraction * ux[i], particles.vy[p] += fraction * uy[i], particles.vz[p] += fraction * uz[i];
    }
}

void Simulation::collide(Population& population)
{
    mCollisions += resolveCollisions(mScene.wind.obstacles(), population.collision,
                                     population.kind != ParticleKind::Smoke, population.particles, mKilled);
}

void Simulation::reap(Population& population)
{
    ParticleSet& particles = population.particles;
    const std::size_t n = particles.size();
    mDead.resize(n);
    const ParticleSet& p = particles;
    const DeathMarkInput input{{p.px.data(), p.py.data(), p.pz.data()},
                               {p.vx.data(), p.vy.data(), p.vz.data()},
                               p.age.data(),
                               p.life.data(),
                               mKilled.data(),
                               {float(mScene.domainMin.x), float(mScene.domainMin.y), float(mScene.domainMin.z)},
                               {float(mScene.domainMax.x), float(mScene.domainMax.y), float(mScene.domainMax.z)},
                               mScene.killOutsideDomain};
    // The SIMD kernel marks each particle with why it dies and counts the causes per chunk
    // (scalar code with the same rule stayed unvectorised, the largest cost of a smoke step
    // after the wind); integer sums of the chunks' counts do not depend on their order.
    constexpr std::size_t kChunk = 4096;
    std::vector<std::array<std::uint64_t, 5>> counts((n + kChunk - 1) / kChunk);
    const SimdKernels& kernels = simdKernels();
    forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
        std::array<std::uint64_t, 5>& c = counts[begin / kChunk];
        c.fill(0);
        kernels.deathMarks(input, begin, end, mDead.data(), c.data());
    });
    DeathCounts step;
    for (const auto& c : counts) step.age += c[1], step.outside += c[2], step.nonFinite += c[3], step.collision += c[4];
    mDeaths.age += step.age, mDeaths.outside += step.outside, mDeaths.nonFinite += step.nonFinite;
    mDeaths.collision += step.collision;
    if (step.total() == 0) return;
    particles.removeIf(mDead);
}

}  // namespace windfx
