#include "fields/uniform_flow.h"

#include <gtest/gtest.h>

#include "fields/wind_field.h"

namespace windfx {
namespace {

TEST(UniformFlow, IsTheSameVelocityEverywhereWithZeroJacobian)
{
    const WindField wind({UniformFlow(UniformFlowDef{{2.0, -1.0, 0.5}})});
    for (const Vec3d x : {Vec3d{0, 0, 0}, Vec3d{100, -3, 7}, Vec3d{-1e3, 1e3, 0.25}}) {
        const WindSample s = wind.sampleAt(x, 3.0);
        EXPECT_NEAR(s.velocity.x(), 2.0, 1e-12) << x;
        EXPECT_NEAR(s.velocity.y(), -1.0, 1e-12) << x;
        EXPECT_NEAR(s.velocity.z(), 0.5, 1e-12) << x;
        EXPECT_EQ(s.jacobian.norm(), 0.0) << x;
    }
}

TEST(UniformFlow, PotentialIsHalfUCrossX)
{
    const UniformFlow flow(UniformFlowDef{{2.0, -1.0, 0.5}});
    const double x[1] = {3.0}, y[1] = {-2.0}, z[1] = {1.5};
    PotentialJetBlock<double> jet;
    jet.clear(1, JetOrder::Second);
    flow.accumulate<JetOrder::Second>(PositionBlock<double>{x, y, z, 1}, 0.0, jet);
    const Vec3d expected = 0.5 * cross(Vec3d{2.0, -1.0, 0.5}, Vec3d{3.0, -2.0, 1.5});
    EXPECT_DOUBLE_EQ(jet.psi[0][0], expected.x);
    EXPECT_DOUBLE_EQ(jet.psi[1][0], expected.y);
    EXPECT_DOUBLE_EQ(jet.psi[2][0], expected.z);
}

}  // namespace
}  // namespace windfx
