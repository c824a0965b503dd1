// Moving obstacles (Bridson et al. 2007, fields/wind_field.h): near a moving solid the potential
// blends towards the potential of its rigid motion, so the air it pushes goes round it, its
// surface lets no air through relative to itself (u·n = V_surface·n), the air inside moves with
// it, and the wind stays divergence-free. Seen from the solid, a sphere moving through still
// air is a still sphere in a wind of −V.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "emitters/counter_rng.h"
#include "field_test_support.h"
#include "fields/verification.h"

namespace windfx {
namespace {

WindTerm always(WindPrimitive p) { return WindTerm{std::move(p), TimeWindow{}, std::nullopt}; }

// Keys 1 s apart along a straight line at velocity V: the Catmull–Rom tangents at the inner keys
// are V, so between the second and third key the motion is uniform.
MotionTrack steadyTrack(const Vec3d& rest, const Vec3d& start, const Vec3d& V)
{
    std::vector<MotionTrack::CentreKey> keys;
    for (int k = 0; k < 4; ++k) keys.push_back({double(k), start + double(k) * V});
    return MotionTrack(rest, keys, {});
}

Obstacle movingSphere(const Vec3d& start, const Vec3d& V, double radius = 0.8)
{
    Obstacle o{SphereObstacle{{0.0, 0.0, 0.0}, radius}, 0.5};
    o.motion = steadyTrack({0.0, 0.0, 0.0}, start, V);
    return o;
}

// A box turning about z at `degreesPerSecond` (keys every 0.25 s) while it moves along x.
Obstacle turningBox(double degreesPerSecond)
{
    Obstacle o{BoxObstacle{{0.0, 0.0, 1.0}, {1.2, 0.5, 0.7}}, 0.4};
    std::vector<MotionTrack::RotationKey> turns;
    for (int k = 0; k <= 16; ++k) turns.push_back({0.25 * k, {0.0, 0.0, 1.0}, degreesPerSecond * 0.25 * k});
    std::vector<MotionTrack::CentreKey> path;
    for (int k = 0; k <= 4; ++k) path.push_back({double(k), {-3.0 + 1.5 * k, 0.2 * k, 1.0}});
    o.motion = MotionTrack({0.0, 0.0, 1.0}, path, turns);
    return o;
}

Eigen::Vector3d eigen(const Vec3d& v) { return {v.x, v.y, v.z}; }

// Surface points of a posed sphere or box with their outward normals.
std::vector<std::pair<Vec3d, Vec3d>> surfaceOf(const Obstacle& posed, int n)
{
    std::vector<std::pair<Vec3d, Vec3d>> points;
    Obstacle rest = posed;
    rest.pose.reset();
    std::vector<Vec3d> local;
    if (const auto* s = std::get_if<SphereObstacle>(&rest.shape)) {
        for (int i = 0; i < n * n; ++i) {
            const double z = 1.0 - (2.0 * i + 1.0) / (n * n), r = std::sqrt(1.0 - z * z);
            const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
            local.push_back(s->center + s->radius * Vec3d{r * std::cos(phi), r * std::sin(phi), z});
        }
    } else if (const auto* b = std::get_if<BoxObstacle>(&rest.shape)) {
        for (int axis = 0; axis < 3; ++axis)
            for (double side : {-1.0, 1.0})
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j) {
                        Vec3d p = b->center;
                        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                        p[axis] += side * b->halfSize[axis];
                        p[u] += b->halfSize[u] * (1.8 * (i + 0.5) / n - 0.9);
                        p[v] += b->halfSize[v] * (1.8 * (j + 0.5) / n - 0.9);
                        local.push_back(p);
                    }
    }
    for (const Vec3d& p : local) {
        const Vec3d x = posed.pose ? posed.pose->state.place(p, posed.pose->restCentre) : p;
        const Vec3d g = posed.distanceAt(x).gradient;
        points.push_back({x, (1.0 / length(g)) * g});
    }
    return points;
}

TEST(MovingObstacles, ASphereMovingThroughStillAirLetsNoAirThroughItsSurface)
{
    const Vec3d V{3.0, 0.0, -1.0};
    const WindField wind({}, {movingSphere({-4.0, 0.0, 2.0}, V)});
    for (const double t : {1.0, 1.4, 1.9}) {
        const Obstacle posed = wind.posedObstacles(t)[0];
        ASSERT_TRUE(posed.pose.has_value());
        EXPECT_NEAR(length(posed.pose->state.velocity - V), 0.0, 1e-12);
        double worstFlux = 0.0, worstDivergence = 0.0;
        for (const auto& [x, n] : surfaceOf(posed, 24)) {
            const WindSample s = wind.sampleAt(x, t);
            worstFlux = std::max(worstFlux, std::abs((s.velocity - eigen(V)).dot(eigen(n))));
        }
        // Divergence at rounding, in the air round it; inside it the air moves with it.
        const Vec3d c = posed.pose->state.centre;
        for (const Vec3d& x : test::randomPoints(400, c - Vec3d{2.5, 2.5, 2.5}, c + Vec3d{2.5, 2.5, 2.5}, 7)) {
            const WindSample s = wind.sampleAt(x, t);
            worstDivergence = std::max(worstDivergence, std::abs(s.jacobian.trace()));
            if (length(x - c) < 0.79) {
                EXPECT_LT((s.velocity - eigen(V)).norm(), 1e-12) << x;
            }
        }
        EXPECT_LT(worstFlux, 1e-6) << "t = " << t;
        EXPECT_LT(worstDivergence, 1e-9 * length(V)) << "t = " << t;
        // Beyond its ramp the still air is untouched.
        const double reach = 0.8 + posed.rampDistance();
        EXPECT_EQ(wind.sampleAt(c + Vec3d{0.0, reach + 0.01, 0.0}, t).velocity.norm(), 0.0);
        EXPECT_GT(wind.sampleAt(c + Vec3d{0.0, 0.9, 0.0}, t).velocity.norm(), 0.1 * length(V));
    }
}

TEST(MovingObstacles, SeenFromTheSphereItIsAStillSphereInAWindOfMinusV)
{
    const Vec3d V{2.0, 1.0, 0.5};
    const WindField moving({}, {movingSphere({-2.0, 1.0, 3.0}, V, 0.7)});
    UniformFlowDef against;
    against.velocity = -1.0 * V;
    const Vec3d still{5.0, -3.0, 1.0};
    const WindField standing({always(UniformFlow(against))}, {Obstacle{SphereObstacle{still, 0.7}, 0.5}});
    ASSERT_NEAR(moving.obstacles()[0].rampDistance(), standing.obstacles()[0].rampDistance(), 1e-12);
    double worst = 0.0;
    for (const double t : {1.1, 1.5, 1.8}) {
        const Vec3d c = moving.posedObstacles(t)[0].pose->state.centre;
        for (const Vec3d& y : test::randomPoints(500, {-2.5, -2.5, -2.5}, {2.5, 2.5, 2.5}, 11)) {
            const Eigen::Vector3d seen = moving.sampleAt(c + y, t).velocity - eigen(V);
            const Eigen::Vector3d expected = standing.sampleAt(still + y, t).velocity;
            worst = std::max(worst, (seen - expected).norm());
        }
    }
    EXPECT_LT(worst, 1e-9 * length(V));
}

TEST(MovingObstacles, ATurningBoxCarriesItsAirAndLetsNoneThroughItsFaces)
{
    UniformFlowDef breeze;
    breeze.velocity = {1.5, 0.5, 0.0};
    const WindField wind({always(UniformFlow(breeze))}, {turningBox(40.0)});
    for (const double t : {0.6, 1.3, 2.2}) {
        const Obstacle posed = wind.posedObstacles(t)[0];
        ASSERT_TRUE(posed.pose && posed.pose->turned);
        EXPECT_GT(length(posed.pose->state.spin), 0.5);
        double worstFlux = 0.0, speed = 0.0;
        for (const auto& [x, n] : surfaceOf(posed, 10)) {
            const WindSample s = wind.sampleAt(x, t);
            worstFlux = std::max(worstFlux, std::abs((s.velocity - eigen(posed.velocityAt(x))).dot(eigen(n))));
            speed = std::max(speed, s.velocity.norm());
        }
        EXPECT_LT(worstFlux, 1e-6 * speed) << "t = " << t;
        const Vec3d c = posed.pose->state.centre;
        for (const Vec3d& x : test::randomPoints(300, c - Vec3d{3, 3, 1}, c + Vec3d{3, 3, 2}, 3)) {
            const WindSample s = wind.sampleAt(x, t);
            EXPECT_LT(std::abs(s.jacobian.trace()), 1e-9 * speed) << x;
            if (posed.distanceAt(x).distance < -1e-3) {
                EXPECT_LT((s.velocity - eigen(posed.velocityAt(x))).norm(), 1e-9) << x;
            }
        }
    }
}

// A van driving along the ground in a breeze: the ground stays shut (no wind through it, to
// rounding), the van's faces let no air through relative to them, and the float SIMD path
// agrees with the double one.
TEST(MovingObstacles, AVanOnTheGroundInABreeze)
{
    UniformFlowDef breeze;
    breeze.velocity = {0.0, 2.0, 0.0};
    Obstacle van{BoxObstacle{{0.0, 0.0, 1.1}, {2.2, 0.9, 1.1}}, 0.5};
    van.motion = steadyTrack({0.0, 0.0, 1.1}, {-20.0, 0.0, 1.1}, {8.0, 0.0, 0.0});
    const WindField wind({always(UniformFlow(breeze))}, {Obstacle{GroundObstacle{0.0}, 1.0}, van});
    const double t = 1.5;
    const Obstacle posed = wind.posedObstacles(t)[1];
    const Vec3d c = posed.pose->state.centre;
    double groundFlux = 0.0, vanFlux = 0.0, fastest = 0.0;
    for (const Vec3d& x : test::randomPoints(400, Vec3d{c.x - 6, c.y - 4, 0}, Vec3d{c.x + 6, c.y + 4, 0}, 5)) {
        if (posed.distanceAt(x).distance < 0.0) continue;
        groundFlux = std::max(groundFlux, std::abs(wind.sampleAt(x, t).velocity.z()));
    }
    for (const auto& [x, n] : surfaceOf(posed, 10)) {
        if (x.z < 0.05) continue;  // the floor stands on the ground
        const WindSample s = wind.sampleAt(x, t);
        vanFlux = std::max(vanFlux, std::abs((s.velocity - Eigen::Vector3d(8.0, 0.0, 0.0)).dot(eigen(n))));
    }
    const std::vector<Vec3d> points =
        test::randomPoints(2000, Vec3d{c.x - 6, c.y - 4, 0.01}, Vec3d{c.x + 6, c.y + 4, 4}, 9);
    std::vector<float> x(points.size()), y(points.size()), z(points.size()), u(points.size()), v(points.size()),
        w(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        x[i] = float(points[i].x), y[i] = float(points[i].y), z[i] = float(points[i].z);
    wind.sample<float>(t, Vec3Span<const float>{x.data(), y.data(), z.data(), x.size()},
                       Vec3Span<float>{u.data(), v.data(), w.data(), x.size()});
    double worstFloat = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector3d exact = wind.sampleAt(points[i], t).velocity;
        fastest = std::max(fastest, exact.norm());
        worstFloat = std::max(worstFloat, (Eigen::Vector3d(u[i], v[i], w[i]) - exact).norm());
    }
    EXPECT_LT(groundFlux, 1e-9 * fastest);
    EXPECT_LT(vanFlux, 1e-6 * fastest);
    EXPECT_LT(worstFloat, 2e-3 * fastest);
    EXPECT_GT(fastest, 8.0);  // the van's own speed, carried by the air beside it
    EXPECT_LT(fastest, 2.5 * 8.0);
}

TEST(MovingObstacles, VerifyComparesTheWindInsideWithTheSolidsOwn)
{
    const WindField wind({}, {turningBox(60.0)});
    VerifyOptions options;
    options.min = {-4, -3, -1};
    options.max = {4, 3, 3};
    options.resolution = 16;
    options.time = 1.2;
    const VerifyReport report = verifyWind(wind, options);
    EXPECT_TRUE(report.passed()) << (report.failures.empty() ? "" : report.failures[0]);
    EXPECT_GT(report.interiorSamples, 0);
    EXPECT_LT(report.interiorMax, 1e-9);
    EXPECT_GT(report.freeFastest, 1.0);  // the box's own speed, for want of any wind
    ASSERT_TRUE(report.speedUp.has_value());
    EXPECT_LE(*report.speedUp, report.tolerances.maximumSpeedUp);
}

// A van passing close by a still wall, their ramps overlapping: the van's surface still moves the
// air with it exactly (a neighbour's ramp must not scale its rigid motion down), no air crosses
// the wall, the air inside both is their own, and the wind is smooth across the edge of the van's
// ramp (verify's local finite-difference order would see a jump there as −1).
TEST(MovingObstacles, AVanPassingAStillWallKeepsBothSurfacesShut)
{
    UniformFlowDef breeze;
    breeze.velocity = {0.5, -2.0, 0.0};
    Obstacle van{BoxObstacle{{0.0, 0.0, 1.1}, {2.4, 0.95, 1.1}}, 0.6};
    van.motion = steadyTrack({0.0, 0.0, 1.1}, {-12.0, 0.0, 1.1}, {8.0, 0.0, 0.0});
    const Obstacle wall{BoxObstacle{{0.0, -2.4, 1.0}, {6.0, 0.3, 1.0}}, 0.4};
    const WindField wind({always(UniformFlow(breeze))}, {Obstacle{GroundObstacle{0.0}, 0.3}, van, wall});
    const double t = 1.5;
    const std::vector<Obstacle> posed = wind.posedObstacles(t);
    ASSERT_GT(posed[2].rampDistance(), 1.0);  // the wall's ramp reaches the van's side
    double vanFlux = 0.0, wallFlux = 0.0, fastest = 0.0;
    for (const auto& [x, n] : surfaceOf(posed[1], 10)) {
        if (x.z < 0.05) continue;
        const WindSample s = wind.sampleAt(x, t);
        vanFlux = std::max(vanFlux, std::abs((s.velocity - Eigen::Vector3d(8.0, 0.0, 0.0)).dot(eigen(n))));
        fastest = std::max(fastest, s.velocity.norm());
    }
    for (const auto& [x, n] : surfaceOf(posed[2], 10)) {
        if (x.z < 0.05) continue;
        wallFlux = std::max(wallFlux, std::abs(wind.sampleAt(x, t).velocity.dot(eigen(n))));
    }
    EXPECT_LT(vanFlux, 1e-6 * fastest);
    EXPECT_LT(wallFlux, 1e-6 * fastest);
    VerifyOptions options;
    options.min = {-9, -4, 0};
    options.max = {3, 3, 4};
    options.resolution = 24;
    options.time = t;
    const VerifyReport report = verifyWind(wind, options);
    EXPECT_LT(report.analyticMax, 1e-9);
    EXPECT_GT(report.interiorSamples, 10);
    EXPECT_LT(report.interiorMax, 1e-9 * fastest);
    EXPECT_LT(report.normalFlowMax, 1e-6);
    ASSERT_TRUE(report.worstLocalOrder.has_value());
    EXPECT_GT(*report.worstLocalOrder, 0.5) << report.worstLocalAt;  // −1 at a jump
    // The SIMD finish takes the rigid motion and its relative ramps itself: the same wind in float.
    const std::vector<Vec3d> points = test::randomPoints(3000, {-9, -4, 0.01}, {3, 3, 4}, 12);
    std::vector<float> x(points.size()), y(points.size()), z(points.size()), u(points.size()), v(points.size()),
        w(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        x[i] = float(points[i].x), y[i] = float(points[i].y), z[i] = float(points[i].z);
    wind.sample<float>(t, Vec3Span<const float>{x.data(), y.data(), z.data(), x.size()},
                       Vec3Span<float>{u.data(), v.data(), w.data(), x.size()});
    double worstFloat = 0.0, fastestAnywhere = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector3d exact = wind.sampleAt(points[i], t).velocity;
        fastestAnywhere = std::max(fastestAnywhere, exact.norm());
        worstFloat = std::max(worstFloat, (Eigen::Vector3d(u[i], v[i], w[i]) - exact).norm());
    }
    EXPECT_LT(worstFloat, 2e-3 * fastestAnywhere);
}

// Obstacle::contains, the collisions' fast inside test, answers exactly as distanceAt's sign for
// spheres, boxes (still, moving and turned) and the ground, at random points and at points on
// and a rounding away from their surfaces and edges.
TEST(MovingObstacles, ContainsAgreesWithTheSignedDistanceEverywhere)
{
    std::vector<Obstacle> shapes{Obstacle{SphereObstacle{{0.3, -0.2, 1.1}, 0.9}, 0.5},
                                 Obstacle{BoxObstacle{{0.0, 0.5, 1.0}, {1.2, 0.5, 0.7}}, 0.4},
                                 Obstacle{GroundObstacle{0.25}, 1.0}};
    for (const double t : {0.0, 1.7, 3.1}) {
        shapes.push_back(movingSphere({-1.0, 0.0, 1.0}, {0.8, 0.3, 0.0}).posedAt(t));
        shapes.push_back(turningBox(40.0).posedAt(t));
    }
    CounterRng rng(31, 0, 0);
    std::size_t inside = 0, checked = 0;
    for (const Obstacle& o : shapes) {
        for (int i = 0; i < 4000; ++i) {
            Vec3d x{rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-1.0, 3.0)};
            if (i % 2) {
                // Onto the surface along the distance's gradient, then a few ulps either way.
                const DistanceSample d = o.distanceAt(x);
                x = x - d.distance * d.gradient;
                x.x = std::nextafter(x.x, (i % 4 == 1) ? 1e9 : -1e9);
            }
            const bool want = o.distanceAt(x).distance < 0.0;
            ASSERT_EQ(o.contains(x), want) << o.describe() << " at " << x.x << " " << x.y << " " << x.z;
            inside += want, ++checked;
        }
    }
    EXPECT_GT(inside, checked / 10);  // both answers are tested
    EXPECT_LT(inside, checked * 9 / 10);
}

}  // namespace
}  // namespace windfx
