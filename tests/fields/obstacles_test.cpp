#include "fields/obstacles.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/preset_table.h"
#include "field_test_support.h"

namespace windfx {
namespace {

WindTerm always(WindPrimitive p) { return WindTerm{std::move(p), TimeWindow{}, std::nullopt}; }

std::vector<WindTerm> breezeAndNoise()
{
    CurlNoiseDef noise;
    noise.amplitude = 1.0;
    noise.featureSize = 2.0;
    noise.seed = 11;
    return {always(UniformFlow(UniformFlowDef{{2.0, 0.7, 0.3}})), always(CurlNoise(noise))};
}

// Newton steps onto the zero set of the obstacle's own distance function.
Vec3d projectToSurface(const Obstacle& o, Vec3d x)
{
    for (int i = 0; i < 30; ++i) {
        const DistanceSample d = o.distanceAt(x);
        x = x - (d.distance / dot(d.gradient, d.gradient)) * d.gradient;
    }
    return x;
}

// Samples surface points, checks |u·n| there relative to the free wind's speed.
double worstNormalFlow(const WindField& wind, const Obstacle& o, const std::vector<Vec3d>& near)
{
    double worst = 0;
    for (const Vec3d& start : near) {
        const Vec3d x = projectToSurface(o, start);
        const DistanceSample d = o.distanceAt(x);
        EXPECT_LT(std::abs(d.distance), 1e-9) << "projection failed from " << start;
        Eigen::Vector3d n(d.gradient.x, d.gradient.y, d.gradient.z);
        n.normalize();
        worst = std::max(worst, std::abs(wind.sampleAt(x, 0.4).velocity.dot(n)));
    }
    return worst;
}

TEST(Obstacles, NoWindThroughASphere)
{
    const Obstacle sphere{SphereObstacle{{0.5, 0.0, 1.0}, 1.2}, 0.8};
    const WindField wind(breezeAndNoise(), {sphere});
    EXPECT_LT(worstNormalFlow(wind, sphere, test::randomPoints(400, {-1, -1.5, -0.5}, {2, 1.5, 2.5})), 1e-12);
}

TEST(Obstacles, NoWindThroughABoxFace)
{
    const Obstacle box{BoxObstacle{{0.0, 0.0, 0.0}, {1.0, 0.6, 0.8}}, 0.5};
    const WindField wind(breezeAndNoise(), {box});
    // Points on each face, away from edges.
    double worst = 0;
    for (const Vec3d& p : test::randomPoints(300, {-0.9, -0.5, -0.7}, {0.9, 0.5, 0.7})) {
        for (int axis = 0; axis < 3; ++axis) {
            for (double side : {-1.0, 1.0}) {
                Vec3d x = p;
                x[axis] = side * BoxObstacle{{0, 0, 0}, {1.0, 0.6, 0.8}}.halfSize[axis];
                Eigen::Vector3d n = Eigen::Vector3d::Zero();
                n[axis] = side;
                worst = std::max(worst, std::abs(wind.sampleAt(x, 0.4).velocity.dot(n)));
            }
        }
    }
    EXPECT_LT(worst, 1e-12);
}

TEST(Obstacles, NoWindThroughTheGroundAndNoSlipForTheBreezeAtIt)
{
    const Obstacle ground{GroundObstacle{0.5}, 1.0};
    const WindField noisy(breezeAndNoise(), {ground});
    double worst = 0;
    for (const Vec3d& p : test::randomPoints(500, {-10, -10, 0}, {10, 10, 0})) {
        worst = std::max(worst, std::abs(noisy.sampleAt({p.x, p.y, 0.5}, 0.4).velocity.z()));
    }
    EXPECT_LT(worst, 1e-12);
    // Over the ground the breeze's potential is (z − h) U × ẑ, zero on the ground, so it ramps
    // from 0 at the ground to its full value one influence distance above it: a smooth
    // boundary layer, the same wherever it is.
    const WindField breeze({always(UniformFlow(UniformFlowDef{{2.0, 0.0, 0.0}}))}, {ground});
    for (const Vec3d& at : {Vec3d{3.0, -2.0, 0.0}, Vec3d{-400.0, 250.0, 0.0}}) {
        EXPECT_NEAR(breeze.sampleAt(at + Vec3d{0, 0, 0.5}, 0.0).velocity.norm(), 0.0, 1e-12);
        EXPECT_NEAR(breeze.sampleAt(at + Vec3d{0, 0, 1.6}, 0.0).velocity.x(), 2.0, 1e-12);
        // In between, u = U (ramp(r) + r ramp'(r)) with r = height / influence: from
        // u = A U + ∇A × (z − h) U × ẑ with A = ramp(r), ∇A = ramp'/d0 ẑ. The flux the layer holds
        // back is carried just above it: at r = 1/√3 the breeze peaks at 1.35 U.
        for (double r : {0.1, 0.5, 0.9, 1.0 / std::sqrt(3.0)}) {
            const Profile<double> ramp = distanceRamp(r);
            EXPECT_NEAR(breeze.sampleAt(at + Vec3d{0, 0, 0.5 + r}, 0.0).velocity.x(), 2.0 * (ramp.f + ramp.df * r),
                        1e-9);
        }
    }
    EXPECT_NEAR(breeze.sampleAt({0.0, 0.0, 0.5 + 1.0 / std::sqrt(3.0)}, 0.0).velocity.x(), 2.0 * 1.3472, 1e-3);
}

TEST(Obstacles, NoWindThroughALevelSetSurfaceWhichMatchesTheAnalyticSphere)
{
    const auto file = test::writeSphereLevelSet("windfx_obstacle_sphere", 1.0, {0.2, 0.0, 0.5}, 0.04);
    const Obstacle levelSet{LevelSetObstacle(file.string(), "surface", 0.6), 0.6};
    const Obstacle analytic{SphereObstacle{{0.2, 0.0, 0.5}, 1.0}, 0.6};
    const WindField wind(breezeAndNoise(), {levelSet});
    // Start the projections near the surface: deep inside, the widened band saturates.
    std::vector<Vec3d> near;
    for (const Vec3d& p : test::randomPoints(400, {-1.1, -1.1, -1.1}, {1.1, 1.1, 1.1})) {
        const double r = length(p);
        if (r > 0.8 && r < 1.1) near.push_back(Vec3d{0.2, 0.0, 0.5} + p);
    }
    ASSERT_GT(near.size(), 50u);
    // The wind's copy of the level set, its band widened to the ramp distance: its surface.
    EXPECT_LT(worstNormalFlow(wind, wind.obstacles()[0], near), 1e-9);
    // Away from the surface the interpolated distance is the true one to within a small
    // fraction of a voxel, so the two winds agree closely.
    // Their ramp distances follow from their sizes and agree to a voxel's worth; the comparison
    // below gives both the same one, so that it measures the interpolated distance alone.
    const double d0 = wind.obstacles()[0].rampDistance();
    EXPECT_NEAR(d0, WindField(breezeAndNoise(), {analytic}).obstacles()[0].rampDistance(), 0.02 * d0);
    const WindField exact(breezeAndNoise(), {Obstacle{analytic.shape, d0}});
    EXPECT_EQ(exact.obstacles()[0].rampDistance(), d0);
    for (const Vec3d& x : test::randomPoints(200, {-1.5, -1.5, -1}, {1.9, 1.5, 2})) {
        const double r = length(x - Vec3d{0.2, 0.0, 0.5});
        if (r < 1.1) continue;
        const Eigen::Vector3d a = wind.sampleAt(x, 0.4).velocity, b = exact.sampleAt(x, 0.4).velocity;
        ASSERT_LT((a - b).norm(), 0.02 * (1 + b.norm())) << "at " << x << ", " << r - 1.0 << " m out";
    }
    std::filesystem::remove(file);
}

// Beyond the ramp the gauge is a gradient and A = 1: the wind is the free wind to rounding. The
// ramp distance is the influence or more, for the obstacle's size (obstacles.h).
TEST(Obstacles, BeyondTheRampTheWindIsUntouched)
{
    const WindField free(breezeAndNoise(), {});
    const WindField blocked(breezeAndNoise(), {Obstacle{SphereObstacle{{0, 0, 0}, 1.0}, 0.5}});
    const double d0 = blocked.obstacles()[0].rampDistance();
    EXPECT_GE(d0, 0.5);
    EXPECT_LT(d0, 1.0);  // about ⅔ of the radius for a sphere
    int checked = 0;
    for (const Vec3d& x : test::randomPoints(200, {-4, -4, -4}, {4, 4, 4})) {
        if (length(x) < 1.0 + d0) continue;
        ++checked;
        ASSERT_LT((free.sampleAt(x, 0.2).velocity - blocked.sampleAt(x, 0.2).velocity).norm(), 1e-12) << x;
    }
    EXPECT_GT(checked, 150);
}

TEST(Obstacles, SeveralObstaclesEachBlockTheFlow)
{
    const Obstacle a{SphereObstacle{{-1.0, 0.0, 1.0}, 0.7}, 0.6}, b{SphereObstacle{{0.6, 0.2, 1.0}, 0.6}, 0.6},
        ground{GroundObstacle{0.0}, 0.5};
    const WindField wind(breezeAndNoise(), {a, b, ground});
    EXPECT_LT(worstNormalFlow(wind, a, test::randomPoints(200, {-2, -1, 0.2}, {0, 1, 2})), 1e-12);
    EXPECT_LT(worstNormalFlow(wind, b, test::randomPoints(200, {0, -1, 0.2}, {1.5, 1, 2})), 1e-12);
}

TEST(Obstacles, LevelSetErrorsNameTheFile)
{
    EXPECT_THROW(LevelSetObstacle("/no/such.vdb", "", 1.0), InputError);
    const auto file = test::writeSphereLevelSet("windfx_obstacle_named", 1.0, {0, 0, 0}, 0.1);
    try {
        LevelSetObstacle(file.string(), "nothing", 1.0);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no grid \"nothing\""), std::string::npos) << e.what();
    }
    PresetDocument doc("shape = \"level_set\"\n", "o.toml");
    EXPECT_THROW(parseObstacle(doc.root(), ""), InputError);
    // Through the preset: the message says where the grid was asked for.
    PresetDocument named("shape = \"level_set\"\nfile = \"" + file.string() + "\"\ngrid = \"nothing\"\n", "o.toml");
    try {
        parseObstacle(named.root(), "");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "o.toml:3:8: grid: " + file.string() + ": no grid \"nothing\" in the file");
    }
    std::filesystem::remove(file);
}

}  // namespace
}  // namespace windfx

namespace windfx {
namespace {

// Far from the world origin, the breeze still splits symmetrically round a sphere: stagnation
// points front and back, equal speeds over the top and under the bottom. Without the gauge
// re-centring (obstacle_gauge.h) the sphere would sit in a spurious circulation.
TEST(Obstacles, ABreezeFlowsSymmetricallyRoundAFarAwaySphere)
{
    const Vec3d c{40.0, -25.0, 12.0};
    const double R = 1.5;
    const WindField wind({always(UniformFlow(UniformFlowDef{{2.0, 0.0, 0.0}}))}, {Obstacle{SphereObstacle{c, R}, 1.0}});
    EXPECT_LT(wind.sampleAt(c + Vec3d{-R, 0, 0}, 0.0).velocity.norm(), 1e-9);
    EXPECT_LT(wind.sampleAt(c + Vec3d{R, 0, 0}, 0.0).velocity.norm(), 1e-9);
    const Eigen::Vector3d top = wind.sampleAt(c + Vec3d{0, 0, R}, 0.0).velocity;
    const Eigen::Vector3d bottom = wind.sampleAt(c + Vec3d{0, 0, -R}, 0.0).velocity;
    const Eigen::Vector3d side = wind.sampleAt(c + Vec3d{0, R, 0}, 0.0).velocity;
    EXPECT_NEAR(top.x(), bottom.x(), 1e-9);
    EXPECT_NEAR(top.x(), side.x(), 1e-9);
    // Faster over the top than the free breeze, as round a real sphere (potential flow: 1.5 U).
    EXPECT_GT(top.x(), 2.0);
    EXPECT_LT(top.x(), 4.0);
    // And far away, exactly the breeze.
    EXPECT_LT((wind.sampleAt(c + Vec3d{0, 0, 9}, 0.0).velocity - Eigen::Vector3d(2, 0, 0)).norm(), 1e-12);
}

}  // namespace
}  // namespace windfx

namespace windfx {
namespace {

// Surface speeds of a box standing on the ground, on a grid over the inside of each face (away
// from the rounded edges).
struct FaceSpeeds {
    double meanSide[2] = {0, 0};  // faces y = c.y ∓ h.y
    double largestWall = 0;       // over the four walls
    double largestRoof = 0;
};

FaceSpeeds boxFaceSpeeds(const WindField& wind, const BoxObstacle& box, double time)
{
    FaceSpeeds f;
    const Vec3d c = box.center, h = box.halfSize;
    auto speed = [&](const Vec3d& x) { return wind.sampleAt(x, time).velocity.norm(); };
    constexpr int kGrid = 9;
    for (int i = 0; i < kGrid; ++i) {
        for (int j = 0; j < kGrid; ++j) {
            const double a = -0.8 + 1.6 * i / (kGrid - 1), b = -0.8 + 1.6 * j / (kGrid - 1);
            for (int side = 0; side < 2; ++side) {
                const double s = side == 0 ? -1.0 : 1.0;
                const double onSide = speed(c + Vec3d{a * h.x, s * h.y, b * h.z});
                f.meanSide[side] += onSide / (kGrid * kGrid);
                f.largestWall = std::max({f.largestWall, onSide, speed(c + Vec3d{s * h.x, a * h.y, b * h.z})});
            }
            f.largestRoof = std::max(f.largestRoof, speed(c + Vec3d{a * h.x, b * h.y, h.z}));
        }
    }
    return f;
}

// The smoke preset's scene without its noise: a building on the ground in a 2 m/s breeze, with
// an upright vortex 5 m downwind. The vortex's potential ψ = ẑ Φ(ρ²) g(z) is about −3 m²/s at
// the building; ∇A × ψ turned that into a one-sided jet of 8 m/s along one wall (and 1.2 m/s
// along the other) before the gauge re-centred every primitive, not only the breeze.
TEST(Obstacles, ABuildingNearAVortexSeesNoSpuriousCirculation)
{
    const BoxObstacle box{{4.5, 0.0, 2.25}, {1.5, 2.0, 2.25}};
    LineVortexDef vortex;
    vortex.axis = {{9.5, 0.5, 0.0}, {0.0, 0.0, 1.0}};
    vortex.speed = 1.0;
    vortex.coreRadius = 1.0;
    vortex.length = 4.0;
    const std::vector<Obstacle> obstacles{Obstacle{box, 1.0}, Obstacle{GroundObstacle{0.0}, 1.0}};
    const WindField wind({always(UniformFlow(UniformFlowDef{{2.0, 0.0, 0.0}})), always(LineVortex(vortex))}, obstacles);
    const FaceSpeeds f = boxFaceSpeeds(wind, box, 0.0);
    const std::string report = "mean slip on y = -2: " + std::to_string(f.meanSide[0]) +
                               " m/s, on y = +2: " + std::to_string(f.meanSide[1]) + " m/s, largest on the walls " +
                               std::to_string(f.largestWall) + " m/s, on the roof " + std::to_string(f.largestRoof) +
                               " m/s";
    EXPECT_NEAR(f.meanSide[0] / f.meanSide[1], 1.0, 0.25) << report;
    EXPECT_LT(std::max(f.meanSide[0], f.meanSide[1]), 3 * 2.0) << report;
    EXPECT_GT(f.meanSide[0], 1.0) << report;  // and the breeze does go round it
    // The vortex adds to the breeze on the faces no more than its own free wind there: the sum
    // of the two, nothing made by the obstacle.
    const FaceSpeeds breeze =
        boxFaceSpeeds(WindField({always(UniformFlow(UniformFlowDef{{2.0, 0.0, 0.0}}))}, obstacles), box, 0.0);
    const FaceSpeeds swirl = boxFaceSpeeds(WindField({always(LineVortex(vortex))}, {}), box, 0.0);
    EXPECT_NEAR(breeze.meanSide[0], breeze.meanSide[1], 1e-9);
    EXPECT_GT(swirl.largestWall, 0.1);
    EXPECT_LT(f.largestWall, breeze.largestWall + swirl.largestWall)
        << report << "; the breeze alone: " << breeze.largestWall << ", the free vortex: " << swirl.largestWall;
    EXPECT_LT(f.largestRoof, breeze.largestRoof + swirl.largestRoof)
        << report << "; the breeze alone: " << breeze.largestRoof << ", the free vortex: " << swirl.largestRoof;
}

}  // namespace
}  // namespace windfx
