#include "engine/simulation.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

#include "emitters/counter_rng.h"

namespace windfx {
namespace {

SceneDef smallSmoke()
{
    SceneDef scene = loadScene("smoke");
    scene.emitters[0].def.rate = 3000.0;
    scene.emitters[0].def.lifetime = 0.5;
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
    mixIn(p.id), mixIn(p.px), mixIn(p.py), mixIn(p.pz), mixIn(p.vx), mixIn(p.vy), mixIn(p.vz), mixIn(p.age),
        mixIn(p.life), mixIn(p.pscale);
    return h;
}

std::uint64_t runWithThreads(int threads, int frames)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    Simulation sim(smallSmoke());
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
    for (EmitterEntry& e : scene.emitters) e.def.rate = 2000.0;
    return scene;
}

std::uint64_t runCourtyardWithThreads(int threads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    Simulation sim(smallCourtyard());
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
        Simulation sim(std::move(scene));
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

TEST(Simulation, EachKindTakesTheStepsItsLimitsNeed)
{
    SceneDef scene = smallCourtyard();
    scene.dust.method.scheme = SecondOrderScheme::SymplecticEuler;  // explicit: Δt ≤ safety / D
    scene.dust.drag = 240.0;
    Simulation sim(std::move(scene));
    ASSERT_EQ(sim.populations().size(), 2u);
    for (int f = 1; f <= 5; ++f) {
        sim.advanceFrame();
        const FrameStats stats = sim.lastFrameStats();
        EXPECT_EQ(stats.steps[0], 4) << "smoke keeps the user cap of 4 substeps";
        EXPECT_EQ(stats.steps[1], 20) << "dust: 1/24 s at 0.5/240 s per step";
        EXPECT_EQ(sim.time(), f / 24.0);
        for (const Population& p : sim.populations()) {
            for (std::size_t i = 0; i < p.particles.size(); ++i) {
                ASSERT_TRUE(std::isfinite(p.particles.px[i] + p.particles.vx[i])) << p.particles.describe();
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
    Simulation sim(scene);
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
    Simulation sim(
        parseScene("[smoke]\nbuoyancy = [0, 0, 0.5]\n[[emitter]]\nshape = \"point\"\ncenter = [0, 0, 1]\n"
                   "rate = 240\n",
                   "b.toml", "b"));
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
    Simulation sim(parseScene(preset, "f.toml", "f"));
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
    Simulation free(parseScene(unbounded, "f.toml", "f"));
    for (int f = 0; f < 24; ++f) free.advanceFrame();
    EXPECT_EQ(free.deaths().outside, 0u);
    EXPECT_EQ(free.particles(ParticleKind::Dust).size(), free.totalBorn());
}

TEST(Simulation, TheParticleCapDropsBirthsAndCountsThem)
{
    Simulation sim(parseScene(
        "[scene]\nmax_particles = 500\n[[emitter]]\ncenter = [0, 0, 2]\nrate = 2400\nlifetime = 10\n", "c.toml", "c"));
    for (int f = 0; f < 12; ++f) {
        sim.advanceFrame();
        ASSERT_LE(sim.particleCount(), 500u);
    }
    EXPECT_EQ(sim.particleCount(), 500u);
    EXPECT_EQ(sim.deaths().dropped, sim.totalBorn() - 500u);
    EXPECT_EQ(sim.totalBorn(), 1200u);
    // The survivors are the first 500 births: ids as in an uncapped run.
    const ParticleSet& p = sim.particles(ParticleKind::Smoke);
    for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p.id[i], static_cast<std::int64_t>(i));
}

TEST(Simulation, LandsExactlyOnEveryFrameTime)
{
    SceneDef scene = smallSmoke();
    scene.fps = 30.0;
    scene.substeps = 7;
    Simulation sim(std::move(scene));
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
    scene.emitters[0].def.lifetimeSpread = 0.0;
    Simulation sim(std::move(scene));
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
    Simulation sim(smallSmoke());
    for (int f = 0; f < 6; ++f) sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Smoke);
    ASSERT_GT(p.size(), 0u);
    // Particle k of emitter 0 is born when the expected count crosses k + 1: t = (k + 1) / rate.
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double birth = static_cast<double>(p.id[i] + 1) / 3000.0;
        ASSERT_NEAR(p.age[i], sim.time() - birth, 1e-5) << "id " << p.id[i];
        if (i > 0) {
            ASSERT_LT(p.id[i - 1], p.id[i]);
        }
    }
}

TEST(Simulation, OutputVelocityIsTheWindPlusBuoyancyAtTheFrameTime)
{
    Simulation sim(smallSmoke());
    for (int f = 0; f < 3; ++f) sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Smoke);
    for (std::size_t i = 0; i < p.size(); i += 97) {
        const Eigen::Vector3d u = sim.scene().wind.sampleAt({p.px[i], p.py[i], p.pz[i]}, sim.time()).velocity;
        // v is the air's velocity plus the smoke's own buoyant rise.
        const Vec3d b = sim.scene().smoke.buoyancy;
        ASSERT_NEAR(p.vx[i], u.x() + b.x, 1e-5);
        ASSERT_NEAR(p.vy[i], u.y() + b.y, 1e-5);
        ASSERT_NEAR(p.vz[i], u.z() + b.z, 1e-5);
    }
}

}  // namespace
}  // namespace windfx
