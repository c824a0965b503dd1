#include "engine/preview/frame_points.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointGroup.h>
#include <openvdb/tools/PointIndexGrid.h>
#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/errors.h"
#include "engine/cache/frame_writer.h"
#include "engine/cache/up_axis.h"
#include "engine/sim/particles/orientation.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name)
{
    return fs::temp_directory_path() / ("windfx_frame_points_" + std::to_string(::getpid()) + "_" + name);
}

ParticleSet particles(std::size_t n, float x0, float colour, float pscale)
{
    ParticleSet set;
    set.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        set.px[i] = x0 + 0.1f * static_cast<float>(i), set.py[i] = 1.0f, set.pz[i] = 2.0f;
        set.cr[i] = colour, set.cg[i] = 0.5f, set.cb[i] = 0.25f;
        set.pscale[i] = pscale;
        set.id[i] = static_cast<std::int64_t>(i);
    }
    return set;
}

TEST(FramePoints, ReadsPositionsColoursSizesAndKindsOfAWrittenFrame)
{
    const ParticleSet smoke = particles(40, 0.0f, 0.9f, 0.02f), dust = particles(25, 10.0f, 0.6f, 0.005f);
    const fs::path path = scratch("frame.vdb");
    FrameGroups groups{{"smoke", "dust"}, {"source"}};
    writeFrame(path, {&smoke, &dust}, FrameMetadata{}, CacheOptions{}, &groups);
    const PreviewPoints points = readFramePoints(path);
    fs::remove(path);

    ASSERT_EQ(points.size(), 65u);
    EXPECT_FALSE(points.hasNormals());
    int smokeSeen = 0, dustSeen = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const bool isDust = points.x[i] > 5.0f;  // the dust set starts at x = 10
        EXPECT_EQ(points.kind[i], isDust ? PreviewKind::Dust : PreviewKind::Smoke) << i;
        EXPECT_FLOAT_EQ(points.r[i], isDust ? 0.6f : 0.9f);
        EXPECT_FLOAT_EQ(points.g[i], 0.5f);
        EXPECT_FLOAT_EQ(points.radius[i], isDust ? 0.005f : 0.02f);
        EXPECT_NEAR(points.y[i], 1.0f, 1e-4);
        EXPECT_NEAR(points.z[i], 2.0f, 1e-4);
        (isDust ? dustSeen : smokeSeen)++;
    }
    EXPECT_EQ(smokeSeen, 40);
    EXPECT_EQ(dustSeen, 25);
    std::vector<float> xs(points.x);
    std::sort(xs.begin(), xs.end());
    EXPECT_NEAR(xs.front(), 0.0f, 1e-4);
    EXPECT_NEAR(xs.back(), 10.0f + 0.1f * 24, 1e-4);
}

// A frame as main's leaves will write it: a "leaves" group and an `orient` quaternion.
TEST(FramePoints, LeavesGetTheNormalTheirOrientationTurnsZInto)
{
    openvdb::initialize();
    namespace vdbp = openvdb::points;
    const std::vector<openvdb::Vec3f> positions{{0, 0, 1}, {1, 0, 1}};
    const vdbp::PointAttributeVector<openvdb::Vec3f> wrapper(positions);
    const auto transform = openvdb::math::Transform::createLinearTransform(0.5);
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(wrapper, *transform);
    auto grid = vdbp::createPointDataGrid<vdbp::NullCodec, vdbp::PointDataGrid>(*index, wrapper, *transform);
    grid->setName("points");
    // 90° about x turns z into −y; the identity leaves it z.
    const float h = std::sqrt(0.5f);
    using Quat = openvdb::math::Quat<float>;
    const std::vector<Quat> orient{Quat(h, 0, 0, h), Quat(0, 0, 0, 1)};  // (x, y, z, w)
    vdbp::appendAttribute<Quat>(grid->tree(), "orient");
    vdbp::populateAttribute(grid->tree(), index->tree(), "orient", vdbp::PointAttributeVector<Quat>(orient));
    vdbp::appendGroup(grid->tree(), "leaves");
    vdbp::setGroup(grid->tree(), index->tree(), std::vector<short>{1, 1}, "leaves");
    const fs::path path = scratch("leaves.vdb");
    openvdb::io::File(path.string()).write({grid});
    const PreviewPoints points = readFramePoints(path);
    fs::remove(path);

    ASSERT_EQ(points.size(), 2u);
    ASSERT_TRUE(points.hasNormals());
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(points.kind[i], PreviewKind::Leaves);
        EXPECT_FLOAT_EQ(points.radius[i], kDefaultPreviewRadius) << "no pscale: the default";
        EXPECT_FLOAT_EQ(points.r[i], kDefaultPreviewColour) << "no Cd: the default";
        const bool turned = points.x[i] < 0.5f;
        EXPECT_NEAR(points.nx[i], 0.0f, 1e-6);
        EXPECT_NEAR(points.ny[i], turned ? -1.0f : 0.0f, 1e-6) << i;
        EXPECT_NEAR(points.nz[i], turned ? 0.0f : 1.0f, 1e-6) << i;
    }
}

// A y-up frame (as `[cache] up_axis = "y"` writes it) is read back into the engine's z-up world:
// the same positions and disc normals as the z-up frame of the same particles.
TEST(FramePoints, AYUpFrameReadsBackIntoZUp)
{
    ParticleSet leaves(false, /*tracksRotation=*/true);
    leaves.resize(30);
    for (std::size_t i = 0; i < leaves.size(); ++i) {
        const float t = static_cast<float>(i);
        leaves.px[i] = 0.1f * t, leaves.py[i] = 0.3f * std::sin(t), leaves.pz[i] = 2.0f + 0.05f * t;
        leaves.cr[i] = leaves.cg[i] = leaves.cb[i] = 0.5f;
        leaves.pscale[i] = 0.04f;
        leaves.id[i] = static_cast<std::int64_t>(i);
        const Quatf q = uniformOrientation(0.031 * t, 0.017 * t, 0.5 + 0.013 * t);
        leaves.qw[i] = q.w, leaves.qx[i] = q.x, leaves.qy[i] = q.y, leaves.qz[i] = q.z;
    }
    const ParticleSet smoke = particles(20, 10.0f, 0.9f, 0.02f);
    const FrameGroups groups{{"leaves", "smoke"}, {}};
    const fs::path zPath = scratch("z_up.vdb"), yPath = scratch("y_up.vdb");
    const CacheOptions zUp{.voxelSize = 0.25};
    CacheOptions yUp = zUp;
    yUp.upAxis = UpAxis::Y;
    writeFrame(zPath, {&leaves, &smoke}, FrameMetadata{}, zUp, &groups);
    writeFrame(yPath, {&leaves, &smoke}, FrameMetadata{}, yUp, &groups);
    const PreviewPoints z = readFramePoints(zPath), y = readFramePoints(yPath);
    fs::remove(zPath), fs::remove(yPath);

    ASSERT_EQ(y.size(), 50u);
    ASSERT_EQ(z.size(), y.size());
    ASSERT_TRUE(y.hasNormals());
    // Both frames keep x (the turn is about x) and every point has its own x: match by it.
    auto byX = [](const PreviewPoints& p) {
        std::vector<std::size_t> order(p.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.x[a] < p.x[b]; });
        return order;
    };
    const std::vector<std::size_t> zi = byX(z), yi = byX(y);
    const float tolerance = 0.25f / 65535.0f + 1e-6f;  // each file's 16-bit step and float rounding
    for (std::size_t k = 0; k < zi.size(); ++k) {
        const std::size_t a = zi[k], b = yi[k];
        EXPECT_NEAR(y.x[b], z.x[a], tolerance) << k;
        EXPECT_NEAR(y.y[b], z.y[a], tolerance) << k;
        EXPECT_NEAR(y.z[b], z.z[a], tolerance) << k;
        EXPECT_EQ(y.kind[b], z.kind[a]) << k;
        EXPECT_EQ(y.radius[b], z.radius[a]) << k;
        EXPECT_NEAR(y.nx[b], z.nx[a], 1e-6f) << k;
        EXPECT_NEAR(y.ny[b], z.ny[a], 1e-6f) << k;
        EXPECT_NEAR(y.nz[b], z.nz[a], 1e-6f) << k;
    }
    // And z-up is the engine's own frame: the leaves sit where the simulation put them.
    for (std::size_t k = 0; k < leaves.size(); ++k) {
        const std::size_t b = yi[k];  // leaves have the 30 smallest x
        ASSERT_EQ(y.kind[b], PreviewKind::Leaves);
        EXPECT_NEAR(y.y[b], leaves.py[k], tolerance) << k;
        EXPECT_NEAR(y.z[b], leaves.pz[k], tolerance) << k;
        const Vec3f n = bodyNormal(Quatf{leaves.qw[k], leaves.qx[k], leaves.qy[k], leaves.qz[k]});
        EXPECT_NEAR(y.nx[b], n.x, 1e-6f) << k;
        EXPECT_NEAR(y.ny[b], n.y, 1e-6f) << k;
        EXPECT_NEAR(y.nz[b], n.z, 1e-6f) << k;
    }
}

TEST(FramePoints, AnUnknownUpAxisIsAnInputError)
{
    openvdb::initialize();
    namespace vdbp = openvdb::points;
    const std::vector<openvdb::Vec3f> positions{{0, 0, 1}};
    const vdbp::PointAttributeVector<openvdb::Vec3f> wrapper(positions);
    const auto transform = openvdb::math::Transform::createLinearTransform(0.5);
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(wrapper, *transform);
    auto grid = vdbp::createPointDataGrid<vdbp::NullCodec, vdbp::PointDataGrid>(*index, wrapper, *transform);
    grid->setName("points");
    openvdb::MetaMap meta;
    meta.insertMeta("up_axis", openvdb::StringMetadata("x"));
    const fs::path path = scratch("x_up.vdb");
    openvdb::io::File(path.string()).write({grid}, meta);
    try {
        readFramePoints(path);
        ADD_FAILURE() << "an x-up frame must be refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("up_axis metadata \"x\""), std::string::npos) << e.what();
    }
    fs::remove(path);
}

TEST(FramePoints, MissingCorruptAndPointlessFilesAreInputErrors)
{
    EXPECT_THROW(readFramePoints(scratch("nothing.vdb")), InputError);
    const fs::path junk = scratch("junk.vdb");
    std::ofstream(junk) << "not a vdb file";
    EXPECT_THROW(readFramePoints(junk), InputError);
    fs::remove(junk);

    openvdb::initialize();
    auto density = openvdb::FloatGrid::create();
    density->setName("density");
    const fs::path fog = scratch("fog.vdb");
    openvdb::io::File(fog.string()).write({density});
    try {
        readFramePoints(fog);
        ADD_FAILURE() << "a file without a points grid must be refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no grid named \"points\""), std::string::npos) << e.what();
    }
    fs::remove(fog);
}

}  // namespace
}  // namespace windfx
