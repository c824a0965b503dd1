#include "emitters/emitter_shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/errors.h"
#include "core/preset_table.h"

namespace windfx {
namespace {

constexpr int kSamples = 20000;

template <class Check>
void forSamples(const EmitterShape& shape, Check check)
{
    for (int k = 0; k < kSamples; ++k) {
        CounterRng rng(7, 1, static_cast<std::uint64_t>(k));
        check(sampleShape(shape, rng));
    }
}

TEST(EmitterShape, SphereVolumeAndSurface)
{
    const SphereShape ball{{1.0, 2.0, 3.0}, 0.5, false};
    int inner = 0;
    forSamples(ball, [&](Vec3d p) {
        const double r = length(p - ball.center);
        ASSERT_LE(r, 0.5 * (1 + 1e-12));
        inner += r < 0.25;
    });
    EXPECT_NEAR(inner / double(kSamples), 1.0 / 8, 0.01);  // uniform in volume
    SphereShape shell = ball;
    shell.surface = true;
    double meanZ = 0;
    forSamples(shell, [&](Vec3d p) {
        ASSERT_NEAR(length(p - ball.center), 0.5, 1e-12);
        meanZ += (p.z - ball.center.z) / kSamples;
    });
    EXPECT_NEAR(meanZ, 0.0, 0.01);
}

TEST(EmitterShape, BoxIsUniformInsideItsHalfSizes)
{
    const BoxShape box{{0.0, 0.0, 1.0}, {2.0, 0.5, 0.0}};
    double varianceX = 0, varianceY = 0;
    forSamples(box, [&](Vec3d p) {
        ASSERT_LE(std::abs(p.x), 2.0);
        ASSERT_LE(std::abs(p.y), 0.5);
        ASSERT_EQ(p.z, 1.0);  // a zero half size is a flat box
        varianceX += p.x * p.x / kSamples, varianceY += p.y * p.y / kSamples;
    });
    EXPECT_NEAR(varianceX, 4.0 / 3, 0.04);  // uniform on [−h, h]: h²/3
    EXPECT_NEAR(varianceY, 0.25 / 3, 0.004);
}

TEST(EmitterShape, DiscLiesInItsPlaneUniformByArea)
{
    const DiscShape disc{{0.0, 1.0, 0.0}, {0.0, 0.6, 0.8}, 2.0};
    int inner = 0;
    forSamples(disc, [&](Vec3d p) {
        const Vec3d d = p - disc.center;
        ASSERT_NEAR(dot(d, disc.normal), 0.0, 1e-12);
        ASSERT_LE(length(d), 2.0 * (1 + 1e-12));
        inner += length(d) < 1.0;
    });
    EXPECT_NEAR(inner / double(kSamples), 0.25, 0.01);
}

TEST(EmitterShape, LineAndPoint)
{
    const LineShape line{{0.0, 0.0, 0.0}, {2.0, 4.0, 0.0}};
    double meanT = 0;
    forSamples(line, [&](Vec3d p) {
        ASSERT_NEAR(p.y, 2.0 * p.x, 1e-12);
        ASSERT_GE(p.x, 0.0);
        ASSERT_LE(p.x, 2.0);
        meanT += p.x / 2.0 / kSamples;
    });
    EXPECT_NEAR(meanT, 0.5, 0.01);
    forSamples(PointShape{{3.0, 2.0, 1.0}}, [](Vec3d p) { ASSERT_EQ(p, (Vec3d{3.0, 2.0, 1.0})); });
}

TEST(EmitterShape, ConeDirectionsAreUniformBySolidAngle)
{
    const Vec3d axis{0.0, 0.0, 1.0};
    const double halfAngle = 30.0 * std::numbers::pi / 180.0;
    double meanCos = 0;
    for (int k = 0; k < kSamples; ++k) {
        CounterRng rng(3, 0, static_cast<std::uint64_t>(k));
        const Vec3d d = directionInCone(axis, halfAngle, rng);
        ASSERT_NEAR(length(d), 1.0, 1e-12);
        ASSERT_GE(dot(d, axis), std::cos(halfAngle) - 1e-12);
        meanCos += dot(d, axis) / kSamples;
    }
    EXPECT_NEAR(meanCos, 0.5 * (1.0 + std::cos(halfAngle)), 1e-3);
    CounterRng rng(3, 0, 0);
    EXPECT_EQ(directionInCone(axis, 0.0, rng), axis);
}

TEST(EmitterShape, PresetKeysBelongToTheirShape)
{
    auto parse = [](const std::string& text) {
        PresetDocument doc(text, "s.toml");
        const PresetTable t = doc.root();
        EmitterShape shape = parseEmitterShape(t);
        t.finish();
        return shape;
    };
    const EmitterShape disc = parse("shape = \"disc\"\nradius = 2\nnormal = [0, 0, 5]\n");
    EXPECT_EQ(emitterShapeName(disc), "disc");
    EXPECT_EQ(std::get<DiscShape>(disc).normal, (Vec3d{0.0, 0.0, 1.0}));
    EXPECT_EQ(emitterShapeName(parse("")), "sphere");
    try {
        parse("shape = \"box\"\nradius = 1\n");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("s.toml:2:1: radius: unknown key"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parse("shape = \"disc\"\nnormal = [0, 0, 0]\n"), InputError);
    EXPECT_THROW(parse("shape = \"cube\"\n"), InputError);
}

}  // namespace
}  // namespace windfx
