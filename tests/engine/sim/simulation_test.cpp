#include "engine/sim/simulation.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numeric>

#include "emitters/counter_rng.h"
#include "engine/scene/scene.h"
#include "engine/sim/kinds/smoke_kind.h"

namespace windfx {
namespace {

SceneDef smallSmoke()
{
    SceneDef scene = loadScene("smoke");
    scene.simulation.emitters[0].def.rate = 3000.0;
    scene.simulation.emitters[0].def.lifetime = 0.5;
    return scene;
}

// A hash of every particle's bits: equal hashes mean bit-identical buffers, in order.
std::uint64_t hashParticles(const ParticleSet& p)
{
    std::uint64_t h = 0x12345678;
    auto mixIn = [&h](const auto& column) {
        for (const auto& v : column) {
            std::uint64_t bits = 0;
            std::memcpy(&bits, &v, sizeof v);
            h = mix64(h ^ bits);
        }
    };
    std::vector<float> pscale(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) pscale[i] = p.pscaleAt(i);
    mixIn(p.id), mixIn(p.px), mixIn(p.py), mixIn(p.pz), mixIn(p.vx), mixIn(p.vy), mixIn(p.vz), mixIn(p.age),
        mixIn(p.life), mixIn(pscale);
    return h;
}

std::uint64_t runWithThreads(int threads, int frames)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    Simulation sim(smallSmoke().simulation);
    for (int f = 0; f < frames; ++f) sim.advanceFrame();
    return hashParticles(sim.particles(ParticleKind::Smoke));
}

TEST(Simulation, IdenticalParticlesWhateverTheThreadCount)
{
    const std::uint64_t one = runWithThreads(1, 30);
    for (int threads : {2, 7, 16}) {
        EXPECT_EQ(runWithThreads(threads, 30), one) << "threads=" << threads << " observed hash " << std::hex
                                                    << runWithThreads(threads, 30) << " vs 1 thread " << one;
    }
}

// The courtyard preset's smoke and dust, smaller.
SceneDef smallCourtyard()
{
    SceneDef scene = loadScene("courtyard");
    for (EmitterEntry& e : scene.simulation.emitters) e.def.rate = 2000.0;
    return scene;
}

std::uint64_t runCourtyardWithThreads(int threads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    Simulation sim(smallCourtyard().simulation);
    for (int f = 0; f < 36; ++f) sim.advanceFrame();  // the dust devil spins up at 1 s
    return hashParticles(sim.particles(ParticleKind::Smoke)) ^ mix64(hashParticles(sim.particles(ParticleKind::Dust)));
}

TEST(Simulation, SmokeAndDustAreIdenticalWhateverTheThreadCount)
{
    const std::uint64_t one = runCourtyardWithThreads(1);
    for (int threads : {2, 7}) EXPECT_EQ(runCourtyardWithThreads(threads), one) << "threads=" << threads;
}

TEST(Simulation, LeavesAreIdenticalWhateverTheThreadCount)
{
    auto run = [](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        SceneDef scene = loadScene("leaves");
        scaleParticleCount(scene, 3.0);
        Simulation sim(std::move(scene.simulation));
        for (int f = 0; f < 40; ++f) sim.advanceFrame();
        const ParticleSet& p = sim.particles(ParticleKind::Leaves);
        EXPECT_GT(p.size(), 1000u);
        std::uint64_t h = hashParticles(p);
        for (const auto* column : {&p.qw, &p.qx, &p.qy, &p.qz, &p.wx, &p.wy, &p.wz}) {
            for (float value : *column) {
                std::uint32_t bits = 0;
                std::memcpy(&bits, &value, sizeof bits);
                h = mix64(h ^ bits);
            }
        }
        return h;
    };
    EXPECT_EQ(run(1), run(2));
}

// Every column of a set, permuted: row i of the result is row order[i] of the set.
ParticleSet permuted(const ParticleSet& set, const std::vector<std::size_t>& order)
{
    ParticleSet out = set;
    out.forEachColumn([&](auto& column) {
        auto source = column;
        for (std::size_t i = 0; i < order.size(); ++i) column[i] = source[order[i]];
    });
    return out;
}

// Each particle's bits keyed by id, so runs that hold the particles in different orders compare.
std::map<std::int64_t, std::uint64_t> particlesById(const ParticleSet& p)
{
    std::map<std::int64_t, std::uint64_t> byId;
    for (std::size_t i = 0; i < p.size(); ++i) {
        std::uint64_t h = 0x9e37;
        p.forEachColumn([&](const auto& column) {
            std::uint64_t bits = 0;
            std::memcpy(&bits, &column[i], sizeof column[i]);
            h = mix64(h ^ bits);
        });
        byId[p.id[i]] = h;
    }
    return byId;
}

// Particles never interact, so a particle's path may not depend on where in the columns it sits
// (which particles share its SIMD lanes, its chunk, or which holes reaping fills with it).
// Lending the particles out for a frame's write and taking them back leaves the run as it was:
// the lent state is the captured one, read from the cohorts' own sets, and the frames after are
// those of a run that never lent.
TEST(Simulation, LentParticlesComeBackAndTheRunGoesOnUnchanged)
{
    Simulation straight(smallCourtyard().simulation), lending(smallCourtyard().simulation);
    for (int f = 0; f < 12; ++f) {
        straight.advanceFrame();
        lending.advanceFrame();
        if (f % 4 != 3) continue;
        const SimulationState copy = lending.captureState();
        SimulationState lent = lending.lendState();
        ASSERT_EQ(lent.populations.size(), copy.populations.size());
        for (std::size_t p = 0; p < copy.populations.size(); ++p) {
            // The lent state names the cohorts' own sets: no copy.
            ASSERT_EQ(lent.populations[p].lent.size(), lending.cohorts().size());
            for (std::size_t c = 0; c < lending.cohorts().size(); ++c)
                EXPECT_EQ(lent.populations[p].lent[c], &lending.cohorts()[c].populations[p].particles);
            EXPECT_TRUE(lent.populations[p].particles.empty());
            ParticleSet together;
            together.assignConcatenation(lent.populations[p].sets());
            EXPECT_EQ(hashParticles(together), hashParticles(copy.populations[p].particles));
            ASSERT_EQ(lent.populations[p].cohorts.size(), copy.populations[p].cohorts.size());
            for (std::size_t c = 0; c < copy.populations[p].cohorts.size(); ++c) {
                EXPECT_EQ(lent.populations[p].cohorts[c].born, copy.populations[p].cohorts[c].born);
                EXPECT_EQ(lent.populations[p].cohorts[c].count, copy.populations[p].cohorts[c].count);
            }
        }
        lending.takeBackState(std::move(lent));
    }
    ASSERT_GT(straight.particles(ParticleKind::Dust).size(), 100u);
    for (ParticleKind kind : {ParticleKind::Smoke, ParticleKind::Dust})
        EXPECT_EQ(hashParticles(lending.particles(kind)), hashParticles(straight.particles(kind)));
}

// The run's frame in flight is copied every frame into the last copy's memory: whatever that
// held before (more particles, fewer, another frame), the copy is the fresh copy, and when its
// columns are large enough it stays where it was.
TEST(Simulation, ACopyIntoTheLastCopysMemoryIsTheFreshCopy)
{
    Simulation early(smallCourtyard().simulation), late(smallCourtyard().simulation);
    for (int f = 0; f < 12; ++f) late.advanceFrame();
    SimulationState reused;
    late.captureState(reused);  // more particles than any of `early`'s frames below
    const std::size_t most = reused.particleCount();
    const float* const memory = reused.populations.front().particles.px.data();
    for (int f = 0; f < 8; ++f) {
        early.advanceFrame();
        early.captureState(reused);
        const SimulationState fresh = early.captureState();
        ASSERT_LT(fresh.particleCount(), most);
        ASSERT_EQ(reused.frame, fresh.frame);
        ASSERT_EQ(reused.populations.size(), fresh.populations.size());
        for (std::size_t p = 0; p < fresh.populations.size(); ++p) {
            const ParticleSet &a = reused.populations[p].particles, &b = fresh.populations[p].particles;
            ASSERT_EQ(a.size(), b.size()) << "frame " << f;
            a.forEachColumn([&](const auto& column) { EXPECT_EQ(column.size(), b.size()); });
            EXPECT_EQ(hashParticles(a), hashParticles(b)) << "frame " << f << ", population " << p;
            ASSERT_EQ(reused.populations[p].cohorts.size(), fresh.populations[p].cohorts.size());
            for (std::size_t c = 0; c < fresh.populations[p].cohorts.size(); ++c)
                EXPECT_EQ(reused.populations[p].cohorts[c].count, fresh.populations[p].cohorts[c].count);
        }
        EXPECT_EQ(reused.populations.front().particles.px.data(), memory) << "frame " << f << ": reallocated";
    }
    // And a copy larger than the memory holds grows it.
    late.advanceFrame();
    late.captureState(reused);
    EXPECT_EQ(hashParticles(reused.populations.front().particles),
              hashParticles(late.captureState().populations.front().particles));
}

TEST(Simulation, AParticlesPathDoesNotDependOnItsNeighbours)
{
    for (const char* preset : {"smoke", "courtyard"}) {
        SCOPED_TRACE(preset);
        SceneDef scene = std::string(preset) == "smoke" ? smallSmoke() : smallCourtyard();
        Simulation a(scene.simulation), b(scene.simulation);
        for (int f = 0; f < 30; ++f) a.advanceFrame();
        SimulationState state = a.captureState();
        // Each cohort's particles are reordered among themselves (a cohort's steps are its own).
        for (PopulationState& p : state.populations) {
            std::vector<std::size_t> order;
            std::size_t first = 0;
            for (const CohortState& c : p.cohorts) {
                const std::size_t n = c.count;
                for (std::size_t i = 0; i < n; ++i)
                    order.push_back(first + (std::gcd(n, std::size_t(7919)) == 1 ? (i * 7919) % n : n - 1 - i));
                first += n;
            }
            p.particles = permuted(p.particles, order);
        }
        b.restoreState(state);
        for (int f = 0; f < 10; ++f) a.advanceFrame(), b.advanceFrame();
        for (ParticleKind kind : {ParticleKind::Smoke, ParticleKind::Dust}) {
            const ParticleSet &pa = a.particles(kind), &pb = b.particles(kind);
            EXPECT_EQ(pa.size(), pb.size());
            if (kind == ParticleKind::Smoke || std::string(preset) == "courtyard") {
                EXPECT_GT(pa.size(), 500u);
            }
            const auto byIdA = particlesById(pa), byIdB = particlesById(pb);
            std::size_t differ = 0;
            for (const auto& [id, bits] : byIdA) differ += byIdB.count(id) == 0 || byIdB.at(id) != bits;
            EXPECT_EQ(differ, 0u) << particleKindName(kind) << ": of " << pa.size();
        }
        EXPECT_EQ(a.deaths().total(), b.deaths().total());
    }
}

// A run split by cohort: the shards' particles together are the whole run's, bit for bit, for
// every kind (the storm has smoke, dust and leaves; its leaves take steps from their own spin).
TEST(Simulation, ShardsTogetherAreTheWholeRunBitForBit)
{
    SceneDef scene = loadScene("storm");
    scaleParticleCount(scene, 0.05);
    for (EmitterEntry& e : scene.simulation.emitters)
        if (e.kind == ParticleKind::Leaves) e.def.rate = 400.0;
    Simulation whole(scene.simulation);
    constexpr std::uint32_t kShards = 3;
    std::vector<std::unique_ptr<Simulation>> shards;
    for (std::uint32_t r = 0; r < kShards; ++r)
        shards.push_back(std::make_unique<Simulation>(scene.simulation, Shard{r, kShards}));
    for (int f = 0; f < 36; ++f) {
        whole.advanceFrame();
        for (auto& s : shards) s->advanceFrame();
    }
    std::uint64_t born = 0, died = 0, collisions = 0;
    for (auto& s : shards) born += s->totalBorn(), died += s->totalDied(), collisions += s->collisions();
    EXPECT_EQ(born, whole.totalBorn());
    EXPECT_EQ(died, whole.totalDied());
    EXPECT_EQ(collisions, whole.collisions());
    for (ParticleKind kind : whole.kinds()) {
        const auto expected = particlesById(whole.particles(kind));
        ASSERT_GT(expected.size(), 50u) << particleKindName(kind);
        std::map<std::int64_t, std::uint64_t> together;
        for (std::uint32_t r = 0; r < kShards; ++r) {
            const auto part = particlesById(shards[r]->particles(kind));
            // A fair share: 21 or 22 of the 64 cohorts.
            EXPECT_NEAR(double(part.size()), double(expected.size()) / kShards, 0.1 * double(expected.size()))
                << particleKindName(kind) << " shard " << r;
            for (const auto& [id, bits] : part)
                EXPECT_TRUE(together.emplace(id, bits).second) << "id " << id << " twice";
        }
        EXPECT_TRUE(together == expected) << particleKindName(kind) << ": " << together.size() << " of "
                                          << expected.size() << " particles, not all bit-identical";
    }
}

TEST(Simulation, AShardCountAboveTheCohortsIsRefused)
{
    SceneDef scene = smallSmoke();
    scene.simulation.timeStep.cohorts = 4;
    EXPECT_NO_THROW(Simulation(scene.simulation, Shard{3, 4}));
    try {
        Simulation sim(scene.simulation, Shard{0, 5});
        FAIL() << "5 shards of 4 cohorts";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("at most 4 shards"), std::string::npos) << e.what();
    }
}

TEST(Simulation, EachKindTakesTheStepsItsLimitsNeed)
{
    SceneDef scene = smallCourtyard();
    scene.simulation.dust.method.scheme = SecondOrderScheme::SymplecticEuler;  // explicit: Δt ≤ safety / D
    scene.simulation.dust.drag = 240.0;
    Simulation sim(std::move(scene.simulation));
    ASSERT_EQ(sim.kinds().size(), 2u);
    for (int f = 1; f <= 5; ++f) {
        sim.advanceFrame();
        const FrameStats stats = sim.lastFrameStats();
        EXPECT_EQ(stats.steps[0], 4) << "smoke keeps the user cap of 4 substeps";
        EXPECT_EQ(stats.steps[1], 20) << "dust: 1/24 s at 0.5/240 s per step";
        EXPECT_EQ(sim.time(), f / 24.0);
        for (ParticleKind kind : sim.kinds()) {
            const ParticleSet p = sim.particles(kind);
            for (std::size_t i = 0; i < p.size(); ++i) {
                ASSERT_TRUE(std::isfinite(p.px[i] + p.vx[i])) << p.describe();
            }
        }
    }
    EXPECT_GT(sim.particles(ParticleKind::Dust).size(), 0u);
    EXPECT_EQ(sim.particleCount(),
              sim.particles(ParticleKind::Smoke).size() + sim.particles(ParticleKind::Dust).size());
}

TEST(Simulation, DustIsBornWithItsInitialVelocityAndInheritsTheWind)
{
    const SceneDef scene = parseScene(
        "[dust]\ndrag = 0\ngravity = [0, 0, 0]\n[[wind.uniform]]\nvelocity = [2, 0, 0]\n"
        "[[emitter]]\nkind = \"dust\"\nshape = \"point\"\nrate = 480\nspeed = 1\ndirection = [0, 0, 1]\n"
        "inherit_wind = 0.5\n",
        "d.toml", "d");
    Simulation sim(scene.simulation);
    sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Dust);
    ASSERT_EQ(p.size(), 20u);
    for (std::size_t i = 0; i < p.size(); ++i) {
        // No forces: the velocity stays what it was at birth, ½ of the wind plus 1 m/s up, and the
        // particle has moved by it for its age.
        EXPECT_NEAR(p.vx[i], 1.0, 1e-6);
        EXPECT_NEAR(p.vz[i], 1.0, 1e-6);
        EXPECT_NEAR(p.px[i], p.age[i], 1e-5);
        EXPECT_NEAR(p.pz[i], p.age[i], 1e-5);
    }
}

TEST(Simulation, BuoyantSmokeRisesThroughStillAirAtItsBuoyancy)
{
    Simulation sim(parseScene("[smoke]\nbuoyancy = [0, 0, 0.5]\n[[emitter]]\nshape = \"point\"\ncenter = [0, 0, 1]\n"
                              "rate = 240\n",
                              "b.toml", "b")
                       .simulation);
    for (int f = 0; f < 12; ++f) sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Smoke);
    ASSERT_EQ(p.size(), 120u);
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_NEAR(p.pz[i], 1.0 + 0.5 * p.age[i], 1e-5);
        EXPECT_EQ(p.vz[i], 0.5f);
        EXPECT_EQ(p.px[i], 0.0f);
    }
}

TEST(Simulation, ParticlesThatLeaveTheDomainDie)
{
    const std::string preset =
        "[domain]\nmin = [-5, -5, 0]\nmax = [5, 5, 5]\n[dust]\ndrag = 2\n"
        "[[emitter]]\nkind = \"dust\"\ncenter = [0, 0, 1]\nradius = 0.5\nrate = 1000\nlifetime = 10\n";
    Simulation sim(parseScene(preset, "f.toml", "f").simulation);
    for (int f = 0; f < 24; ++f) sim.advanceFrame();  // dust settles at g/D ≈ 4.9 m/s: through the floor
    const ParticleSet& p = sim.particles(ParticleKind::Dust);
    EXPECT_GT(sim.deaths().outside, 100u);
    EXPECT_EQ(sim.deaths().age, 0u);
    EXPECT_EQ(sim.deaths().nonFinite, 0u);
    EXPECT_EQ(sim.totalBorn(), sim.totalDied() + p.size());
    for (std::size_t i = 0; i < p.size(); ++i) ASSERT_GE(p.pz[i], 0.0f) << p.describe();
    // Without kill_outside they fall on.
    std::string unbounded = preset;
    unbounded.replace(unbounded.find("[dust]"), 0, "kill_outside = false\n");
    Simulation free(parseScene(unbounded, "f.toml", "f").simulation);
    for (int f = 0; f < 24; ++f) free.advanceFrame();
    EXPECT_EQ(free.deaths().outside, 0u);
    EXPECT_EQ(free.particles(ParticleKind::Dust).size(), free.totalBorn());
}

TEST(Simulation, TheParticleCapDropsBirthsAndCountsThem)
{
    Simulation sim(
        parseScene("[scene]\nmax_particles = 500\n[[emitter]]\ncenter = [0, 0, 2]\nrate = 2400\nlifetime = 10\n",
                   "c.toml", "c")
            .simulation);
    for (int f = 0; f < 12; ++f) {
        sim.advanceFrame();
        ASSERT_LE(sim.particleCount(), 500u);
    }
    EXPECT_EQ(sim.particleCount(), 500u);
    EXPECT_EQ(sim.deaths().dropped, sim.totalBorn() - 500u);
    EXPECT_EQ(sim.totalBorn(), 1200u);
    // Each of the 64 cohorts keeps 500 / 64 of them (the first 52 cohorts one more): its first
    // births, with ids as in an uncapped run. Births go round the cohorts in pairs, so cohort c's
    // births are 2(c + 64j) and 2(c + 64j) + 1.
    std::vector<std::int64_t> expected;
    for (std::int64_t c = 0; c < 64; ++c) {
        const std::int64_t keep = c < 52 ? 8 : 7;
        for (std::int64_t n = 0; n < keep; ++n) expected.push_back(2 * (c + 64 * (n / 2)) + n % 2);
    }
    std::sort(expected.begin(), expected.end());
    const Column<std::int64_t> column = sim.particles(ParticleKind::Smoke).id;
    std::vector<std::int64_t> ids(column.begin(), column.end());
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(ids, expected);
}

TEST(Simulation, LandsExactlyOnEveryFrameTime)
{
    SceneDef scene = smallSmoke();
    scene.simulation.fps = 30.0;
    scene.simulation.substeps = 7;
    Simulation sim(std::move(scene.simulation));
    for (int f = 1; f <= 40; ++f) {
        sim.advanceFrame();
        EXPECT_EQ(sim.frame(), f);
        EXPECT_DOUBLE_EQ(sim.time(), f / 30.0) << "frame " << f;
        EXPECT_EQ(sim.lastFrameStats().steps, std::vector<int>{7}) << "frame " << f;
    }
}

TEST(Simulation, BirthsMatchRateTimesTimeAndParticlesDieAtTheirLife)
{
    SceneDef scene = smallSmoke();
    scene.simulation.emitters[0].def.lifetimeSpread = 0.0;
    Simulation sim(std::move(scene.simulation));
    for (int f = 0; f < 48; ++f) {
        sim.advanceFrame();
        const ParticleSet& p = sim.particles(ParticleKind::Smoke);
        for (std::size_t i = 0; i < p.size(); ++i) ASSERT_LT(p.age[i], p.life[i]) << "frame " << sim.frame();
    }
    const double elapsed = sim.time();  // 2 s
    EXPECT_LE(std::abs(static_cast<double>(sim.totalBorn()) - 3000.0 * elapsed), 1.0);
    // All alive particles were born in the last 0.5 s: 1500 ± 1 of them.
    EXPECT_LE(std::abs(static_cast<double>(sim.particles(ParticleKind::Smoke).size()) - 3000.0 * 0.5), 2.0);
    EXPECT_EQ(sim.totalBorn(), sim.totalDied() + sim.particles(ParticleKind::Smoke).size());
}

TEST(Simulation, AgeIsTimeSinceBirthAndIdsAreUnique)
{
    Simulation sim(smallSmoke().simulation);
    for (int f = 0; f < 6; ++f) sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Smoke);
    ASSERT_GT(p.size(), 0u);
    // Particle k of emitter 0 is born when the expected count crosses k + 1: t = (k + 1) / rate.
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double birth = static_cast<double>(p.id[i] + 1) / 3000.0;
        ASSERT_NEAR(p.age[i], sim.time() - birth, 1e-5) << "id " << p.id[i];
    }
    Column<std::int64_t> ids = p.id;
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << "a repeated id";
}

TEST(Simulation, OutputVelocityIsTheWindPlusBuoyancyAtTheFrameTime)
{
    Simulation sim(smallSmoke().simulation);
    for (int f = 0; f < 3; ++f) sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Smoke);
    for (std::size_t i = 0; i < p.size(); i += 97) {
        const Eigen::Vector3d u = sim.def().wind.sampleAt({p.px[i], p.py[i], p.pz[i]}, sim.time()).velocity;
        // v is the air's velocity plus the smoke's own buoyant rise.
        const Vec3d b = sim.def().smoke.buoyancy;
        ASSERT_NEAR(p.vx[i], u.x() + b.x, 1e-5);
        ASSERT_NEAR(p.vy[i], u.y() + b.y, 1e-5);
        ASSERT_NEAR(p.vz[i], u.z() + b.z, 1e-5);
    }
}

// Smoke keeps no velocity columns between frames (12 bytes a particle less): whoever reads the
// frame finds v as the wind at P plus the buoyancy, bit for bit what sampling the set gives,
// while dust and leaves, whose v is their own state, keep theirs.
TEST(Simulation, SmokeKeepsNoVelocityBetweenFramesAndFindsItFromTheWind)
{
    SceneDef scene = loadScene("storm");
    scaleParticleCount(scene, 0.1);
    Simulation sim(scene.simulation);
    for (int f = 0; f < 24; ++f) sim.advanceFrame();
    SimulationState lent = sim.lendState();
    std::size_t smoke = 0, others = 0, differ = 0;
    for (const PopulationState& population : lent.populations) {
        for (const ParticleSet* set : population.sets()) {
            const std::size_t n = set->size();
            if (population.kind != ParticleKind::Smoke) {
                EXPECT_TRUE(set->keepsVelocity() && set->vx.size() == n);
                others += n;
                continue;
            }
            EXPECT_FALSE(set->keepsVelocity());
            EXPECT_TRUE(set->vx.empty() && set->vy.empty() && set->vz.empty());
            std::vector<float> ux(n), uy(n), uz(n);
            sampleWind(sim.def().wind, set->positions(), Vec3Span<float>{ux.data(), uy.data(), uz.data(), n},
                       sim.time());
            const Vec3d b = sim.def().smoke.buoyancy;
            for (std::size_t i = 0; i < n; ++i) {
                const Vec3f v = set->velocityAt(i);
                const Vec3f expected{ux[i] + float(b.x), uy[i] + float(b.y), uz[i] + float(b.z)};
                differ += std::memcmp(&v, &expected, sizeof v) != 0;
            }
            smoke += n;
        }
    }
    sim.takeBackState(std::move(lent));
    EXPECT_GT(smoke, 100u);
    EXPECT_GT(others, 100u);
    EXPECT_EQ(differ, 0u);
}

// Pearson's χ² of counts against equal expected counts.
double chiSquareUniform(const std::vector<int>& counts)
{
    double total = 0, chi2 = 0;
    for (int c : counts) total += c;
    const double expected = total / static_cast<double>(counts.size());
    for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
    return chi2;
}

TEST(Simulation, BirthCountsFollowRateTimesTimeAfterEveryFrame)
{
    // 37.3/s at 24 fps is 1.554… births a frame: the fraction must carry from frame to frame (and
    // between the four substeps of each), so after frame f exactly ⌊37.3 f / 24⌋ are born.
    Simulation sim(
        parseScene("[[emitter]]\nshape = \"point\"\nrate = 37.3\nlifetime = 100\n", "r.toml", "r").simulation);
    for (int f = 1; f <= 100; ++f) {
        sim.advanceFrame();
        const auto expected = static_cast<std::uint64_t>(std::floor(37.3 * f / 24.0));
        ASSERT_EQ(sim.totalBorn(), expected) << "frame " << f;
        ASSERT_EQ(sim.particleCount(), expected) << "frame " << f;
    }
    EXPECT_EQ(sim.totalBorn(), 155u);
}

// After one frame of `substeps` steps at 1 fps, each particle's age is 1 s − its birth time.
ParticleSet oneSecondOfBirths(Simulation& sim)
{
    sim.advanceFrame();
    return sim.particles(ParticleKind::Smoke);
}

SceneDef denseOneSecondScene(int substeps)
{
    return parseScene("[scene]\nfps = 1\nframes = [1, 1]\nsubsteps = " + std::to_string(substeps) +
                          "\n[[wind.uniform]]\nvelocity = [1, 0, 0]\n"
                          "[[emitter]]\nshape = \"point\"\nrate = 20000\nlifetime = 10\n",
                      "u.toml", "u");
}

// χ² with 19 (9) degrees of freedom exceeds 43.8 (27.9) with probability 0.001.
constexpr double kChi2Bound19 = 43.8, kChi2Bound9 = 27.9;

TEST(Simulation, BirthTimesAreUniformInsideOneLongStep)
{
    Simulation sim(denseOneSecondScene(1).simulation);
    const ParticleSet& p = oneSecondOfBirths(sim);
    ASSERT_EQ(sim.lastFrameStats().steps, std::vector<int>{1});
    ASSERT_EQ(p.size(), 20000u);
    std::vector<int> bins(20, 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double birth = 1.0 - p.age[i];
        ++bins[std::clamp(static_cast<int>(birth * 20.0), 0, 19)];
        // In a uniform wind a newborn has moved by the wind for its own age, not the step's.
        ASSERT_NEAR(p.px[i], p.age[i], 1e-5) << "id " << p.id[i];
    }
    const double chi2 = chiSquareUniform(bins);
    std::cout << "birth times in one 1 s step, 20 bins: chi2 = " << chi2 << "\n";
    EXPECT_LT(chi2, kChi2Bound19);
}

TEST(Simulation, BirthTimesDoNotPulseAtSubstepBoundaries)
{
    Simulation sim(denseOneSecondScene(4).simulation);
    const ParticleSet& p = oneSecondOfBirths(sim);
    ASSERT_EQ(sim.lastFrameStats().steps, std::vector<int>{4});
    ASSERT_EQ(p.size(), 20000u);
    // Over the whole frame (five bins a substep), and by position inside the substep: births
    // bunched at a step's start or end would fill the first or last fraction bins.
    std::vector<int> frame(20, 0), fraction(10, 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double birth = 1.0 - p.age[i];
        ++frame[std::clamp(static_cast<int>(birth * 20.0), 0, 19)];
        const double inStep = birth * 4.0 - std::floor(birth * 4.0);
        ++fraction[std::clamp(static_cast<int>(inStep * 10.0), 0, 9)];
        ASSERT_NEAR(p.px[i], p.age[i], 1e-5) << "id " << p.id[i];
    }
    const double chiFrame = chiSquareUniform(frame), chiFraction = chiSquareUniform(fraction);
    std::cout << "birth times over 4 substeps: chi2 = " << chiFrame
              << " (20 bins), by substep fraction chi2 = " << chiFraction << " (10 bins)\n";
    EXPECT_LT(chiFrame, kChi2Bound19);
    EXPECT_LT(chiFraction, kChi2Bound9);
}

TEST(Simulation, ANewbornDustParticleIsAtItsAnalyticPositionForItsAge)
{
    // a = g + D (U − v) with constant U: v → w = U + g/D, so with v(0) = v0 and x(0) = x0
    //   v(a) = w + (v0 − w) e^(−D a),   x(a) = x0 + w a + (v0 − w)(1 − e^(−D a)) / D.
    // One step per frame, so every particle of frame 1 was born inside the step and moved only
    // by its partial step; RK4's error at D a ≤ 1/8 is far below float rounding.
    const std::string preset =
        "[scene]\nsubsteps = 1\n[dust]\nintegrator = \"rk4\"\ndrag = 3\ngravity = [0, 0, -9.81]\n"
        "[[wind.uniform]]\nvelocity = [2, 0, 0]\n"
        "[[emitter]]\nkind = \"dust\"\nshape = \"point\"\ncenter = [0, 0, 5]\nrate = 2400\nspeed = 1\n"
        "direction = [0, 1, 0]\nlifetime = 10\n";
    Simulation sim(parseScene(preset, "n.toml", "n").simulation);
    sim.advanceFrame();
    ASSERT_EQ(sim.lastFrameStats().steps, std::vector<int>{1});
    const ParticleSet& p = sim.particles(ParticleKind::Dust);
    ASSERT_EQ(p.size(), 100u);
    const double D = 3.0;
    const Vec3d x0{0, 0, 5}, v0{0, 1, 0}, w{2.0, 0.0, -9.81 / D};
    double worst = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double a = sim.time() - static_cast<double>(p.id[i] + 1) / 2400.0;  // birth k at (k + 1) / rate
        ASSERT_NEAR(p.age[i], a, 1e-6);
        const double e = std::exp(-D * a);
        const Vec3d x = x0 + a * w + ((1.0 - e) / D) * (v0 - w), v = w + e * (v0 - w);
        const Vec3d got{p.px[i], p.py[i], p.pz[i]}, vel{p.vx[i], p.vy[i], p.vz[i]};
        worst = std::max(worst, length(got - x));
        ASSERT_LT(length(got - x), 2e-6) << "id " << p.id[i] << " age " << a << " at " << got << " vs " << x;
        ASSERT_LT(length(vel - v), 2e-5) << "id " << p.id[i] << " age " << a;
    }
    std::cout << "worst newborn position error " << worst << " m\n";
}

// A sphere level set of radius 0.6 m at (0, 0, 2), written next to a preset that names it by a
// relative path.
std::filesystem::path writeBallPreset(const std::filesystem::path& dir)
{
    openvdb::initialize();
    std::filesystem::create_directories(dir);
    auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.6f, openvdb::Vec3f(0, 0, 2), 0.05f);
    grid->setName("ball");
    openvdb::io::File file((dir / "ball.vdb").string());
    file.write(openvdb::GridCPtrVec{grid});
    file.close();
    std::ofstream(dir / "ball.toml")
        << "[[wind.uniform]]\nvelocity = [1, 0.5, 0]\n[[wind.curl_noise]]\namplitude = 0.8\n"
           "[[emitter]]\nkind = \"dust\"\nshape = \"level_set\"\nfile = \"ball.vdb\"\noffset = 0.02\n"
           "direction = \"normal\"\nspeed = 1.5\nspeed_spread = 0.3\ncone_angle = 10\ninherit_wind = 0.3\n"
           "rate = 3000\nlifetime_spread = 0.4\npscale_spread = 0.5\ncolor = [0.8, 0.6, 0.4]\ncolor_spread = 0.3\n"
           "[[emitter]]\nshape = \"sphere\"\ncenter = [1, 0, 1]\nradius = 0.3\nrate = 2000\n"
           "color_spread = 0.5\nlifetime_spread = 0.5\n";
    return dir / "ball.toml";
}

TEST(Simulation, ALevelSetEmitterLoadsItsFileRelativeToThePreset)
{
    const auto dir = std::filesystem::temp_directory_path() / ("windfx_ball_" + std::to_string(::getpid()));
    const auto preset = writeBallPreset(dir);
    Simulation sim(loadScene(preset.string()).simulation);
    const auto& shape = std::get<LevelSetShape>(sim.def().emitters[0].def.shape);
    EXPECT_EQ(shape.file(), (dir / "ball.vdb").string());
    sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Dust);
    ASSERT_EQ(p.size(), 125u);
    // Born 0.02 m outside the ball and launched outward at 1.05–1.95 m/s for under 1/24 s, while
    // the wind and gravity move them by a few centimetres: near the surface, outward on average.
    double mean = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double r = length(Vec3d{p.px[i], p.py[i], p.pz[i] - 2.0});
        ASSERT_GT(r, 0.55) << "id " << p.id[i];
        ASSERT_LT(r, 0.75) << "id " << p.id[i];
        mean += r / static_cast<double>(p.size());
    }
    EXPECT_GT(mean, 0.62 + 0.01);
    std::filesystem::remove_all(dir);
}

// Every attribute's bits, in order, for both kinds.
void expectIdenticalParticles(const ParticleSet& a, const ParticleSet& b, const char* kind)
{
    ASSERT_EQ(a.size(), b.size()) << kind;
    auto same = [](const auto& x, const auto& y) {
        // An empty column (drift, without a staggered scheme) has no data pointer to compare.
        return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof x[0]) == 0);
    };
    EXPECT_TRUE(same(a.px, b.px) && same(a.py, b.py) && same(a.pz, b.pz)) << kind << " P";
    EXPECT_TRUE(same(a.vx, b.vx) && same(a.vy, b.vy) && same(a.vz, b.vz)) << kind << " v";
    EXPECT_TRUE(same(a.age, b.age) && same(a.life, b.life) && same(a.pscale, b.pscale)) << kind << " age/life/pscale";
    EXPECT_TRUE(same(a.cr, b.cr) && same(a.cg, b.cg) && same(a.cb, b.cb)) << kind << " Cd";
    EXPECT_TRUE(same(a.id, b.id) && same(a.drift, b.drift)) << kind << " id/drift";
}

TEST(Simulation, EveryBirthAttributeIsIdenticalWithOneAndTwoThreads)
{
    const auto dir = std::filesystem::temp_directory_path() / ("windfx_ball_threads_" + std::to_string(::getpid()));
    const auto preset = writeBallPreset(dir);
    // The scene, and so the level set's mesh, is loaded under each thread count too.
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        auto sim = std::make_unique<Simulation>(loadScene(preset.string()).simulation);
        sim->advanceFrame();  // after one frame every particle is a newborn of this frame
        return sim;
    };
    const auto one = run(1), two = run(2);
    ASSERT_GT(one->particles(ParticleKind::Dust).size(), 100u);
    ASSERT_GT(one->particles(ParticleKind::Smoke).size(), 50u);
    expectIdenticalParticles(one->particles(ParticleKind::Dust), two->particles(ParticleKind::Dust), "dust");
    expectIdenticalParticles(one->particles(ParticleKind::Smoke), two->particles(ParticleKind::Smoke), "smoke");
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace windfx
