// Obstacles deflect the wind and never make it: every primitive beside every obstacle shape, at
// distances from touching to clear and at several orientations, must keep the fastest wind with
// the obstacles within 2.5× the fastest without them, hold still air inside the solids, and
// agree between the double path (Jacobians, verification) and the float SIMD advection path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>

#include "field_test_support.h"
#include "fields/verification.h"

namespace windfx {
namespace {

WindTerm always(WindPrimitive p) { return WindTerm{std::move(p), TimeWindow{}, std::nullopt}; }

struct PrimitiveCase {
    std::string name;
    // The primitive placed at `at` (its centre, or its axis through it) with unit direction `axis`.
    std::function<WindPrimitive(const Vec3d& at, const Vec3d& axis)> make;
};

std::vector<PrimitiveCase> primitives()
{
    std::vector<PrimitiveCase> cases;
    cases.push_back({"uniform with gusts", [](const Vec3d&, const Vec3d& axis) {
                         UniformFlowDef d;
                         d.velocity = 2.0 * axis;
                         d.gustStrength = 0.4;
                         d.gustAngle = 25.0;
                         d.gustPeriod = 1.0;
                         return WindPrimitive(UniformFlow(d));
                     }});
    cases.push_back({"line vortex", [](const Vec3d& at, const Vec3d& axis) {
                         LineVortexDef d;
                         d.axis = {at, axis};
                         d.speed = 2.0;
                         d.coreRadius = 0.5;
                         return WindPrimitive(LineVortex(d));
                     }});
    cases.push_back({"line vortex with length", [](const Vec3d& at, const Vec3d& axis) {
                         LineVortexDef d;
                         d.axis = {at, axis};
                         d.speed = 1.5;
                         d.coreRadius = 0.8;
                         d.length = 3.0;
                         return WindPrimitive(LineVortex(d));
                     }});
    cases.push_back({"vortex ring", [](const Vec3d& at, const Vec3d& axis) {
                         VortexRingDef d;
                         d.axis = {at, axis};
                         d.radius = 1.2;
                         d.coreRadius = 0.3;
                         d.speed = 2.0;
                         return WindPrimitive(VortexRing(d));
                     }});
    cases.push_back({"dust devil", [](const Vec3d& at, const Vec3d& axis) {
                         DustDevilDef d;
                         d.axis = {at - 2.0 * axis, axis};
                         d.height = 5.0;
                         d.coreRadius = 0.6;
                         d.swirlSpeed = 3.0;
                         d.updraftSpeed = 2.0;
                         return WindPrimitive(DustDevil(d));
                     }});
    cases.push_back({"curl noise", [](const Vec3d& at, const Vec3d&) {
                         CurlNoiseDef d;
                         d.amplitude = 1.0;
                         d.featureSize = 2.0;
                         d.octaves = 3;
                         d.seed = 5;
                         d.drift = 0.3 * at;  // a different pattern per placement
                         return WindPrimitive(CurlNoise(d));
                     }});
    return cases;
}

struct ObstacleCase {
    std::string name;
    std::function<Obstacle(const Vec3d& centre)> make;
    double size;  // m, how far the solid reaches from its centre
};

std::vector<ObstacleCase> obstacleCases(const std::string& levelSet)
{
    return {
        {"sphere",
         [](const Vec3d& c) {
             return Obstacle{SphereObstacle{c, 1.0}, 0.5};
         },
         1.0},
        {"small sphere",
         [](const Vec3d& c) {
             return Obstacle{SphereObstacle{c, 0.25}, 0.2};
         },
         0.25},
        {"box",
         [](const Vec3d& c) {
             return Obstacle{BoxObstacle{c, {1.0, 0.8, 1.2}}, 0.5};
         },
         1.2},
        {"wall",
         [](const Vec3d& c) {
             return Obstacle{BoxObstacle{c, {2.5, 0.1, 1.0}}, 0.3};
         },
         2.5},
        {"level set",
         [levelSet](const Vec3d& c) {
             Obstacle o{LevelSetObstacle(levelSet, "", 0.5), 0.5};
             (void)c;  // written about its own centre (below)
             return o;
         },
         0.9},
    };
}

constexpr double kLevelSetRadius = 0.9;
const Vec3d kLevelSetCentre{0.0, 0.0, 0.0};

struct Placement {
    Vec3d primitiveAt;  // relative to the obstacle's centre
    Vec3d axis;
};

std::vector<Placement> placements(double size)
{
    const double s = 1.0 / std::sqrt(2.0), t = 1.0 / std::sqrt(3.0);
    return {
        {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}},         // through the obstacle
        {{0.0, size + 0.3, 0.0}, {0.0, 0.0, 1.0}},  // grazing it, upright
        {{0.0, 0.0, size + 0.6}, {1.0, 0.0, 0.0}},  // over it, across
        {{size + 1.5, 0.0, 0.5}, {s, 0.0, s}},      // beside it, tilted
        {{-(size + 3.0), 1.0, 0.0}, {t, t, t}},     // clear of it
    };
}

struct Outcome {
    ObstacleEffect effect;
    double floatError = 0.0;  // max |u_float − u_double| / fastest
};

Outcome measure(const WindField& wind, const Vec3d& lo, const Vec3d& hi, double time)
{
    VerifyOptions o;
    o.min = lo, o.max = hi, o.time = time, o.resolution = 21;
    Outcome out{measureObstacleEffect(wind, o), 0.0};
    // The advection path on a random cloud over the same box.
    const std::vector<Vec3d> points = test::randomPoints(2000, lo, hi, 77);
    std::vector<float> x(points.size()), y(points.size()), z(points.size()), u(points.size()), v(points.size()),
        w(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        x[i] = float(points[i].x), y[i] = float(points[i].y), z[i] = float(points[i].z);
    wind.sample<float>(time, Vec3Span<const float>{x.data(), y.data(), z.data(), x.size()},
                       Vec3Span<float>{u.data(), v.data(), w.data(), u.size()});
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Vec3d p{double(x[i]), double(y[i]), double(z[i])};
        const Eigen::Vector3d ref = wind.sampleAt(p, time).velocity;
        const double e = (Eigen::Vector3d(u[i], v[i], w[i]) - ref).norm();
        out.floatError = std::max(out.floatError, e / std::max(out.effect.freeFastest, 1e-9));
    }
    return out;
}

class ObstacleSweep : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        levelSet = test::writeSphereLevelSet("windfx_sweep_sphere", kLevelSetRadius, kLevelSetCentre, 0.05);
    }
    static void TearDownTestSuite() { std::filesystem::remove(levelSet); }
    static std::filesystem::path levelSet;
};
std::filesystem::path ObstacleSweep::levelSet;

// Each primitive beside each solid, the solid in free air.
TEST_F(ObstacleSweep, SolidsDeflectEveryPrimitiveAndHoldStillAir)
{
    double worst = 0.0;
    std::string worstCase;
    for (const ObstacleCase& oc : obstacleCases(levelSet.string())) {
        const bool isLevelSet = oc.name == "level set";
        const Vec3d centre = isLevelSet ? kLevelSetCentre : Vec3d{0.3, -0.2, 0.1};
        for (const PrimitiveCase& pc : primitives()) {
            for (const Placement& pl : placements(oc.size)) {
                const WindField wind({always(pc.make(centre + pl.primitiveAt, pl.axis))}, {oc.make(centre)});
                const Vec3d reach{5.0, 5.0, 5.0};
                const Outcome out = measure(wind, centre - reach, centre + reach, 0.7);
                std::ostringstream what;
                what << pc.name << " at " << pl.primitiveAt << " axis " << pl.axis << " beside the " << oc.name
                     << ": fastest " << out.effect.fastest << " m/s at " << out.effect.fastestAt << ", free "
                     << out.effect.freeFastest << " m/s";
                EXPECT_LE(out.effect.speedUp(), 2.5) << what.str();
                EXPECT_GT(out.effect.interiorSamples, 0) << what.str();
                EXPECT_LE(out.effect.interiorMax, 1e-9) << what.str() << "; inside " << out.effect.interiorAt;
                EXPECT_LT(out.floatError, 2e-3) << what.str();
                if (out.effect.speedUp() > worst) worst = out.effect.speedUp(), worstCase = what.str();
            }
        }
    }
    std::printf("worst speed-up %.3f: %s\n", worst, worstCase.c_str());
}

// Each primitive over the ground, alone and with a solid standing on it.
TEST_F(ObstacleSweep, TheGroundDeflectsEveryPrimitiveAndHoldsStillAir)
{
    double worst = 0.0;
    std::string worstCase;
    const double h = 0.0;
    const std::vector<Vec3d> axes{{1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, {0.6, 0.0, 0.8}, {0.8, 0.6, 0.0}};
    for (const PrimitiveCase& pc : primitives()) {
        for (double height : {0.0, 0.4, 1.5, 4.0}) {
            for (const Vec3d& axis : axes) {
                for (int solid = 0; solid < 3; ++solid) {
                    std::vector<Obstacle> obstacles{Obstacle{GroundObstacle{h}, 0.3}};
                    if (solid == 1) obstacles.push_back(Obstacle{BoxObstacle{{2.0, 1.0, 1.5}, {1.0, 1.0, 1.5}}, 0.5});
                    if (solid == 2) obstacles.push_back(Obstacle{SphereObstacle{{-2.0, 0.5, 1.2}, 0.9}, 0.4});
                    const WindField wind({always(pc.make({0.0, 0.0, height}, axis))}, obstacles);
                    const Outcome out = measure(wind, {-7.0, -7.0, -1.0}, {7.0, 7.0, 7.0}, 0.7);
                    std::ostringstream what;
                    what << pc.name << " at height " << height << " axis " << axis << " over the ground"
                         << (solid == 1   ? " by a building"
                             : solid == 2 ? " by a sphere"
                                          : "")
                         << ": fastest " << out.effect.fastest << " m/s at " << out.effect.fastestAt << ", free "
                         << out.effect.freeFastest << " m/s";
                    EXPECT_LE(out.effect.speedUp(), 2.5) << what.str();
                    EXPECT_GT(out.effect.interiorSamples, 0) << what.str();
                    EXPECT_LE(out.effect.interiorMax, 1e-9) << what.str() << "; inside " << out.effect.interiorAt;
                    EXPECT_LT(out.floatError, 2e-3) << what.str();
                    if (out.effect.speedUp() > worst) worst = out.effect.speedUp(), worstCase = what.str();
                }
            }
        }
    }
    std::printf("worst speed-up %.3f: %s\n", worst, worstCase.c_str());
}

// Where a primitive's potential has its zero must not matter (its gauge): the breeze's
// ψ = ½ U × (x − o) is zero at o, a vortex's grows like ln ρ from its axis. The same scene moved
// far from the origin (horizontally, over a ground) must blow the same wind, to rounding: before
// the gauge was chosen near each obstacle, a sphere 47 m from the origin sat in a jet.
TEST_F(ObstacleSweep, TheWindDoesNotDependOnWhereAPotentialIsZero)
{
    for (bool ground : {false, true}) {
        for (const PrimitiveCase& pc : primitives()) {
            if (pc.name == "curl noise") continue;  // its pattern is fixed in space
            for (const Vec3d& shift : {Vec3d{40.0, -25.0, ground ? 0.0 : 12.0}, Vec3d{-300.0, 120.0, 0.0}}) {
                auto scene = [&](const Vec3d& at) {
                    std::vector<Obstacle> obstacles{
                        Obstacle{SphereObstacle{at + Vec3d{1.5, 0.0, 2.0}, 0.8}, 0.4},
                        Obstacle{BoxObstacle{at + Vec3d{-1.5, 0.5, 1.5}, {1.0, 0.6, 1.5}}, 0.4}};
                    if (ground) obstacles.push_back(Obstacle{GroundObstacle{at.z}, 0.5});
                    return WindField({always(pc.make(at + Vec3d{0.0, -1.5, 2.5}, Vec3d{0.6, 0.0, 0.8}))}, obstacles);
                };
                const WindField here = scene({0.0, 0.0, 0.0}), there = scene(shift);
                double worst = 0.0, fastest = 0.0;
                for (const Vec3d& x : test::randomPoints(300, {-4.0, -4.0, 0.0}, {4.0, 4.0, 5.0}, 3)) {
                    const Eigen::Vector3d a = here.sampleAt(x, 0.3).velocity,
                                          b = there.sampleAt(x + shift, 0.3).velocity;
                    worst = std::max(worst, (a - b).norm());
                    fastest = std::max(fastest, a.norm());
                }
                EXPECT_GT(fastest, 0.5) << pc.name;
                EXPECT_LT(worst, 1e-9 * length(shift) * fastest)
                    << pc.name << (ground ? " over the ground" : "") << ", moved by " << shift;
            }
        }
    }
}

// Two solids close together, their ramp zones meeting, in free air and on the ground: the
// gauge they share must not make a jet between them (the courtyard's tree beside its building).
TEST_F(ObstacleSweep, NeighbouringSolidsShareTheirDeflection)
{
    double worst = 0.0;
    std::string worstCase;
    for (bool ground : {false, true}) {
        for (double gap : {0.15, 0.8, 2.0, 4.0}) {
            for (const PrimitiveCase& pc : primitives()) {
                for (const Vec3d& axis : {Vec3d{1.0, 0.0, 0.0}, Vec3d{0.0, 0.6, 0.8}}) {
                    const BoxObstacle box{{0.0, 0.0, 2.0}, {1.5, 1.5, 2.0}};
                    const SphereObstacle tree{{1.5 + gap + 1.2, -0.8, 3.2}, 1.2};
                    std::vector<Obstacle> obstacles{Obstacle{box, 0.6}, Obstacle{tree, 0.6}};
                    if (ground) obstacles.push_back(Obstacle{GroundObstacle{0.0}, 0.5});
                    const WindField wind({always(pc.make({1.5 + 0.5 * gap, 0.3, 2.5}, axis))}, obstacles);
                    const Outcome out = measure(wind, {-4.0, -5.0, ground ? -0.5 : -3.0}, {9.0, 5.0, 7.0}, 0.4);
                    std::ostringstream what;
                    what << pc.name << " axis " << axis << " between a building and a tree " << gap << " m apart"
                         << (ground ? " on the ground" : "") << ": fastest " << out.effect.fastest << " m/s at "
                         << out.effect.fastestAt << ", free " << out.effect.freeFastest << " m/s";
                    EXPECT_LE(out.effect.speedUp(), 2.5) << what.str();
                    EXPECT_LE(out.effect.interiorMax, 1e-9) << what.str() << "; inside " << out.effect.interiorAt;
                    EXPECT_LT(out.floatError, 2e-3) << what.str();
                    if (out.effect.speedUp() > worst) worst = out.effect.speedUp(), worstCase = what.str();
                }
            }
        }
    }
    std::printf("worst speed-up %.3f: %s\n", worst, worstCase.c_str());
}

}  // namespace
}  // namespace windfx
