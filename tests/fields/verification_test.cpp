#include "fields/verification.h"

#include <gtest/gtest.h>

#include "field_test_support.h"

namespace windfx {
namespace {

VerifyOptions box()
{
    VerifyOptions o;
    o.min = {-3, -3, -1};
    o.max = {3, 3, 3};
    o.resolution = 16;
    o.time = 0.5;
    return o;
}

WindField turbulentBreeze(std::vector<Obstacle> obstacles = {})
{
    CurlNoiseDef noise;
    noise.seed = 2;
    LineVortexDef vortex;
    vortex.axis.center = {1.0, 1.0, 0.0};
    return WindField({WindTerm{UniformFlow(UniformFlowDef{{2.0, 0.0, 0.5}}), TimeWindow{}, std::nullopt},
                      WindTerm{CurlNoise(noise), TimeWindow{}, std::nullopt},
                      WindTerm{LineVortex(vortex), TimeWindow{}, std::nullopt}},
                     std::move(obstacles));
}

TEST(Verification, ADivergenceFreeWindWithObstaclesPasses)
{
    const WindField wind =
        turbulentBreeze({Obstacle{SphereObstacle{{0, 0, 1}, 0.8}, 0.6}, Obstacle{GroundObstacle{-0.5}, 0.5}});
    const VerifyReport r = verifyWind(wind, box());
    EXPECT_TRUE(r.passed()) << (r.failures.empty() ? "" : r.failures[0]);
    EXPECT_LT(r.analyticMax, 1e-12);
    ASSERT_TRUE(r.order.has_value());
    EXPECT_GT(*r.order, 1.8);
    EXPECT_LT(*r.order, 2.2);
    EXPECT_GT(r.surfaceSamples, 1000);
    EXPECT_LT(r.normalFlowMax, 1e-12);
    EXPECT_GT(r.samples, 3000);
}

// u = (x, y, z)/s + a swirl: div u = 3/s everywhere. It must fail on both measures.
TEST(Verification, ADeliberatelyCompressibleFieldFails)
{
    const WindField swirl = turbulentBreeze();
    const VelocitySampler compressible = [&](const Vec3d& x) {
        WindSample s = swirl.sampleAt(x, 0.5);
        s.velocity += 0.2 * Eigen::Vector3d(x.x, x.y, x.z);
        s.jacobian += 0.2 * Eigen::Matrix3d::Identity();
        return s;
    };
    const VerifyReport r = verifyWind(compressible, {}, box(), swirl.smallestFeature());
    EXPECT_FALSE(r.passed());
    EXPECT_GT(r.analyticMax, 0.01);
    ASSERT_TRUE(r.order.has_value());
    EXPECT_LT(*r.order, 0.5);
    // The mean's order, the worst points' order and the analytic divergence.
    ASSERT_EQ(r.failures.size(), 3u);
    ASSERT_TRUE(r.worstLocalOrder.has_value());
    EXPECT_LT(*r.worstLocalOrder, 0.5);
}

// The same compressible field with a correct-looking analytic Jacobian: only the finite
// differences can catch it, and they do.
TEST(Verification, ALyingJacobianIsCaughtByFiniteDifferences)
{
    const WindField swirl = turbulentBreeze();
    const VelocitySampler lying = [&](const Vec3d& x) {
        WindSample s = swirl.sampleAt(x, 0.5);
        s.velocity += 0.2 * Eigen::Vector3d(x.x * x.x, 0.0, 0.0);
        return s;
    };
    const VerifyReport r = verifyWind(lying, {}, box(), swirl.smallestFeature());
    EXPECT_FALSE(r.passed());
    ASSERT_TRUE(r.order.has_value());
    EXPECT_LT(*r.order, 0.5);
}

TEST(Verification, WindThroughAnObstacleFails)
{
    // A wind that ignores the sphere it is checked against.
    const WindField free = turbulentBreeze();
    const std::vector<Obstacle> sphere = {Obstacle{SphereObstacle{{0, 0, 1}, 0.8}, 0.6}};
    const VerifyReport r =
        verifyWind([&](const Vec3d& x) { return free.sampleAt(x, 0.5); }, sphere, box(), free.smallestFeature());
    EXPECT_FALSE(r.passed());
    EXPECT_GT(r.normalFlowMax, 0.1);
}

TEST(Verification, ChecksALevelSetSurface)
{
    const auto file = test::writeSphereLevelSet("windfx_verify_sphere", 1.0, {0.0, 0.0, 1.0}, 0.05);
    const WindField wind = turbulentBreeze({Obstacle{LevelSetObstacle(file.string(), "", 0.6), 0.6}});
    const VerifyReport r = verifyWind(wind, box());
    EXPECT_TRUE(r.passed()) << (r.failures.empty() ? "" : r.failures[0]);
    EXPECT_GT(r.surfaceSamples, 100);
    EXPECT_LT(r.normalFlowMax, 1e-9);
    std::filesystem::remove(file);
}

TEST(Verification, AUniformWindIsExact)
{
    const WindField uniform({UniformFlow(UniformFlowDef{{1.0, 2.0, 3.0}})});
    const VerifyReport r = verifyWind(uniform, box());
    EXPECT_TRUE(r.passed());
    EXPECT_FALSE(r.order.has_value());
    EXPECT_EQ(r.analyticMax, 0.0);
}

}  // namespace
}  // namespace windfx
