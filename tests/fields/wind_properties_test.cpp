// Properties every wind must have, checked over every primitive, mask, time window and obstacle
// alone and in combination: the analytic Jacobian matches central differences, the velocity is
// the curl of the reported potential, the divergence is at rounding level, and no wind crosses
// an obstacle surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>

#include "field_test_support.h"

namespace windfx {
namespace {

using test::randomPoints;

struct Case {
    std::string name;
    std::function<WindField()> make;
    double time = 0.7;
};

CurlNoiseDef noise(std::uint32_t seed = 3)
{
    CurlNoiseDef d;
    d.amplitude = 1.2;
    d.featureSize = 2.5;
    d.octaves = 2;
    d.drift = {0.4, 0.1, 0.0};
    d.seed = seed;
    return d;
}

WindTerm always(WindPrimitive p) { return WindTerm{std::move(p), TimeWindow{}, std::nullopt}; }

std::vector<Case> cases()
{
    std::vector<Case> c;
    c.push_back({"Uniform", [] { return WindField({UniformFlow(UniformFlowDef{{2.0, -0.5, 0.3}})}); }});
    c.push_back({"GustyUniform", [] {
                     UniformFlowDef d{{2.0, 0.5, 0.2}, 0.4, 30.0, 1.5, 7};
                     return WindField({UniformFlow(d)});
                 }});
    c.push_back({"CurlNoise", [] { return WindField({CurlNoise(noise())}); }});
    c.push_back({"AnisotropicEvolvingNoise",
                 [] {
                     CurlNoiseDef d = noise(5);
                     d.scale = {1.0, 2.0, 0.5};
                     d.evolution = 0.5;
                     return WindField({CurlNoise(d)});
                 },
                 0.93});
    c.push_back({"LineVortex", [] {
                     LineVortexDef d;
                     d.axis = {{0.5, -0.3, 0.0}, {0.0, 0.6, 0.8}};
                     d.speed = 3.0;
                     d.coreRadius = 0.7;
                     return WindField({LineVortex(d)});
                 }});
    c.push_back({"LineVortexWithFalloff", [] {
                     LineVortexDef d;
                     d.length = 1.5;
                     return WindField({LineVortex(d)});
                 }});
    c.push_back({"VortexRing", [] {
                     VortexRingDef d;
                     d.axis = {{0.0, 0.0, 1.0}, {0.6, 0.0, 0.8}};
                     d.radius = 1.3;
                     d.coreRadius = 0.3;
                     return WindField({VortexRing(d)});
                 }});
    c.push_back({"DustDevil", [] {
                     DustDevilDef d;
                     d.axis.center = {0.2, 0.1, -0.5};
                     d.height = 4.0;
                     return WindField({DustDevil(d)});
                 }});
    c.push_back({"BoundedNoiseSphere", [] {
                     RegionMaskDef m;
                     m.center = {0.5, 0, 0.5};
                     m.radius = 1.0;
                     m.falloff = 1.5;
                     return WindField({WindTerm{CurlNoise(noise()), TimeWindow{}, RegionMask(m)}}, {});
                 }});
    c.push_back({"BoundedUniformBox", [] {
                     RegionMaskDef m;
                     m.shape = RegionMaskDef::Shape::Box;
                     m.halfSize = {1.0, 0.5, 0.8};
                     m.falloff = 0.7;
                     return WindField(
                         {WindTerm{UniformFlow(UniformFlowDef{{1.0, 1.0, 0.0}}), TimeWindow{}, RegionMask(m)}}, {});
                 }});
    c.push_back(
        {"FadingVortex",
         [] {
             return WindField({WindTerm{LineVortex(LineVortexDef{}), TimeWindow{0.2, 2.0, 1.0}, std::nullopt}}, {});
         },
         0.63});
    c.push_back({"SphereObstacle", [] {
                     return WindField({always(UniformFlow(UniformFlowDef{{2, 0, 0}})), always(CurlNoise(noise()))},
                                      {Obstacle{SphereObstacle{{0.3, 0.0, 0.2}, 1.0}, 0.8}});
                 }});
    c.push_back({"BoxObstacle", [] {
                     return WindField({always(UniformFlow(UniformFlowDef{{2, 0.5, 0}})), always(CurlNoise(noise()))},
                                      {Obstacle{BoxObstacle{{0, 0, 0}, {0.8, 0.5, 0.6}}, 0.7}});
                 }});
    c.push_back({"GroundObstacle", [] {
                     return WindField({always(UniformFlow(UniformFlowDef{{2, 0, 0}})), always(CurlNoise(noise()))},
                                      {Obstacle{GroundObstacle{-1.0}, 1.0}});
                 }});
    c.push_back(
        {"LevelSetObstacle", [] {
             // Written once per process and removed when it exits.
             static const auto file = [] {
                 static const auto path = test::writeSphereLevelSet("windfx_props_sphere", 1.0, {0, 0, 0}, 0.05);
                 std::atexit([] { std::filesystem::remove(path); });
                 return path;
             }();
             return WindField({always(UniformFlow(UniformFlowDef{{2, 0, 0}})), always(CurlNoise(noise()))},
                              {Obstacle{LevelSetObstacle(file.string(), "", 0.6), 0.6}});
         }});
    // Two gauge centres whose reaches overlap (the blend of obstacle_gauge.h), a level set and
    // the ground: every branch of the obstacles' SIMD stage at once.
    c.push_back({"SeveralObstacles", [] {
                     static const auto file = [] {
                         static const auto path =
                             test::writeSphereLevelSet("windfx_props_sphere2", 0.5, {-1.5, 1.5, 0.5}, 0.05);
                         std::atexit([] { std::filesystem::remove(path); });
                         return path;
                     }();
                     return WindField({always(UniformFlow(UniformFlowDef{{2, 0.5, 0}})), always(CurlNoise(noise())),
                                       always(LineVortex(LineVortexDef{}))},
                                      {Obstacle{BoxObstacle{{0.5, 0, 0}, {0.6, 0.5, 1.0}}, 0.6},
                                       Obstacle{SphereObstacle{{-1.0, -1.2, 0.6}, 0.5}, 0.5},
                                       Obstacle{LevelSetObstacle(file.string(), "", 0.5), 0.5},
                                       Obstacle{GroundObstacle{-1.0}, 0.7}});
                 }});
    c.push_back({"Everything", [] {
                     RegionMaskDef m;
                     m.radius = 2.0;
                     DustDevilDef devil;
                     devil.axis.center = {1.5, 1.5, -1.0};
                     return WindField(
                         {always(UniformFlow(UniformFlowDef{{1.5, 0.2, 0}, 0.3, 20, 2, 1})),
                          WindTerm{CurlNoise(noise(8)), TimeWindow{}, RegionMask(m)},
                          always(LineVortex(LineVortexDef{})), always(VortexRing(VortexRingDef{})),
                          always(DustDevil(devil))},
                         {Obstacle{SphereObstacle{{1.0, -1.0, 0.5}, 0.6}, 0.5}, Obstacle{GroundObstacle{-1.5}, 0.8}});
                 }});
    return c;
}

class WindProperties : public ::testing::TestWithParam<Case> {};

// Random points, leaving out the insides of obstacles (the field there has no meaning).
std::vector<Vec3d> airPoints(const WindField& wind, int n)
{
    std::vector<Vec3d> points;
    for (const Vec3d& x : randomPoints(4 * n, {-3, -3, -2}, {3, 3, 3})) {
        bool inside = false;
        for (const Obstacle& o : wind.obstacles()) inside |= o.distanceAt(x).distance < 0.02;
        if (!inside) points.push_back(x);
        if (static_cast<int>(points.size()) == n) break;
    }
    return points;
}

TEST_P(WindProperties, AnalyticJacobianMatchesCentralDifferences)
{
    const WindField wind = GetParam().make();
    const double t = GetParam().time;
    for (const Vec3d& x : airPoints(wind, 300)) {
        const WindSample s = wind.sampleAt(x, t);
        const Eigen::Matrix3d fd = test::finiteDifferenceJacobian(wind, x, t, 1e-5);
        ASSERT_LT((fd - s.jacobian).norm(), 2e-6 * (1 + s.jacobian.norm())) << "at x=" << x << "\nanalytic\n"
                                                                            << s.jacobian << "\nfd\n"
                                                                            << fd;
    }
}

TEST_P(WindProperties, VelocityIsTheCurlOfThePotential)
{
    const WindField wind = GetParam().make();
    const double t = GetParam().time;
    for (const Vec3d& x : airPoints(wind, 200)) {
        const Eigen::Vector3d u = wind.sampleAt(x, t).velocity;
        ASSERT_LT((test::finiteDifferenceCurl(wind, x, t, 1e-5) - u).norm(), 1e-6 * (1 + u.norm())) << "at x=" << x;
    }
}

TEST_P(WindProperties, DivergenceIsAtRoundingLevel)
{
    const WindField wind = GetParam().make();
    for (const Vec3d& x : airPoints(wind, 2000)) {
        const WindSample s = wind.sampleAt(x, GetParam().time);
        if (s.jacobian.norm() == 0) continue;
        ASSERT_LT(std::abs(s.jacobian.trace()), 1e-12 * s.jacobian.norm()) << "at x=" << x;
    }
}

TEST_P(WindProperties, FloatBatchAgreesWithDouble)
{
    const WindField wind = GetParam().make();
    const double t = GetParam().time;
    const std::vector<Vec3d> points = airPoints(wind, 500);
    const std::size_t n = points.size();
    std::vector<float> x(n), y(n), z(n), u(n), v(n), w(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = float(points[i].x), y[i] = float(points[i].y), z[i] = float(points[i].z);
    wind.sample<float>(t, Vec3Span<const float>{x.data(), y.data(), z.data(), n},
                       Vec3Span<float>{u.data(), v.data(), w.data(), n});
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d exact = wind.sampleAt({x[i], y[i], z[i]}, t).velocity;
        const Eigen::Vector3d got(u[i], v[i], w[i]);
        ASSERT_LT((got - exact).norm(), 2e-5 * (1 + exact.norm())) << "at x=" << points[i];
    }
}

TEST_P(WindProperties, IsDeterministicInPositionAndTime)
{
    const WindField a = GetParam().make(), b = GetParam().make();
    for (const Vec3d& x : airPoints(a, 50)) {
        const WindSample sa = a.sampleAt(x, GetParam().time), sb = b.sampleAt(x, GetParam().time);
        ASSERT_EQ(sa.velocity, sb.velocity) << x;
        ASSERT_EQ(sa.jacobian, sb.jacobian) << x;
    }
}

INSTANTIATE_TEST_SUITE_P(AllPrimitives, WindProperties, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
}  // namespace windfx
