#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "field_test_support.h"

namespace windfx {
namespace {

TEST(LineVortex, SwirlsRightHandedAtItsSpeedWithNoAxialOrRadialFlow)
{
    LineVortexDef def;
    def.axis = {{1.0, 2.0, 0.0}, {0.0, 0.0, 1.0}};
    def.speed = 3.0;
    def.coreRadius = 0.5;
    const WindField wind({LineVortex(def)});
    for (double rho : {0.1, 0.5, 2.0, 7.0}) {
        for (double angle : {0.0, 1.0, 2.5}) {
            const Eigen::Vector3d radial(std::cos(angle), std::sin(angle), 0.0);
            const Vec3d x{1.0 + rho * radial.x(), 2.0 + rho * radial.y(), 3.7};
            const Eigen::Vector3d u = wind.sampleAt(x, 0.0).velocity;
            const Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ().cross(radial);
            const double expected =
                2 * def.speed * def.coreRadius * rho / (def.coreRadius * def.coreRadius + rho * rho);
            EXPECT_NEAR(u.dot(tangent), expected, 1e-12) << "rho=" << rho;
            EXPECT_NEAR(u.dot(radial), 0.0, 1e-12);
            EXPECT_NEAR(u.z(), 0.0, 1e-12);
        }
    }
    // The peak is the given speed, at the core radius.
    EXPECT_NEAR(wind.sampleAt({1.5, 2.0, 0.0}, 0.0).velocity.norm(), 3.0, 1e-12);
}

TEST(LineVortex, FadesAlongItsAxis)
{
    LineVortexDef def;
    def.length = 2.0;
    const WindField wind({LineVortex(def)});
    const double atCenter = wind.sampleAt({0.5, 0.0, 0.0}, 0.0).velocity.norm();
    const double oneLengthUp = wind.sampleAt({0.5, 0.0, 2.0}, 0.0).velocity.norm();
    EXPECT_NEAR(oneLengthUp / atCenter, std::exp(-1.0), 1e-12);
}

TEST(VortexRing, PushesAirThroughItsMiddleAlongTheAxisAndSwirlsAtItsSpeed)
{
    VortexRingDef def;
    def.axis = {{0.0, 0.0, 2.0}, {0.0, 0.0, 1.0}};
    def.radius = 1.0;
    def.coreRadius = 0.2;
    def.speed = 2.0;
    const WindField wind({VortexRing(def)});
    const Eigen::Vector3d center = wind.sampleAt({0.0, 0.0, 2.0}, 0.0).velocity;
    EXPECT_GT(center.z(), 0.3 * def.speed);
    EXPECT_NEAR(center.x(), 0.0, 1e-12);
    EXPECT_NEAR(center.y(), 0.0, 1e-12);
    // One core radius either side of the core circle the swirl round the core is near the
    // given speed — along +axis inside, back outside — and the ring's own through-flow adds to
    // it inside and takes from it outside.
    const Eigen::Vector3d inner = wind.sampleAt({0.8, 0.0, 2.0}, 0.0).velocity;
    const Eigen::Vector3d outer = wind.sampleAt({1.2, 0.0, 2.0}, 0.0).velocity;
    EXPECT_NEAR(0.5 * (inner.z() - outer.z()), def.speed, 0.1 * def.speed);
    EXPECT_LT(outer.z(), 0.0);
    EXPECT_GT(inner.z(), -outer.z());
    // The far field decays.
    EXPECT_LT(wind.sampleAt({0.0, 0.0, 12.0}, 0.0).velocity.norm(), 0.01 * def.speed);
}

TEST(DustDevil, RisesAndSwirlsAtItsSpeedsAndIsStillOutsideTheColumn)
{
    DustDevilDef def;
    def.axis.center = {2.0, -1.0, 0.0};
    def.height = 6.0;
    def.coreRadius = 0.5;
    def.swirlSpeed = 5.0;
    def.updraftSpeed = 2.5;
    const WindField wind({DustDevil(def)});
    // On the axis at mid-height: pure updraft at updraft_speed.
    const Eigen::Vector3d axis = wind.sampleAt({2.0, -1.0, 3.0}, 0.0).velocity;
    EXPECT_NEAR(axis.z(), 2.5, 1e-12);
    EXPECT_NEAR(axis.head<2>().norm(), 0.0, 1e-12);
    // At the core radius, mid-height: pure swirl at swirl_speed (the updraft changes sign there).
    const Eigen::Vector3d core = wind.sampleAt({2.5, -1.0, 3.0}, 0.0).velocity;
    EXPECT_NEAR(core.y(), 5.0, 1e-12);
    EXPECT_NEAR(core.x(), 0.0, 1e-12);
    EXPECT_NEAR(core.z(), 0.0, 1e-12);
    // Air is drawn in low down and thrown out high up.
    EXPECT_LT(wind.sampleAt({2.5, -1.0, 1.0}, 0.0).velocity.x(), 0.0);
    EXPECT_GT(wind.sampleAt({2.5, -1.0, 5.0}, 0.0).velocity.x(), 0.0);
    // Nothing below the base or above the top.
    EXPECT_EQ(wind.sampleAt({2.3, -1.0, -0.5}, 0.0).velocity.norm(), 0.0);
    EXPECT_EQ(wind.sampleAt({2.3, -1.0, 6.5}, 0.0).velocity.norm(), 0.0);
}

TEST(Vortices, SuperposeLinearly)
{
    LineVortexDef a;
    a.axis.center = {1, 0, 0};
    VortexRingDef b;
    DustDevilDef c;
    const WindField sum({LineVortex(a), VortexRing(b), DustDevil(c)});
    const WindField wa({LineVortex(a)}), wb({VortexRing(b)}), wc({DustDevil(c)});
    for (const Vec3d& x : test::randomPoints(100, {-3, -3, -1}, {3, 3, 5})) {
        const WindSample s = sum.sampleAt(x, 0.0);
        const WindSample sa = wa.sampleAt(x, 0.0), sb = wb.sampleAt(x, 0.0), sc = wc.sampleAt(x, 0.0);
        ASSERT_LT((s.velocity - sa.velocity - sb.velocity - sc.velocity).norm(), 1e-12 * (1 + s.velocity.norm())) << x;
        ASSERT_LT((s.jacobian - sa.jacobian - sb.jacobian - sc.jacobian).norm(), 1e-11 * (1 + s.jacobian.norm())) << x;
    }
}

}  // namespace
}  // namespace windfx
