#include "fields/region_mask.h"

#include <gtest/gtest.h>

#include "field_test_support.h"

namespace windfx {
namespace {

double maskAt(const RegionMask& mask, Vec3d x, double grad[3] = nullptr)
{
    ScalarJetBlock<double> m;
    mask.evaluate(PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::Second, m);
    if (grad)
        for (int a = 0; a < 3; ++a) grad[a] = m.grad[a][0];
    return m.value[0];
}

TEST(RegionMask, SphereIsOneInsideZeroBeyondTheFalloffAndSmoothBetween)
{
    RegionMaskDef def;
    def.center = {1, 1, 1};
    def.radius = 2.0;
    def.falloff = 1.0;
    const RegionMask mask(def);
    EXPECT_EQ(maskAt(mask, {1, 1, 1}), 1.0);
    EXPECT_EQ(maskAt(mask, {2.9, 1, 1}), 1.0);
    EXPECT_NEAR(maskAt(mask, {3.5, 1, 1}), 0.5, 1e-12);
    EXPECT_EQ(maskAt(mask, {4.01, 1, 1}), 0.0);
    for (const Vec3d& x : test::randomPoints(300, {-3, -3, -3}, {5, 5, 5})) {
        double g[3];
        maskAt(mask, x, g);
        for (int a = 0; a < 3; ++a) {
            Vec3d p = x, m = x;
            p[a] += 1e-6, m[a] -= 1e-6;
            ASSERT_NEAR(g[a], (maskAt(mask, p) - maskAt(mask, m)) / 2e-6, 1e-6) << x;
        }
    }
}

TEST(RegionMask, BoxIsAProductOfSmoothSlabs)
{
    RegionMaskDef def;
    def.shape = RegionMaskDef::Shape::Box;
    def.halfSize = {1.0, 2.0, 0.5};
    def.falloff = 0.5;
    const RegionMask mask(def);
    EXPECT_EQ(maskAt(mask, {0.9, -1.9, 0.4}), 1.0);
    EXPECT_NEAR(maskAt(mask, {1.25, 0, 0}), 0.5, 1e-12);
    EXPECT_NEAR(maskAt(mask, {1.25, 2.25, 0}), 0.25, 1e-12);
    EXPECT_EQ(maskAt(mask, {0, 0, 1.01}), 0.0);
}

// Moving bounds: a region with center_keys and rotation_keys is where its motion puts it at each
// time, its derivatives turned with it; a primitive inside it is masked there and the wind stays
// divergence-free.
MotionTrack turningPath()
{
    std::vector<MotionTrack::CentreKey> path;
    for (int k = 0; k < 4; ++k) path.push_back({double(k), {2.0 * k, 1.0 - 0.5 * k, 1.5}});
    std::vector<MotionTrack::RotationKey> turns{
        {0.0, {0, 0, 1}, 0.0}, {1.0, {0, 0, 1}, 45.0}, {2.0, {0, 0, 1}, 90.0}, {3.0, {0, 0, 1}, 135.0}};
    return MotionTrack({0.0, 0.0, 1.5}, path, turns);
}

TEST(RegionMask, AMovingBoxIsWhereItsMotionPutsIt)
{
    RegionMaskDef def;
    def.shape = RegionMaskDef::Shape::Box;
    def.center = {0.0, 0.0, 1.5};
    def.halfSize = {2.0, 0.5, 1.0};
    def.falloff = 0.8;
    const RegionMask moving(def, turningPath());
    for (const double t : {0.0, 2.0}) {
        // At t = 2 it is turned 90° about z: its long side along y, centred at (4, 0, 1.5).
        RegionMaskDef there = def;
        there.center = t == 0.0 ? Vec3d{0.0, 1.0, 1.5} : Vec3d{4.0, 0.0, 1.5};
        if (t == 2.0) there.halfSize = {0.5, 2.0, 1.0};
        const RegionMask still(there);
        for (const Vec3d& x :
             test::randomPoints(300, there.center - Vec3d{4, 4, 3}, there.center + Vec3d{4, 4, 3}, 5)) {
            ScalarJetBlock<double> a, b;
            moving.evaluateAt(t, PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::Second, a);
            still.evaluate(PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::Second, b);
            EXPECT_NEAR(a.value[0], b.value[0], 1e-12) << x;
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.grad[k][0], b.grad[k][0], 1e-9) << x;
            for (int k = 0; k < 6; ++k) EXPECT_NEAR(a.hess[k][0], b.hess[k][0], 1e-8) << x;
        }
    }
}

TEST(RegionMask, ABoundedPrimitiveInMovingBoundsStaysDivergenceFreeAndMeetsTheGround)
{
    // A ring low over the ground: its mirror image below the ground adds to the wind above it.
    VortexRingDef ring;
    ring.axis = {{1.5, 0.0, 0.8}, {0.0, 0.0, 1.0}};
    ring.radius = 1.0;
    ring.coreRadius = 0.3;
    ring.speed = 2.0;
    RegionMaskDef def;
    def.center = {0.0, 0.0, 1.5};
    def.radius = 1.5;
    def.falloff = 1.0;
    const WindTerm term{VortexRing(ring), TimeWindow{}, RegionMask(def, turningPath())};
    const WindField wind({term}, {Obstacle{GroundObstacle{0.0}, 0.5}});
    const double t = 1.3;
    double worstDivergence = 0.0, worstJacobian = 0.0, worstGround = 0.0, fastest = 0.0;
    for (const Vec3d& x : test::randomPoints(300, {-2, -3, 0.05}, {6, 3, 4}, 8)) {
        const WindSample s = wind.sampleAt(x, t);
        fastest = std::max(fastest, s.velocity.norm());
        worstDivergence = std::max(worstDivergence, std::abs(s.jacobian.trace()));
        worstJacobian = std::max(worstJacobian, (s.jacobian - test::finiteDifferenceJacobian(wind, x, t, 1e-5)).norm());
    }
    for (const Vec3d& x : test::randomPoints(300, {-2, -3, 0}, {6, 3, 0}, 9))
        worstGround = std::max(worstGround, std::abs(wind.sampleAt(x, t).velocity.z()));
    // The same as still bounds where the moving ones are at t, images and all.
    RegionMaskDef there = def;
    there.center = turningPath().at(t).centre;
    const WindField still({WindTerm{VortexRing(ring), TimeWindow{}, RegionMask(there)}},
                          {Obstacle{GroundObstacle{0.0}, 0.5}});
    double worstStill = 0.0;
    for (const Vec3d& x : test::randomPoints(300, {0.0, -1.5, 0.02}, {3.0, 1.5, 1.0}, 10))
        worstStill = std::max(worstStill, (wind.sampleAt(x, t).velocity - still.sampleAt(x, t).velocity).norm());
    EXPECT_LT(worstStill, 1e-9 * fastest);
    EXPECT_GT(fastest, 0.5);
    EXPECT_LT(worstDivergence, 1e-9 * fastest);
    EXPECT_LT(worstJacobian, 1e-5 * fastest);  // the turned mask's derivatives are the mask's
    EXPECT_LT(worstGround, 1e-9 * fastest);    // the image's bounds move mirrored
}

}  // namespace
}  // namespace windfx
