#include "engine/sim/simulation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <utility>

#include <tbb/task_arena.h>

#include "core/errors.h"
#include "core/parallel.h"
#include "engine/sim/kinds/dust_kind.h"
#include "engine/sim/kinds/leaf_kind.h"
#include "engine/sim/kinds/smoke_kind.h"
#include "engine/sim/reap_kernels.h"

namespace windfx {

namespace {

std::unique_ptr<KindIntegrator> makeIntegrator(ParticleKind kind, const SimulationDef& def)
{
    switch (kind) {
        case ParticleKind::Smoke:
            return std::make_unique<SmokeIntegrator>(
                def.smoke.scheme, def.wind,
                Vec3f{float(def.smoke.buoyancy.x), float(def.smoke.buoyancy.y), float(def.smoke.buoyancy.z)});
        case ParticleKind::Dust:
            return std::make_unique<DustIntegrator>(def.dust, def.wind, def.seed, def.forces);
        case ParticleKind::Leaves:
            return std::make_unique<LeafIntegrator>(def.leaves, def.wind, def.seed, def.forces);
    }
    return nullptr;
}

CollisionDef collisionOf(ParticleKind kind, const SimulationDef& def)
{
    switch (kind) {
        case ParticleKind::Smoke:
            return def.smoke.collision;
        case ParticleKind::Dust:
            return def.dust.collision;
        case ParticleKind::Leaves:
            return def.leaves.collision;
    }
    return {};
}

void ageParticles(ParticleSet& particles, double dt)
{
    const float h = static_cast<float>(dt);
    float* age = particles.age.data();
    forEachChunk(particles.size(), 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) age[i] += h;
    });
}

}  // namespace

Simulation::Simulation(SimulationDef def, Shard shard)
    : mDef(std::move(def)), mClock(mDef.fps, mDef.substeps), mShard(shard)
{
    const std::uint32_t cohorts = mDef.timeStep.cohorts;
    if (shard.count == 0 || shard.rank >= shard.count)
        throw InputError("shard " + std::to_string(shard.rank) + "/" + std::to_string(shard.count) +
                         ": expected R/N with 0 <= R < N");
    if (shard.count > cohorts) {
        throw InputError("a run with [time_step] cohorts = " + std::to_string(cohorts) + " splits into at most " +
                         std::to_string(cohorts) + " shards, not " + std::to_string(shard.count) +
                         "; raise cohorts (it changes the particles' steps)");
    }
    for (ParticleKind kind : {ParticleKind::Smoke, ParticleKind::Dust, ParticleKind::Leaves}) {
        for (const EmitterEntry& e : mDef.emitters) {
            if (e.kind == kind) {
                mKinds.push_back(kind);
                break;
            }
        }
    }
    std::vector<const EmitterDef*> emitterDefs;
    for (const EmitterEntry& e : mDef.emitters) emitterDefs.push_back(&e.def);
    mAppearance = std::make_shared<const ParticleAppearance>(particleAppearance(emitterDefs, mDef.seed));
    const double maxStep = 1.0 / (mDef.fps * mDef.substeps);
    for (std::uint32_t c = 0; c < cohorts; ++c) {
        if (!ownsCohort(shard, c)) continue;
        Cohort& cohort = mCohorts.emplace_back();
        cohort.index = c;
        cohort.maxParticles = cohortShare(mDef.maxParticles, cohorts, c);
        for (ParticleKind kind : mKinds) {
            std::vector<Emitter> emitters;
            for (std::size_t e = 0; e < mDef.emitters.size(); ++e) {
                if (mDef.emitters[e].kind != kind) continue;
                emitters.emplace_back(mDef.emitters[e].def, static_cast<std::uint32_t>(e), mDef.seed,
                                      Shard{c, cohorts});
            }
            std::unique_ptr<KindIntegrator> integrator = makeIntegrator(kind, mDef);
            StepController controller(mDef.timeStep, integrator->schemeLimits(), maxStep, mDef.wind.smallestFeature());
            ParticleSet particles(integrator->tracksDrift(), integrator->tracksRotation(), mDef.recordHits);
            particles.deriveAppearance(mAppearance);
            if (kind == ParticleKind::Smoke) particles.findVelocityFromWind(smokeVelocityAt(mClock.frameTime(0)));
            cohort.populations.push_back(Population{kind, std::move(particles), std::move(emitters),
                                                    std::move(integrator), controller, collisionOf(kind, mDef), 0});
        }
    }
}

void Simulation::keepSmokeVelocity()
{
    mSmokeKeepsVelocity = true;
    for (Cohort& c : mCohorts)
        for (Population& p : c.populations)
            if (p.kind == ParticleKind::Smoke) p.particles.keepVelocityOfTheWind();
}

ParticleSet Simulation::particles(ParticleKind kind) const
{
    std::vector<const ParticleSet*> parts;
    for (const Cohort& c : mCohorts)
        for (const Population& p : c.populations)
            if (p.kind == kind) parts.push_back(&p.particles);
    ParticleSet all;
    all.assignConcatenation(parts);
    if (!all.keepsVelocity()) all.keepVelocityOfTheWind();
    return all;
}

std::size_t Simulation::particleCount() const
{
    std::size_t n = 0;
    for (const Cohort& c : mCohorts) n += c.particleCount();
    return n;
}

FrameStats Simulation::lastFrameStats() const
{
    FrameStats stats;
    stats.steps.assign(mKinds.size(), 0);
    for (const Cohort& c : mCohorts) {
        for (std::size_t k = 0; k < c.populations.size(); ++k) {
            const Population& p = c.populations[k];
            stats.steps[k] = std::max(stats.steps[k], p.stepsLastFrame);
            stats.solves += p.integrator->solveCounts().solves;
            stats.unconvergedSolves += p.integrator->solveCounts().unconverged;
        }
    }
    return stats;
}

std::string Simulation::describeSteps() const
{
    const FrameStats stats = lastFrameStats();
    std::string text;
    for (std::size_t k = 0; k < mKinds.size(); ++k) {
        if (!text.empty()) text += ' ';
        text += std::string(particleKindName(mKinds[k])) + ":" + std::to_string(stats.steps[k]);
    }
    return text;
}

std::uint64_t Simulation::totalBorn() const
{
    std::uint64_t born = 0;
    for (const Cohort& c : mCohorts)
        for (const Population& p : c.populations)
            for (const Emitter& e : p.emitters)
                born += ownedBirths(Shard{c.index, mDef.timeStep.cohorts}, e.index(), e.state().born);
    return born;
}

std::uint64_t Simulation::collisions() const
{
    std::uint64_t n = mCollisionsBefore;
    for (const Cohort& c : mCohorts) n += c.collisions;
    return n;
}

std::vector<std::uint64_t> Simulation::hitsPerObstacle() const
{
    std::vector<std::uint64_t> hits(mDef.wind.obstacles().size(), 0);
    for (std::size_t k = 0; k < hits.size() && k < mHitsBefore.size(); ++k) hits[k] = mHitsBefore[k];
    for (const Cohort& c : mCohorts)
        for (std::size_t k = 0; k < hits.size() && k < c.hitsPerObstacle.size(); ++k) hits[k] += c.hitsPerObstacle[k];
    return hits;
}

DeathCounts Simulation::deaths() const
{
    DeathCounts d = mDeathsBefore;
    for (const Cohort& c : mCohorts) d.add(c.deaths);
    return d;
}

SimulationState Simulation::stateWithoutParticles() const
{
    SimulationState state;
    state.frame = mFrame, state.time = time(), state.collisions = collisions(), state.deaths = deaths();
    state.hitsPerObstacle = hitsPerObstacle();
    state.cohorts = mDef.timeStep.cohorts, state.shard = mShard;
    for (std::size_t k = 0; k < mKinds.size(); ++k) {
        PopulationState& s = state.populations.emplace_back();
        s.kind = mKinds[k];
        for (const Cohort& c : mCohorts) {
            const Population& p = c.populations[k];
            CohortState& part = s.cohorts.emplace_back();
            part.cohort = c.index;
            part.count = p.particles.size();
            for (const Emitter& e : p.emitters) part.born.push_back(e.state().born);
            part.previousStep = p.controller.previousStep();
            part.integrator = p.integrator->saveState();
        }
    }
    return state;
}

SimulationState Simulation::captureState() const
{
    SimulationState state;
    captureState(state);
    return state;
}

void Simulation::captureState(SimulationState& into) const
{
    std::vector<ParticleSet> kept;
    for (PopulationState& p : into.populations) kept.push_back(std::move(p.particles));
    into = stateWithoutParticles();
    for (std::size_t k = 0; k < mKinds.size(); ++k) {
        ParticleSet& all = into.populations[k].particles;
        if (k < kept.size()) all = std::move(kept[k]);
        std::vector<const ParticleSet*> parts;
        for (const Cohort& c : mCohorts) parts.push_back(&c.populations[k].particles);
        all.assignConcatenation(parts);
    }
}

SimulationState Simulation::lendState()
{
    SimulationState state = stateWithoutParticles();
    for (std::size_t k = 0; k < mKinds.size(); ++k)
        for (const Cohort& c : mCohorts) state.populations[k].lent.push_back(&c.populations[k].particles);
    return state;
}

void Simulation::takeBackState(SimulationState&& state)
{
    if (state.frame != mFrame || state.populations.size() != mKinds.size())
        throw std::logic_error("takeBackState: not the state lent at this frame");
    for (PopulationState& p : state.populations) p.lent.clear();
}

void Simulation::restoreState(SimulationState state)
{
    auto mismatch = [](const std::string& what) {
        throw InputError("the saved state does not fit this preset (" + what + ")");
    };
    if (state.frame < 0 || state.time != mClock.frameTime(state.frame)) mismatch("another frame rate");
    if (state.cohorts != mDef.timeStep.cohorts) mismatch("another number of cohorts");
    if (state.shard.rank != mShard.rank || state.shard.count != mShard.count) mismatch("another shard");
    if (state.populations.size() != mKinds.size()) mismatch("another set of particle kinds");
    for (std::size_t k = 0; k < mKinds.size(); ++k) {
        const PopulationState& s = state.populations[k];
        if (s.kind != mKinds[k]) mismatch("another set of particle kinds");
        if (s.cohorts.size() != mCohorts.size()) mismatch("another number of cohorts");
        std::uint64_t count = 0;
        for (std::size_t i = 0; i < mCohorts.size(); ++i) {
            const Population& p = mCohorts[i].populations[k];
            const CohortState& part = s.cohorts[i];
            if (part.cohort != mCohorts[i].index) mismatch("another set of cohorts");
            if (part.born.size() != p.emitters.size())
                mismatch("another number of " + std::string(particleKindName(p.kind)) + " emitters");
            count += part.count;
        }
        if (count != s.particles.size()) mismatch("particle counts that do not add up");
        if (s.particles.tracksDrift() != mCohorts.front().populations[k].particles.tracksDrift() ||
            s.particles.tracksRotation() != mCohorts.front().populations[k].particles.tracksRotation())
            mismatch("another " + std::string(particleKindName(mKinds[k])) + " integrator");
    }
    for (std::size_t k = 0; k < mKinds.size(); ++k) {
        PopulationState& s = state.populations[k];
        // A state that keeps pscale and colour columns (written before they were derived) hands
        // them to no one: the emitters drew the same values, found again from the ids.
        // A saved state keeps no hits (state_file.h): they are the frame's, cleared before the next.
        s.particles.setTracksHits(mDef.recordHits);
        std::vector<ParticleSet*> parts;
        std::vector<std::size_t> counts;
        for (std::size_t i = 0; i < mCohorts.size(); ++i) {
            Population& p = mCohorts[i].populations[k];
            const CohortState& part = s.cohorts[i];
            if (!p.integrator->restoreState(part.integrator))
                mismatch("another " + std::string(particleKindName(p.kind)) + " integrator");
            for (std::size_t e = 0; e < p.emitters.size(); ++e) p.emitters[e].restoreState(EmitterState{part.born[e]});
            p.controller.resumeAfter(part.previousStep);
            p.stepsLastFrame = 0;
            parts.push_back(&p.particles);
            counts.push_back(part.count);
        }
        // Smoke's v, stored or not, is the wind at P: the cohorts take no velocity columns from the
        // state, and a simulation that keeps them samples them again (the same bits).
        const bool smoke = mKinds[k] == ParticleKind::Smoke;
        if (smoke)
            for (ParticleSet* part : parts) part->findVelocityFromWind(smokeVelocityAt(state.time));
        s.particles.scatter(parts, counts);
        if (smoke && mSmokeKeepsVelocity)
            for (ParticleSet* part : parts) part->keepVelocityOfTheWind();
    }
    for (Cohort& c : mCohorts) c.collisions = 0, c.hitsPerObstacle.clear(), c.deaths = {};
    mFrame = state.frame, mCollisionsBefore = state.collisions, mDeathsBefore = state.deaths;
    mHitsBefore = state.hitsPerObstacle;
}

std::vector<const ParticleSet*> PopulationState::sets() const
{
    if (!lent.empty()) return lent;
    return {&particles};
}

std::size_t PopulationState::size() const
{
    std::size_t n = 0;
    for (const ParticleSet* s : sets()) n += s->size();
    return n;
}

std::vector<const ParticleSet*> SimulationState::particleSets() const
{
    std::vector<const ParticleSet*> all;
    for (const PopulationState& p : populations)
        for (const ParticleSet* s : p.sets()) all.push_back(s);
    return all;
}

std::vector<ParticleKind> SimulationState::particleSetKinds() const
{
    std::vector<ParticleKind> kinds;
    for (const PopulationState& p : populations) kinds.insert(kinds.end(), p.sets().size(), p.kind);
    return kinds;
}

std::size_t SimulationState::particleCount() const
{
    std::size_t n = 0;
    for (const PopulationState& p : populations) n += p.size();
    return n;
}

void Simulation::advanceFrame()
{
    const std::int64_t next = mFrame + 1;
    const double t0 = mClock.frameTime(mFrame), t1 = mClock.frameTime(next);
    // Cohorts never meet, so they run side by side; a failure is rethrown from the lowest cohort
    // that failed, so which error is reported does not depend on the schedule either.
    // Isolated, so a thread waiting for a cohort takes no task of the frame writer running beside
    // it (a long one would hold the frame up).
    std::vector<std::exception_ptr> failures(mCohorts.size());
    tbb::this_task_arena::isolate([&] {
        forEachChunk(mCohorts.size(), 1, [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i < end; ++i) {
                try {
                    const StepScratchPool::Lease scratch = mScratch->lend();
                    for (Population& p : mCohorts[i].populations) advance(mCohorts[i], p, *scratch, t0, t1);
                } catch (...) {
                    failures[i] = std::current_exception();
                }
            }
        });
    });
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
    mFrame = next;
}

void Simulation::advance(Cohort& cohort, Population& p, StepScratch& scratch, double t0, double tFrame)
{
    p.particles.clearHits();  // a frame's hits are its own
    // Smoke's v is the wind at P: the steps sample it into lent columns, and whoever reads the
    // frame samples it again (wind_velocity.h).
    const bool lendsVelocity = !p.particles.keepsVelocity();
    if (lendsVelocity) p.particles.borrowVelocityColumns(scratch.vx, scratch.vy, scratch.vz);
    double t = t0;
    for (bool landed = false; !landed;) {
        const StepLimits limits = p.integrator->beginStep(p.particles, t);
        const Step step = p.controller.next(t, tFrame, limits);
        if (!mDef.wind.obstacles().empty()) {
            const std::size_t n = p.particles.size();
            scratch.fromX.resize(n), scratch.fromY.resize(n), scratch.fromZ.resize(n);
            p.integrator->stepRecordingStart(
                p.particles, step,
                Vec3Span<float>{scratch.fromX.data(), scratch.fromY.data(), scratch.fromZ.data(), n});
        } else {
            p.integrator->step(p.particles, step);
        }
        ageParticles(p.particles, step.duration());
        emit(cohort, p, scratch, step.t0, step.t1);
        collide(cohort, p, scratch, step.t0, step.t1);
        reap(cohort, p, scratch);
        t = step.t1, landed = step.landsOnFrame;
    }
    if (lendsVelocity) p.particles.returnVelocityColumns(scratch.vx, scratch.vy, scratch.vz, smokeVelocityAt(tFrame));
    p.integrator->finishFrame(p.particles, tFrame);
    p.stepsLastFrame = p.controller.takeStepCount();
}

WindVelocity Simulation::smokeVelocityAt(double time) const
{
    const Vec3d& b = mDef.smoke.buoyancy;
    return WindVelocity{&mDef.wind, Vec3f{float(b.x), float(b.y), float(b.z)}, time};
}

void Simulation::emit(Cohort& cohort, Population& population, StepScratch& scratch, double t0, double t1)
{
    Births& births = scratch.births;
    births.clear();
    for (Emitter& e : population.emitters) e.emit(t0, t1, births);
    std::size_t n = births.size();
    // The cap: births beyond the cohort's share are counted as dropped (ids stay those of the
    // uncapped run).
    const std::uint64_t alive = cohort.particleCount();
    const std::uint64_t room = alive < cohort.maxParticles ? cohort.maxParticles - alive : 0;
    if (n > room) cohort.deaths.dropped += n - room, n = static_cast<std::size_t>(room);
    if (n == 0) return;

    ParticleSet& particles = population.particles;
    const std::size_t first = particles.size();
    particles.resize(first + n);
    std::vector<float>& duration = scratch.birthDurations;
    duration.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t p = first + i;
        particles.px[p] = births.px[i], particles.py[p] = births.py[i], particles.pz[p] = births.pz[i];
        particles.vx[p] = births.vx[i], particles.vy[p] = births.vy[i], particles.vz[p] = births.vz[i];
        duration[i] = static_cast<float>(t1 - births.birthTime[i]);
        particles.age[p] = duration[i];
        particles.life[p] = births.life[i];
        particles.id[p] = births.id[i];
    }
    if (!mDef.wind.obstacles().empty()) {
        // A newborn's path starts where it was born.
        scratch.fromX.insert(scratch.fromX.end(), births.px.begin(), births.px.begin() + std::ptrdiff_t(n));
        scratch.fromY.insert(scratch.fromY.end(), births.py.begin(), births.py.begin() + std::ptrdiff_t(n));
        scratch.fromZ.insert(scratch.fromZ.end(), births.pz.begin(), births.pz.begin() + std::ptrdiff_t(n));
    }
    if (population.kind != ParticleKind::Smoke) inheritWind(population, first, 0.5 * (t0 + t1));
    // Newborns move for the part of the step they were alive, sampled at mid-step.
    population.integrator->stepNewborns(particles, first, duration.data(), 0.5 * (t0 + t1));
}

void Simulation::inheritWind(Population& population, std::size_t first, double time) const
{
    ParticleSet& particles = population.particles;
    const std::size_t n = particles.size() - first;
    bool any = false;
    for (const EmitterEntry& e : mDef.emitters) any = any || (e.kind == population.kind && e.def.inheritWind > 0.0);
    if (!any) return;
    std::vector<float> ux(n), uy(n), uz(n);
    sampleWind(mDef.wind, particles.positions().subspan(first, n), Vec3Span<float>{ux.data(), uy.data(), uz.data(), n},
               time);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t p = first + i;
        const auto fraction = static_cast<float>(mDef.emitters[particles.emitterAt(p)].def.inheritWind);
        particles.vx[p] += fraction * ux[i], particles.vy[p] += fraction * uy[i], particles.vz[p] += fraction * uz[i];
    }
}

void Simulation::collide(Cohort& cohort, Population& population, StepScratch& scratch, double t0, double t1)
{
    const WindField& wind = mDef.wind;
    if (wind.obstacles().empty()) {
        scratch.killed.assign(population.particles.size(), 0);
        return;
    }
    const std::vector<Obstacle> start = wind.posedObstacles(t0), end = wind.posedObstacles(t1);
    const std::size_t n = population.particles.size();
    const ObstacleStep step{start, end, t0, t1,
                            Vec3Span<const float>{scratch.fromX.data(), scratch.fromY.data(), scratch.fromZ.data(), n}};
    ParticleSet& p = population.particles;
    std::vector<CollisionHit>* hits = p.tracksHits() ? &scratch.hits : nullptr;
    if (hits) hits->clear();
    cohort.collisions += resolveCollisions(step, population.collision, population.kind != ParticleKind::Smoke, p,
                                           scratch.killed, cohort.hitsPerObstacle, hits);
    if (!hits) return;
    // Before reap, so each hit's index is still its particle's; a later step's hit overwrites.
    for (const CollisionHit& h : *hits) {
        const std::size_t i = h.particle;
        p.hitpx[i] = float(h.position.x), p.hitpy[i] = float(h.position.y), p.hitpz[i] = float(h.position.z);
        p.hitnx[i] = float(h.normal.x), p.hitny[i] = float(h.normal.y), p.hitnz[i] = float(h.normal.z);
        p.hitvx[i] = float(h.surfaceVelocity.x), p.hitvy[i] = float(h.surfaceVelocity.y);
        p.hitvz[i] = float(h.surfaceVelocity.z);
        p.hittime[i] = float(h.time);
    }
}

void Simulation::reap(Cohort& cohort, Population& population, StepScratch& scratch)
{
    ParticleSet& particles = population.particles;
    const std::size_t n = particles.size();
    std::vector<std::uint8_t>& dead = scratch.dead;
    dead.resize(n);
    const ParticleSet& p = particles;
    const DeathMarkInput input{{p.px.data(), p.py.data(), p.pz.data()},
                               {p.vx.data(), p.vy.data(), p.vz.data()},
                               p.age.data(),
                               p.life.data(),
                               scratch.killed.data(),
                               {float(mDef.domainMin.x), float(mDef.domainMin.y), float(mDef.domainMin.z)},
                               {float(mDef.domainMax.x), float(mDef.domainMax.y), float(mDef.domainMax.z)},
                               mDef.killOutsideDomain};
    // The SIMD kernel marks each particle with why it dies and counts the causes per chunk
    // (scalar code with the same rule stayed unvectorised, the largest cost of a smoke step
    // after the wind); integer sums of the chunks' counts do not depend on their order.
    constexpr std::size_t kChunk = 4096;
    std::vector<std::array<std::uint64_t, 5>> counts((n + kChunk - 1) / kChunk);
    const ReapKernels& kernels = reapKernels();
    forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
        std::array<std::uint64_t, 5>& c = counts[begin / kChunk];
        c.fill(0);
        kernels.deathMarks(input, begin, end, dead.data(), c.data());
    });
    DeathCounts step;
    for (const auto& c : counts) step.age += c[1], step.outside += c[2], step.nonFinite += c[3], step.collision += c[4];
    cohort.deaths.add(step);
    if (step.total() == 0) return;
    particles.removeIf(dead);
}

}  // namespace windfx
