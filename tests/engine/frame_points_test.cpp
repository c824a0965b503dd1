#include "engine/frame_points.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointGroup.h>
#include <openvdb/tools/PointIndexGrid.h>
#include <algorithm>
#include <fstream>

#include "core/errors.h"
#include "engine/vdb_cache.h"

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
        set.emitter[i] = 0;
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
    initializeOpenVdb();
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

TEST(FramePoints, MissingCorruptAndPointlessFilesAreInputErrors)
{
    EXPECT_THROW(readFramePoints(scratch("nothing.vdb")), InputError);
    const fs::path junk = scratch("junk.vdb");
    std::ofstream(junk) << "not a vdb file";
    EXPECT_THROW(readFramePoints(junk), InputError);
    fs::remove(junk);

    initializeOpenVdb();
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
