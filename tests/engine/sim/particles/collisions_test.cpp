#include "engine/sim/particles/collisions.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include "../../../fields/field_test_support.h"
#include "core/frame_pattern.h"
#include "emitters/counter_rng.h"
#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"

namespace windfx {
namespace {

std::vector<Obstacle> groundAndBall()
{
    return {Obstacle{GroundObstacle{0.0}, 0.5}, Obstacle{SphereObstacle{{0.0, 0.0, 2.0}, 1.0}, 0.5}};
}

// Particles that did not move over the step (their path is a point): what is inside is pushed out.
std::uint64_t resolveInPlace(const std::vector<Obstacle>& obstacles, const CollisionDef& def, bool hasVelocity,
                             ParticleSet& p, std::vector<std::uint8_t>& killed)
{
    const Column<float> x = p.px, y = p.py, z = p.pz;
    const ObstacleStep step{obstacles, obstacles, 0.0, 0.1,
                            Vec3Span<const float>{x.data(), y.data(), z.data(), x.size()}};
    std::vector<std::uint64_t> hits;
    return resolveCollisions(step, def, hasVelocity, p, killed, hits);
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
    EXPECT_EQ(resolveInPlace(groundAndBall(), bounce, true, p, killed), 1u);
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
    resolveInPlace(groundAndBall(), {CollisionResponse::Stick, 0, 0}, true, stuck, killed);
    const Vec3d x{stuck.px[0], stuck.py[0], stuck.pz[0]};
    EXPECT_NEAR(length(x - Vec3d{0.0, 0.0, 2.0}), 1.0 + 1e-4, 1e-6);
    EXPECT_EQ(stuck.vx[0] + stuck.vy[0] + stuck.vz[0], 0.0f);
    ParticleSet gone = oneParticle({0.0f, 0.0f, 1.5f}, {});
    resolveInPlace(groundAndBall(), {CollisionResponse::Kill, 0, 0}, true, gone, killed);
    EXPECT_EQ(killed[0], 1);
    ParticleSet free = oneParticle({0.0f, 3.0f, 1.5f}, {});
    EXPECT_EQ(resolveInPlace(groundAndBall(), {CollisionResponse::Kill, 0, 0}, true, free, killed), 0u);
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
        EXPECT_EQ(resolveInPlace(barn, {response, 0.0, 0.0}, true, p, killed), 1u);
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

// Paths from one side of an obstacle to the other in a single step, however long: every particle
// ends on the side it came from and outside. A thin wall (10 cm) and a small sphere (15 cm), still
// and moving across the paths at 12 m/s, speeds from 5 to 400 m/s in every direction, steps of a
// frame at 24 fps. Before the swept test (only where a step ends was looked at) every path that
// ended beyond the wall went through it.
TEST(Collisions, NoPathPassesThroughAThinWallOrASmallSphereStillOrMoving)
{
    const double dt = 1.0 / 24.0;
    for (const bool moving : {false, true}) {
        Obstacle wall{BoxObstacle{{0.0, 0.0, 0.0}, {0.05, 2.0, 2.0}}, 0.2};
        Obstacle ball{SphereObstacle{{0.0, 5.0, 0.0}, 0.15}, 0.2};
        if (moving) {
            // Across the paths at 12 m/s, through the middle of the step.
            std::vector<MotionTrack::CentreKey> w, b;
            for (int k = 0; k < 4; ++k) {
                w.push_back({dt * (k - 1.5), {12.0 * dt * (k - 1.5), 0.0, 0.0}});
                b.push_back({dt * (k - 1.5), {12.0 * dt * (k - 1.5), 5.0, 0.0}});
            }
            wall.motion = MotionTrack({0.0, 0.0, 0.0}, w, {});
            ball.motion = MotionTrack({0.0, 5.0, 0.0}, b, {});
        }
        const std::vector<Obstacle> still{wall, ball};
        std::vector<Obstacle> start, end;
        for (const Obstacle& o : still) start.push_back(o.posedAt(0.0)), end.push_back(o.posedAt(dt));
        CounterRng rng(7, 0, 0);
        ParticleSet p;
        std::vector<float> fx, fy, fz;
        std::vector<int> target;  // 0: the wall, 1: the ball
        for (int i = 0; i < 4000; ++i) {
            const int which = i % 2;
            const Vec3d centre = which == 0 ? Vec3d{0.0, 0.0, 0.0} : Vec3d{0.0, 5.0, 0.0};
            // Aimed through the obstacle's middle at the step's middle, from the −x side.
            const double speed = rng.uniform(5.0, 400.0);
            Vec3d dir{1.0, rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6)};
            dir = (1.0 / length(dir)) * dir;
            const Vec3d aim =
                centre + Vec3d{moving ? 12.0 * 0.5 * dt : 0.0, rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)};
            const Vec3d from = aim - (0.5 * speed * dt) * dir, to = aim + (0.5 * speed * dt) * dir;
            if (start[which].distanceAt(from).distance < 0.01) continue;  // a slow path that starts in it
            p.resize(p.size() + 1);
            const std::size_t k = p.size() - 1;
            p.px[k] = float(to.x), p.py[k] = float(to.y), p.pz[k] = float(to.z);
            const Vec3d v = speed * dir;
            p.vx[k] = float(v.x), p.vy[k] = float(v.y), p.vz[k] = float(v.z);
            fx.push_back(float(from.x)), fy.push_back(float(from.y)), fz.push_back(float(from.z));
            target.push_back(which);
        }
        const ObstacleStep step{start, end, 0.0, dt, Vec3Span<const float>{fx.data(), fy.data(), fz.data(), fx.size()}};
        std::vector<std::uint8_t> killed;
        std::vector<std::uint64_t> perObstacle;
        std::vector<CollisionHit> hits;
        const std::uint64_t met =
            resolveCollisions(step, {CollisionResponse::Bounce, 0.3, 0.2}, true, p, killed, perObstacle, &hits);
        std::size_t through = 0, inside = 0, aimedAtWall = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec3d x{p.px[i], p.py[i], p.pz[i]};
            for (const Obstacle& o : end) inside += o.distanceAt(x).distance < 0.0;
            // In the obstacle's frame the particle ends on the side its path came from.
            const Obstacle& o0 = start[target[i]];
            const Obstacle& o1 = end[target[i]];
            const Vec3d a = o0.pose ? o0.pose->state.toRest(Vec3d{fx[i], fy[i], fz[i]}, o0.pose->restCentre)
                                    : Vec3d{fx[i], fy[i], fz[i]};
            const Vec3d b = o1.pose ? o1.pose->state.toRest(x, o1.pose->restCentre) : x;
            const Vec3d centre = target[i] == 0 ? Vec3d{0.0, 0.0, 0.0} : Vec3d{0.0, 5.0, 0.0};
            if (target[i] == 0) {
                through += (a.x < 0.0) != (b.x < 0.0);
                ++aimedAtWall;
            } else {
                through += dot(b - centre, a - centre) < 0.0;
            }
        }
        EXPECT_EQ(inside, 0u) << (moving ? "moving" : "still");
        EXPECT_EQ(through, 0u) << (moving ? "moving" : "still");
        EXPECT_EQ(met, p.size());
        ASSERT_EQ(perObstacle.size(), 2u);
        EXPECT_EQ(perObstacle[0] + perObstacle[1], p.size());
        EXPECT_EQ(perObstacle[0], aimedAtWall);
        EXPECT_GT(p.size(), 3000u);
        ASSERT_EQ(hits.size(), p.size());
        for (const CollisionHit& h : hits) {
            EXPECT_EQ(h.obstacle, std::size_t(target[h.particle]));
            EXPECT_GE(h.time, 0.0);
            EXPECT_LE(h.time, dt);
            EXPECT_NEAR(std::abs(end[h.obstacle].posedAt(h.time).distanceAt(h.position).distance), 0.0, 1e-5);
            EXPECT_NEAR(h.surfaceVelocity.x, moving ? 12.0 : 0.0, 1e-9);
            // The bounce leaves the surface (relative to it) or slides along it.
            const Vec3d v{p.vx[h.particle], p.vy[h.particle], p.vz[h.particle]};
            EXPECT_GT(dot(v - h.surfaceVelocity, h.normal), -1e-3) << h.particle;
        }
    }
}

// A wall driving over particles at rest pushes them ahead of it: each ends just in front of its
// leading face, moving at least as fast as the wall into the air (restitution 0: exactly its
// speed along the normal).
TEST(Collisions, AMovingWallPushesTheParticlesItSweepsOver)
{
    const double dt = 0.05, speed = 20.0;
    Obstacle wall{BoxObstacle{{0.0, 0.0, 1.0}, {0.1, 1.0, 1.0}}, 0.2};
    std::vector<MotionTrack::CentreKey> keys;
    for (int k = 0; k < 4; ++k) keys.push_back({dt * (k - 1), {speed * dt * (k - 1), 0.0, 1.0}});
    wall.motion = MotionTrack({0.0, 0.0, 1.0}, keys, {});
    const std::vector<Obstacle> start{wall.posedAt(0.0)}, end{wall.posedAt(dt)};
    ASSERT_NEAR(end[0].pose->state.velocity.x, speed, 1e-9);
    ParticleSet p;
    std::vector<float> fx, fy, fz;
    for (int i = 0; i < 50; ++i) {
        p.resize(p.size() + 1);
        const float x = 0.15f + 0.015f * float(i);  // all within the 1 m the wall covers this step
        p.px[i] = x, p.py[i] = -0.9f + 0.036f * float(i), p.pz[i] = 1.0f, p.vx[i] = p.vy[i] = p.vz[i] = 0.0f;
        fx.push_back(x), fy.push_back(p.py[i]), fz.push_back(1.0f);
    }
    const ObstacleStep step{start, end, 0.0, dt, Vec3Span<const float>{fx.data(), fy.data(), fz.data(), fx.size()}};
    std::vector<std::uint8_t> killed;
    std::vector<std::uint64_t> perObstacle;
    EXPECT_EQ(resolveCollisions(step, {CollisionResponse::Bounce, 0.0, 0.0}, true, p, killed, perObstacle), 50u);
    const double front = speed * dt + 0.1;
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_NEAR(p.px[i], front + 1e-4, 1e-5) << i;
        EXPECT_NEAR(p.vx[i], speed, 1e-4) << i;
    }
    EXPECT_EQ(perObstacle[0], 50u);
}

// A level-set sequence (a sphere of 0.8 m written frame by frame, 5 cm further along x each frame
// at 24 fps: 1.2 m/s) stops fast particles shot through it over a step that spans a source frame,
// and pushes the particles at rest that it sweeps over ahead of it at its own speed.
TEST(Collisions, ALevelSetSequenceStopsFastParticlesAndPushesThoseItSweepsOver)
{
    namespace fs = std::filesystem;
    const double fps = 24.0, radius = 0.8;
    auto centre = [](double frame) { return Vec3d{0.05 * frame, 0.0, 1.5}; };
    const fs::path dir = fs::temp_directory_path() / ("windfx_collision_sequence_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string pattern = (dir / "ball.####.vdb").string();
    for (int f = 0; f <= 6; ++f) test::writeSphereLevelSetFile(frameFile(pattern, f), radius, centre(f), 0.05);
    const Obstacle ball{LevelSetObstacle(LevelSetSequenceDef{pattern, 0, 6, fps, 0.0}, "", 0.3), 0.3};
    const double t0 = 2.2 / fps, t1 = 3.6 / fps, dt = t1 - t0;
    const std::vector<Obstacle> start{ball.posedAt(t0)}, end{ball.posedAt(t1)};
    CounterRng rng(11, 0, 0);
    ParticleSet p;
    std::vector<float> fx, fy, fz;
    std::vector<int> resting;
    for (int i = 0; i < 600; ++i) {
        Vec3d from, to, v;
        if (i % 3 == 0) {
            // At rest just ahead of the surface, within the 7 cm it moves over the step.
            from = to = centre(2.2) + Vec3d{radius + rng.uniform(0.005, 0.05), rng.uniform(-0.05, 0.05), 0.0};
            v = {0.0, 0.0, 0.0};
        } else {
            const double speed = rng.uniform(5.0, 400.0);
            Vec3d dir{1.0, rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)};
            dir = (1.0 / length(dir)) * dir;
            const Vec3d aim = centre(2.9) + Vec3d{0.0, rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)};
            from = aim - (0.5 * speed * dt) * dir, to = aim + (0.5 * speed * dt) * dir;
            v = speed * dir;
            if (start[0].distanceAt(from).distance < 0.01) continue;
        }
        p.resize(p.size() + 1);
        const std::size_t k = p.size() - 1;
        p.px[k] = float(to.x), p.py[k] = float(to.y), p.pz[k] = float(to.z);
        p.vx[k] = float(v.x), p.vy[k] = float(v.y), p.vz[k] = float(v.z);
        fx.push_back(float(from.x)), fy.push_back(float(from.y)), fz.push_back(float(from.z));
        resting.push_back(i % 3 == 0);
    }
    const ObstacleStep step{start, end, t0, t1, Vec3Span<const float>{fx.data(), fy.data(), fz.data(), fx.size()}};
    std::vector<std::uint8_t> killed;
    std::vector<std::uint64_t> perObstacle;
    std::vector<CollisionHit> hits;
    const std::uint64_t met =
        resolveCollisions(step, {CollisionResponse::Bounce, 0.0, 0.0}, true, p, killed, perObstacle, &hits);
    std::size_t inside = 0, through = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3d x{p.px[i], p.py[i], p.pz[i]}, from{fx[i], fy[i], fz[i]};
        inside += end[0].distanceAt(x).distance < 0.0;
        if (resting[i]) {
            // Ahead of the sphere, moving with it along the normal (restitution 0).
            const Vec3d n = (1.0 / length(x - centre(3.6))) * (x - centre(3.6));
            EXPECT_NEAR(dot(Vec3d{p.vx[i], p.vy[i], p.vz[i]}, n), 1.2 * n.x, 0.06) << i;
        } else {
            through += dot(x - centre(3.6), from - centre(2.2)) < 0.0;
        }
    }
    EXPECT_EQ(inside, 0u);
    EXPECT_EQ(through, 0u);
    EXPECT_EQ(met, p.size());
    EXPECT_GT(p.size(), 500u);
    for (const CollisionHit& h : hits) {
        EXPECT_GE(h.time, t0);
        EXPECT_LE(h.time, t1);
        EXPECT_NEAR(ball.posedAt(h.time).distanceAt(h.position).distance, 0.0, 1e-4);
        EXPECT_NEAR(dot(h.surfaceVelocity, h.normal), 1.2 * h.normal.x, 0.06);
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace windfx
