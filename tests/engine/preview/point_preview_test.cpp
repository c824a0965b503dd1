#include "engine/preview/point_preview.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>

#include "core/parallel.h"

namespace windfx {
namespace {

using Pixel = std::array<std::uint8_t, 3>;

int brightness(Pixel p) { return p[0] + p[1] + p[2]; }

PreviewPoints one(Vec3d p, float radius, Vec3f colour, PreviewKind kind)
{
    PreviewPoints points;
    points.push(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z), colour.x, colour.y, colour.z,
                radius, kind);
    return points;
}

::testing::AssertionResult redDominant(Pixel p)
{
    if (p[0] > 2 * p[1] && p[0] > 2 * p[2] && p[0] > 100) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "pixel (" << int(p[0]) << ", " << int(p[1]) << ", " << int(p[2]) << ")";
}

TEST(PointPreview, ASplatAtTheLookAtPointColoursTheCentreAndNotTheCorners)
{
    const Vec3d target{1, 2, 1.5};
    const PreviewCamera camera = perspectiveCamera({-3, -8, 4}, target, 40.0, 200, 120);
    const RgbImage empty = renderPreview({}, camera);
    for (PreviewKind kind : {PreviewKind::Dust, PreviewKind::Smoke, PreviewKind::Leaves}) {
        const RgbImage image = renderPreview(one(target, 0.15f, {1, 0, 0}, kind), camera);
        EXPECT_TRUE(redDominant(image.at(100, 60))) << int(kind);
        EXPECT_EQ(image.at(5, 5), empty.at(5, 5)) << int(kind);
        EXPECT_EQ(image.at(190, 110), empty.at(190, 110)) << int(kind);
        EXPECT_EQ(image.at(100, 10), empty.at(100, 10)) << int(kind);
    }
    // A leaf is opaque: its centre is exactly its colour.
    EXPECT_EQ(renderPreview(one(target, 0.15f, {1, 0, 0}, PreviewKind::Leaves), camera).at(100, 60),
              (Pixel{255, 0, 0}));
}

TEST(PointPreview, TinyParticlesStillCoverAboutAPixel)
{
    const PreviewCamera camera = orthographicCamera(PreviewView::Front, {0, 0, 1}, 10.0, 64, 64);
    const RgbImage empty = renderPreview({}, camera);
    // 1 mm at 10 px/m is 0.01 px; the minimum size still draws it (centre pixel (32, 32) holds it).
    const RgbImage image = renderPreview(one({0.05, 0, 0.95}, 0.001f, {1, 0, 0}, PreviewKind::Dust), camera);
    EXPECT_TRUE(redDominant(image.at(32, 32)));
    EXPECT_EQ(image.at(34, 32), empty.at(34, 32));
}

// Orthographic top view, 10 px/m, centred on (2.05, 2.05): pixel column i is at
// x = 2.05 + (i + 0.5 − 50)/10, so the line x = k runs down column 10k + 29; row j is at
// y = 2.05 − (j + 0.5 − 50)/10, so y = k runs along row 70 − 10k. Every 5 m the line is stronger.
TEST(PointPreview, GroundGridLinesLieOnTheExpectedRowsAndColumns)
{
    const RgbImage image = renderPreview({}, orthographicCamera(PreviewView::Top, {2.05, 2.05, 0}, 10.0, 100, 100));
    const int row = 55;  // y = 1.5: between lines
    const int none = brightness(image.at(44, row)), minor = brightness(image.at(39, row));
    const int major = brightness(image.at(79, row));
    EXPECT_GT(minor, none + 10) << "x = 1 m";
    EXPECT_GT(brightness(image.at(49, row)), none + 10) << "x = 2 m";
    EXPECT_GT(major, minor + 10) << "x = 5 m";
    EXPECT_GT(brightness(image.at(29, row)), minor + 10) << "x = 0 m";
    EXPECT_EQ(brightness(image.at(41, row)), none) << "two pixels off a line is background";
    const int column = 44;  // x = 1.55
    EXPECT_GT(brightness(image.at(column, 60)), none + 10) << "y = 1 m";
    EXPECT_GT(brightness(image.at(column, 20)), brightness(image.at(column, 60)) + 10) << "y = 5 m";
    EXPECT_EQ(brightness(image.at(column, 57)), brightness(image.at(41, 57))) << "between lines";
}

TEST(PointPreview, FrontViewShowsTheGroundLineAndHeights)
{
    // Front view: x as in the top view above, z = 2.05 − (j + 0.5 − 50)/10: the ground z = 0 is row 70.
    const RgbImage image = renderPreview({}, orthographicCamera(PreviewView::Front, {2.05, 0, 2.05}, 10.0, 100, 100));
    EXPECT_GT(brightness(image.at(44, 70)), brightness(image.at(44, 67)) + 10) << "the ground line";
    EXPECT_GT(brightness(image.at(44, 60)), brightness(image.at(44, 57)) + 10) << "z = 1 m";
    EXPECT_LT(brightness(image.at(44, 80)), brightness(image.at(44, 67))) << "under the ground is darker";
    EXPECT_EQ(brightness(image.at(39, 80)), brightness(image.at(44, 80))) << "no lines underground";
}

TEST(PointPreview, ANearSplatHidesAFarOneWhateverTheInputOrder)
{
    const PreviewCamera front = orthographicCamera(PreviewView::Front, {0, 0, 1}, 40.0, 64, 64);
    for (bool nearFirst : {true, false}) {
        PreviewPoints points;
        auto addNear = [&] { points.push(0, -1, 1, 1, 0, 0, 0.2f, PreviewKind::Leaves); };  // front looks along +y
        auto addFar = [&] { points.push(0, 1, 1, 0, 1, 0, 0.2f, PreviewKind::Leaves); };
        nearFirst ? (addNear(), addFar()) : (addFar(), addNear());
        EXPECT_EQ(renderPreview(points, front).at(32, 32), (Pixel{255, 0, 0})) << nearFirst;
    }
    // In perspective too.
    const PreviewCamera perspective = perspectiveCamera({0, -10, 1}, {0, 0, 1}, 30.0, 64, 64);
    PreviewPoints points = one({0, 3, 1}, 0.3f, {0, 1, 0}, PreviewKind::Leaves);
    points.push(0, -2, 1, 1, 0, 0, 0.2f, PreviewKind::Leaves);
    EXPECT_EQ(renderPreview(points, perspective).at(32, 32), (Pixel{255, 0, 0}));
}

TEST(PointPreview, AnOrientedLeafIsAnEllipse)
{
    // Front view, 20 px/m: a disc of radius 0.5 m is 10 px in radius.
    const PreviewCamera camera = orthographicCamera(PreviewView::Front, {0, 0, 1}, 20.0, 64, 64);
    auto leaf = [&](float nx, float ny, float nz) {
        PreviewPoints points = one({0.025, 0, 0.975}, 0.5f, {1, 0, 0}, PreviewKind::Leaves);
        points.setNormal(0, nx, ny, nz);
        return renderPreview(points, camera);
    };
    const Pixel red{255, 0, 0};
    const RgbImage facing = leaf(0, 1, 0), flat = leaf(0, 0, 1), upright = leaf(1, 0, 0);
    // Facing the camera: round, 10 px each way from the centre pixel (32, 32).
    EXPECT_EQ(facing.at(32 + 7, 32), red);
    EXPECT_EQ(facing.at(32, 32 + 7), red);
    // Lying flat, seen edge-on: a horizontal line about a pixel thick.
    EXPECT_EQ(flat.at(32 + 7, 32), red);
    EXPECT_NE(flat.at(32, 32 + 3), red);
    EXPECT_NE(flat.at(32, 32 - 3), red);
    // Upright across the view: a vertical line.
    EXPECT_EQ(upright.at(32, 32 + 7), red);
    EXPECT_NE(upright.at(32 + 3, 32), red);
    // Tilted 60° from facing: the vertical semi-axis shrinks to 10 cos 60° = 5 px.
    const RgbImage tilted = leaf(0, 0.5f, 0.8660254f);
    EXPECT_EQ(tilted.at(32 + 8, 32), red);
    EXPECT_EQ(tilted.at(32, 32 + 3), red);
    EXPECT_NE(tilted.at(32, 32 + 7), red);
}

PreviewPoints cloud(std::size_t n)
{
    std::mt19937 random(12345);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    PreviewPoints points;
    for (std::size_t i = 0; i < n; ++i) {
        const PreviewKind kind = static_cast<PreviewKind>(i % 3);
        points.push(6 * unit(random) - 1, 4 * unit(random) - 2, 4 * unit(random), unit(random), unit(random),
                    unit(random), 0.005f + 0.05f * unit(random), kind);
        if (kind == PreviewKind::Leaves) points.setNormal(points.size() - 1, 0.6f, 0.0f, 0.8f);
    }
    // Equal depths: the tie-break must not depend on the schedule either.
    for (int i = 0; i < 50; ++i) points.push(1, 0, 1, float(i % 2), 0.5f, 0.2f, 0.1f, PreviewKind::Dust);
    return points;
}

TEST(PointPreview, SameBytesOnOneAndTwoThreadsAndSerially)
{
    const PreviewPoints points = cloud(30000);
    for (PreviewView view : {PreviewView::Perspective, PreviewView::Top}) {
        const PreviewCamera camera = framePreview(robustBounds(points), view, 480, 270);
        RgbImage oneThread, twoThreads, serial;
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
            oneThread = renderPreview(points, camera);
        }
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
            twoThreads = renderPreview(points, camera);
        }
        {
            SerialScope scope;
            serial = renderPreview(points, camera);
        }
        EXPECT_TRUE(oneThread.pixels == twoThreads.pixels) << previewViewName(view);
        EXPECT_TRUE(oneThread.pixels == serial.pixels) << previewViewName(view);
        EXPECT_FALSE(oneThread.pixels == renderPreview({}, camera).pixels) << "the cloud must show";
    }
}

TEST(PointPreview, SmokeIsSofterThanDust)
{
    // The same particle as smoke spreads wider and fainter than as a dust grain.
    const PreviewCamera camera = orthographicCamera(PreviewView::Front, {0, 0, 1}, 100.0, 64, 64);
    const RgbImage empty = renderPreview({}, camera);
    const RgbImage smoke = renderPreview(one({0.005, 0, 0.995}, 0.03f, {1, 0, 0}, PreviewKind::Smoke), camera);
    const RgbImage dust = renderPreview(one({0.005, 0, 0.995}, 0.03f, {1, 0, 0}, PreviewKind::Dust), camera);
    EXPECT_GT(dust.at(32, 32)[0], smoke.at(32, 32)[0]);
    EXPECT_EQ(dust.at(32 + 8, 32), empty.at(32 + 8, 32));
    EXPECT_GT(smoke.at(32 + 8, 32)[0], empty.at(32 + 8, 32)[0]);
}

}  // namespace
}  // namespace windfx
