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

}  // namespace
}  // namespace windfx
