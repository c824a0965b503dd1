#include "engine/sim/particles/collisions.h"

#include <gtest/gtest.h>

#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"

namespace windfx {
namespace {

std::vector<Obstacle> groundAndBall()
{
    return {Obstacle{GroundObstacle{0.0}, 0.5}, Obstacle{SphereObstacle{{0.0, 0.0, 2.0}, 1.0}, 0.5}};
}

ParticleSet oneParticle(Vec3f x, Vec3f v)
{
    ParticleSet p;
    p.resize(1);
    p.px[0] = x.x, p.py[0] = x.y, p.pz[0] = x.z, p.vx[0] = v.x, p.vy[0] = v.y, p.vz[0] = v.z;
    return p;
}

TEST(Collisions, BounceReflectsTheNormalSpeedWithRestitutionAndFriction)
{
    ParticleSet p = oneParticle({3.0f, 0.0f, -0.1f}, {2.0f, 0.0f, -4.0f});
    std::vector<std::uint8_t> killed;
    const CollisionDef bounce{CollisionResponse::Bounce, 0.5, 0.25};
    EXPECT_EQ(resolveCollisions(groundAndBall(), bounce, true, p, killed), 1u);
    EXPECT_EQ(killed[0], 0);
    EXPECT_GT(p.pz[0], 0.0f);  // back on the air side
    EXPECT_NEAR(p.pz[0], 1e-4, 1e-6);
    EXPECT_FLOAT_EQ(p.vz[0], 2.0f);  // −0.5 × −4
    EXPECT_FLOAT_EQ(p.vx[0], 1.5f);  // (1 − 0.25) × 2
}

TEST(Collisions, StickAndKill)
{
    std::vector<std::uint8_t> killed;
    ParticleSet stuck = oneParticle({0.0f, 0.0f, 1.5f}, {0.0f, 1.0f, -1.0f});  // inside the ball
    resolveCollisions(groundAndBall(), {CollisionResponse::Stick, 0, 0}, true, stuck, killed);
    const Vec3d x{stuck.px[0], stuck.py[0], stuck.pz[0]};
    EXPECT_NEAR(length(x - Vec3d{0.0, 0.0, 2.0}), 1.0 + 1e-4, 1e-6);
    EXPECT_EQ(stuck.vx[0] + stuck.vy[0] + stuck.vz[0], 0.0f);
    ParticleSet gone = oneParticle({0.0f, 0.0f, 1.5f}, {});
    resolveCollisions(groundAndBall(), {CollisionResponse::Kill, 0, 0}, true, gone, killed);
    EXPECT_EQ(killed[0], 1);
    ParticleSet free = oneParticle({0.0f, 3.0f, 1.5f}, {});
    EXPECT_EQ(resolveCollisions(groundAndBall(), {CollisionResponse::Kill, 0, 0}, true, free, killed), 0u);
    EXPECT_EQ(killed[0], 0);
}

// A particle just inside a barn that stands on the ground, nearer the barn's floor than its
// wall: leaving through the floor would put it under the ground, and the ground would push it
// back in. It leaves through the wall.
TEST(Collisions, AParticleInsideABoxOnTheGroundLeavesThroughAFreeFace)
{
    const std::vector<Obstacle> barn = {Obstacle{BoxObstacle{{0.0, 0.0, 1.0}, {1.0, 1.0, 1.0}}, 0.5},
                                        Obstacle{GroundObstacle{0.0}, 0.5}};
    for (const CollisionResponse response : {CollisionResponse::Bounce, CollisionResponse::Stick}) {
        ParticleSet p = oneParticle({0.9997f, 0.2f, 0.0001f}, {-1.0f, 0.0f, -0.5f});  // came in through x = 1
        std::vector<std::uint8_t> killed;
        EXPECT_EQ(resolveCollisions(barn, {response, 0.0, 0.0}, true, p, killed), 1u);
        const Vec3d x{p.px[0], p.py[0], p.pz[0]};
        for (const Obstacle& o : barn) EXPECT_GE(o.distanceAt(x).distance, 0.0) << o.describe();
        EXPECT_NEAR(x.x, 1.0 + 1e-4, 1e-6) << "through the wall at x = 1";
        EXPECT_FLOAT_EQ(p.pz[0], 0.0001f) << "still on the ground";
        EXPECT_GE(p.vx[0], 0.0f) << "no longer moving into the barn";
    }
}

// The courtyard's smoke and dust over a whole run: after every frame no particle is inside the
// building, the tree or under the floor.
TEST(Collisions, NoParticleEndsUpInsideAnObstacleOverAPresetRun)
{
    SceneDef scene = loadScene("courtyard");
    for (EmitterEntry& e : scene.simulation.emitters) e.def.rate = 3000.0;
    scene.simulation.killOutsideDomain = false;  // keep everything, to test the obstacles alone
    Simulation sim(std::move(scene.simulation));
    for (int f = 0; f < 60; ++f) {
        sim.advanceFrame();
        for (ParticleKind kind : sim.kinds()) {
            const ParticleSet p = sim.particles(kind);
            for (std::size_t i = 0; i < p.size(); ++i) {
                for (const Obstacle& o : sim.def().wind.obstacles()) {
                    ASSERT_GE(o.distanceAt({p.px[i], p.py[i], p.pz[i]}).distance, 0.0)
                        << particleKindName(kind) << " particle " << p.id[i] << " frame " << sim.frame();
                }
            }
        }
    }
    EXPECT_GT(sim.collisions(), 1000u);  // the dust does land
}

TEST(Collisions, NoParticleOfAnyKindEndsUpInsideTheBarnOrTheGroundOverTheStorm)
{
    // The storm has all three kinds; its leaves land on the ground and blow against the barn.
    SceneDef scene = loadScene("storm");
    scaleParticleCount(scene, 0.1);
    scene.simulation.killOutsideDomain = false;
    for (EmitterEntry& e : scene.simulation.emitters)
        if (e.kind == ParticleKind::Leaves) e.def.rate = 400.0;
    Simulation sim(std::move(scene.simulation));
    std::size_t checked = 0;
    for (int f = 0; f < 96; ++f) {
        sim.advanceFrame();
        for (ParticleKind kind : sim.kinds()) {
            const ParticleSet p = sim.particles(kind);
            for (std::size_t i = 0; i < p.size(); ++i, ++checked) {
                for (const Obstacle& o : sim.def().wind.obstacles()) {
                    ASSERT_GE(o.distanceAt({p.px[i], p.py[i], p.pz[i]}).distance, 0.0)
                        << particleKindName(kind) << " particle " << p.id[i] << " frame " << sim.frame();
                }
            }
        }
    }
    EXPECT_GT(sim.particles(ParticleKind::Leaves).size(), 500u);
    EXPECT_GT(checked, 100000u);
    EXPECT_GT(sim.collisions(), 1000u);
}

}  // namespace
}  // namespace windfx
