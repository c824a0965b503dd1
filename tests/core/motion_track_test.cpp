#include "core/motion_track.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "core/errors.h"
#include "core/preset_table.h"

namespace windfx {
namespace {

std::string errorOf(const std::function<void()>& f)
{
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

const Vec3d kRest{1.0, 2.0, 0.5};

MotionTrack van()
{
    return MotionTrack(
        kRest, {{0.0, {-10.0, 0.0, 1.0}}, {1.0, {-2.0, 0.0, 1.0}}, {2.5, {8.0, 1.0, 1.0}}, {4.0, {14.0, 1.0, 1.5}}},
        {});
}

MotionTrack door()
{
    return MotionTrack(kRest, {},
                       {{0.0, {0.0, 0.0, 1.0}, 0.0},
                        {1.0, {0.0, 0.0, 1.0}, 60.0},
                        {1.5, {0.0, 0.0, 1.0}, 100.0},
                        {3.0, {0.3, 0.0, 1.0}, 20.0}});
}

TEST(MotionTrack, PassesThroughItsKeysAndHoldsOutsideThem)
{
    const MotionTrack m = van();
    EXPECT_EQ(m.at(1.0).centre, (Vec3d{-2.0, 0.0, 1.0}));
    EXPECT_EQ(m.at(2.5).centre, (Vec3d{8.0, 1.0, 1.0}));
    for (double t : {-5.0, 0.0}) {
        EXPECT_EQ(m.at(t).centre, (Vec3d{-10.0, 0.0, 1.0})) << t;
        EXPECT_EQ(m.at(t).velocity, (Vec3d{0.0, 0.0, 0.0})) << t;
    }
    for (double t : {4.0, 9.0}) {
        EXPECT_EQ(m.at(t).centre, (Vec3d{14.0, 1.0, 1.5})) << t;
        EXPECT_EQ(m.at(t).velocity, (Vec3d{0.0, 0.0, 0.0})) << t;
    }
    EXPECT_FALSE(MotionTrack(kRest).moves());
    EXPECT_EQ(MotionTrack(kRest).at(3.0).centre, kRest);
}

// The velocity is the time derivative of the path, and it is continuous across every key (C¹).
TEST(MotionTrack, TheVelocityIsThePathsDerivativeAndContinuous)
{
    const MotionTrack m = van();
    const double h = 1e-6;
    for (double t = -0.5; t <= 4.5; t += 0.0625) {
        // At a key the difference straddles a jump in acceleration (C¹, not C²): O(h) there.
        const Vec3d fd = (1.0 / (2 * h)) * (m.at(t + h).centre - m.at(t - h).centre);
        EXPECT_LT(length(fd - m.at(t).velocity), 5e-5) << t;
    }
    for (double key : {0.0, 1.0, 2.5, 4.0}) {
        EXPECT_LT(length(m.at(key - 1e-9).velocity - m.at(key + 1e-9).velocity), 1e-6) << key;
    }
    // The inner keys' tangent is the chord of their neighbours: (8 − (−10)) / 2.5 at t = 1.
    EXPECT_NEAR(m.at(1.0).velocity.x, 18.0 / 2.5, 1e-12);
}

// R(t) is the axis-angle turn at each key, a rotation everywhere, and its rate is ω×: Ṙ = [ω]× R.
TEST(MotionTrack, TheOrientationTurnsThroughItsKeysWithAContinuousSpin)
{
    const MotionTrack m = door();
    const RigidState at1 = m.at(1.0);
    const double c = std::cos(std::numbers::pi / 3), s = std::sin(std::numbers::pi / 3);
    EXPECT_NEAR(at1.R[0][0], c, 1e-12);
    EXPECT_NEAR(at1.R[1][0], s, 1e-12);
    EXPECT_NEAR(at1.R[2][2], 1.0, 1e-12);
    const double h = 1e-6;
    for (double t = -0.25; t <= 3.25; t += 0.05) {
        const RigidState a = m.at(t), plus = m.at(t + h), minus = m.at(t - h);
        double worstOrtho = 0.0, worstRate = 0.0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                double rrT = 0.0;
                for (int k = 0; k < 3; ++k) rrT += a.R[i][k] * a.R[j][k];
                worstOrtho = std::max(worstOrtho, std::abs(rrT - (i == j ? 1.0 : 0.0)));
                const double rate = (plus.R[i][j] - minus.R[i][j]) / (2 * h);
                const Vec3d column{a.R[0][j], a.R[1][j], a.R[2][j]};
                worstRate = std::max(worstRate, std::abs(rate - cross(a.spin, column)[i]));
            }
        EXPECT_LT(worstOrtho, 1e-12) << t;
        EXPECT_LT(worstRate, 1e-5) << t;
    }
    for (double key : {1.0, 1.5}) EXPECT_LT(length(m.at(key - 1e-9).spin - m.at(key + 1e-9).spin), 1e-5) << key;
    EXPECT_EQ(m.at(-1.0).spin, (Vec3d{0.0, 0.0, 0.0}));
    EXPECT_EQ(m.at(5.0).spin, (Vec3d{0.0, 0.0, 0.0}));
    // Turning about +z by more each key: the spin points up.
    EXPECT_GT(m.at(1.2).spin.z, 1.0);
}

// A body point goes round the centre with the body: place and toRest are inverses, and its
// velocity V + ω × (x − c) is the derivative of its place.
TEST(MotionTrack, BodyPointsMoveWithTheBody)
{
    const MotionTrack m(kRest, {{0.0, {0.0, 0.0, 0.0}}, {2.0, {4.0, -2.0, 1.0}}, {3.0, {5.0, 0.0, 1.0}}},
                        {{0.0, {1.0, 1.0, 0.0}, -30.0}, {2.5, {0.0, 0.0, 1.0}, 90.0}});
    const Vec3d point{2.0, 2.5, 1.5};
    const double h = 1e-6;
    for (double t = 0.0; t <= 3.0; t += 0.125) {
        const RigidState s = m.at(t);
        const Vec3d x = s.place(point, kRest);
        EXPECT_LT(length(s.toRest(x, kRest) - point), 1e-12);
        const Vec3d fd = (1.0 / (2 * h)) * (m.at(t + h).place(point, kRest) - m.at(t - h).place(point, kRest));
        EXPECT_LT(length(fd - s.velocityAt(x)), 1e-5) << t;
    }
}

TEST(MotionTrack, ParsesKeysAndNamesTheFileLineAndKeyOfABadOne)
{
    PresetDocument doc(
        "center_keys = [[0, [0, 0, 1]], [2.5, [10, 0, 1]]]\n"
        "rotation_keys = [[0, [0, 0, 1], 0], [1, [0, 0, 1], 90]]\n",
        "lane.toml");
    const MotionTrack m = parseMotionTrack(doc.root(), {0.0, 0.0, 1.0});
    EXPECT_TRUE(m.moves());
    EXPECT_EQ(m.firstKey(), 0.0);
    EXPECT_EQ(m.lastKey(), 2.5);
    EXPECT_EQ(m.at(2.5).centre, (Vec3d{10.0, 0.0, 1.0}));

    auto bad = [](const std::string& text) {
        PresetDocument d(text, "lane.toml");
        return errorOf([&] { parseMotionTrack(d.root(), {0.0, 0.0, 0.0}); });
    };
    const std::string order = bad("x = 1\ncenter_keys = [[1, [0, 0, 0]], [0.5, [1, 0, 0]]]\n");
    EXPECT_NE(order.find("lane.toml:2:"), std::string::npos) << order;
    EXPECT_NE(order.find("center_keys"), std::string::npos) << order;
    EXPECT_NE(order.find("time order"), std::string::npos) << order;
    EXPECT_NE(bad("center_keys = [[1, [0, 0, 0]], [1, [1, 0, 0]]]\n").find("time order"), std::string::npos);
    EXPECT_NE(bad("center_keys = [[0, [0, nan, 0]]]\n").find("finite"), std::string::npos);
    EXPECT_NE(bad("center_keys = [[inf, [0, 0, 0]]]\n").find("finite"), std::string::npos);
    EXPECT_NE(bad("center_keys = [[0, [0, 0]]]\n").find("expected [time, [x, y, z]]"), std::string::npos);
    EXPECT_NE(bad("center_keys = [[0, 1, 2, 3]]\n").find("element 0"), std::string::npos);
    EXPECT_NE(bad("center_keys = []\n").find("at least one"), std::string::npos);
    EXPECT_NE(bad("center_keys = 3\n").find("expected an array"), std::string::npos);
    const std::string axis = bad("rotation_keys = [[0, [0, 0, 1], 0], [1, [0, 0, 0], 90]]\n");
    EXPECT_NE(axis.find("rotation_keys: element 1: the axis must not be the zero vector"), std::string::npos) << axis;
    EXPECT_NE(bad("rotation_keys = [[0, [0, 0, 1]]]\n").find("[time, [x, y, z], number]"), std::string::npos);
    EXPECT_NE(bad("rotation_keys = [[0, [0, 0, 1], \"a\"]]\n").find("must be a number"), std::string::npos);
}

}  // namespace
}  // namespace windfx
