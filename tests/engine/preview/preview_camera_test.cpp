#include "engine/preview/preview_camera.h"

#include <gtest/gtest.h>

namespace windfx {
namespace {

void expectProjects(const PreviewCamera& c, Vec3d p, double x, double y, double depth)
{
    const ScreenPoint s = c.project(p);
    EXPECT_NEAR(s.x, x, 1e-9) << p;
    EXPECT_NEAR(s.y, y, 1e-9) << p;
    EXPECT_NEAR(s.depth, depth, 1e-9) << p;
}

// Orthographic: x_s = W/2 + s (o·right), y_s = H/2 − s (o·up), with o = p − centre.
TEST(PreviewCamera, OrthographicFrontLooksAlongPlusYWithXRightAndZUp)
{
    const PreviewCamera c = orthographicCamera(PreviewView::Front, {1, 0, 2}, 10.0, 100, 80);
    // o = (2, 5, −1): 50 + 10·2 = 70, 40 − 10·(−1) = 50, depth o·ŷ = 5.
    expectProjects(c, {3, 5, 1}, 70, 50, 5);
    // Farther along +y is deeper and lands on the same pixel.
    expectProjects(c, {3, 9, 1}, 70, 50, 9);
}

TEST(PreviewCamera, OrthographicTopLooksDownWithXRightAndYUp)
{
    const PreviewCamera c = orthographicCamera(PreviewView::Top, {0, 0, 0}, 10.0, 100, 80);
    // o = (1, 2, 3): 50 + 10 = 60, 40 − 20 = 20, depth o·(−ẑ) = −3 (higher points are nearer).
    expectProjects(c, {1, 2, 3}, 60, 20, -3);
}

TEST(PreviewCamera, OrthographicSideLooksAlongMinusXWithYRight)
{
    const PreviewCamera c = orthographicCamera(PreviewView::Side, {0, 0, 0}, 4.0, 100, 80);
    // o = (−3, 1, 2): 50 + 4·1 = 54, 40 − 4·2 = 32, depth o·(−x̂) = 3.
    expectProjects(c, {-3, 1, 2}, 54, 32, 3);
}

TEST(PreviewCamera, PerspectiveDividesByDepth)
{
    // Eye 10 m in front of the origin looking along +y; a 90° vertical field over 100 px gives a
    // focal length of 50 / tan 45° = 50 px. (2, 0, 1): depth 10, x = 100 + 50·2/10, y = 50 − 50·1/10.
    const PreviewCamera c = perspectiveCamera({0, -10, 0}, {0, 0, 0}, 90.0, 200, 100);
    EXPECT_NEAR(c.scale, 50.0, 1e-9);
    expectProjects(c, {2, 0, 1}, 110, 45, 10);
    expectProjects(c, {0, 0, 0}, 100, 50, 10);
    expectProjects(c, {2, 10, 1}, 105, 47.5, 20);
    EXPECT_NEAR(c.pixelsPerMetre(10.0), 5.0, 1e-12);
}

TEST(PreviewCamera, TheRayThroughAProjectedPointPassesThroughIt)
{
    const PreviewCamera c = perspectiveCamera({-4, -9, 5}, {1, 2, 1}, 40.0, 320, 200);
    const Vec3d p{2.5, 1.0, 2.0};
    const ScreenPoint s = c.project(p);
    Vec3d origin, direction;
    c.ray(s.x, s.y, origin, direction);
    const Vec3d toPoint = p - origin;
    EXPECT_NEAR(length(cross(direction, toPoint)), 0.0, 1e-9);
    EXPECT_GT(dot(direction, toPoint), 0.0);
}

TEST(PreviewCamera, RobustBoundsIgnoreStraysAndIncludeTheOrigin)
{
    PreviewPoints points;
    for (int i = 0; i < 1000; ++i)
        points.push(5.0f + 0.001f * i, 4.0f, 2.0f + 0.002f * i, 1, 1, 1, 0.01f, PreviewKind::Dust);
    points.push(500.0f, 4.0f, 2.0f, 1, 1, 1, 0.01f, PreviewKind::Dust);  // a stray far away
    const PreviewBounds b = robustBounds(points);
    EXPECT_NEAR(b.min.x, -1.0, 1e-9);  // the ground around the origin
    EXPECT_LT(b.max.x, 6.1);           // the stray is beyond the 99th percentile
    EXPECT_GT(b.max.x, 5.9);
    EXPECT_NEAR(b.min.z, 0.0, 1e-9);
    EXPECT_NEAR(b.max.z, 2.0 + 0.002 * 990, 0.01);
}

TEST(PreviewCamera, FramingKeepsTheBoundsInsideThePictureAndFillsMostOfIt)
{
    const PreviewBounds b{{-1, -2, 0}, {7, 3, 5}};
    for (PreviewView view : {PreviewView::Perspective, PreviewView::Front, PreviewView::Side, PreviewView::Top}) {
        const PreviewCamera c = framePreview(b, view, 960, 540);
        double minX = 1e9, maxX = -1e9, minY = 1e9, maxY = -1e9;
        for (int i = 0; i < 8; ++i) {
            const Vec3d p{(i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z};
            const ScreenPoint s = c.project(p);
            minX = std::min(minX, s.x), maxX = std::max(maxX, s.x), minY = std::min(minY, s.y),
            maxY = std::max(maxY, s.y);
        }
        const std::string name = c.describe();
        EXPECT_GE(minX, -1e-6) << name;
        EXPECT_LE(maxX, 960 + 1e-6) << name;
        EXPECT_GE(minY, -1e-6) << name;
        EXPECT_LE(maxY, 540 + 1e-6) << name;
        EXPECT_TRUE(maxX - minX > 0.8 * 960 || maxY - minY > 0.8 * 540) << name << ": the bounds fill too little";
    }
}

TEST(PreviewCamera, ViewNamesRoundTrip)
{
    for (PreviewView view : {PreviewView::Perspective, PreviewView::Front, PreviewView::Side, PreviewView::Top})
        EXPECT_EQ(parsePreviewView(previewViewName(view)), view);
    EXPECT_FALSE(parsePreviewView("diagonal"));
}

}  // namespace
}  // namespace windfx
