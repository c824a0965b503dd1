// The streamed point grid against the one OpenVDB's converters build: the files must be the same
// bytes (but for the random UUID every OpenVDB file carries), for every codec, with groups,
// turning sets, y-up, leaves of one point, uniform values and points OpenVDB drops.
#include "engine/cache/point_grids.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "emitters/counter_rng.h"
#include "engine/cache/point_layout.h"
#include "engine/cache/vdb_file.h"
#include "engine/sim/particles/orientation.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

class PointGrids : public ::testing::Test {
protected:
    void SetUp() override
    {
        initializeOpenVdb();
        mDir = fs::temp_directory_path() / ("windfx_point_grids_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    // Writes the frame both ways and returns the two files' bytes, the UUID's 36 characters
    // (after the 21-byte header start: magic, file and library versions, grid-offsets flag)
    // blanked once checked to be one.
    std::pair<std::string, std::string> writeBothWays(const std::vector<const ParticleSet*>& sets,
                                                      const CacheOptions& options, const FrameGroups* groups)
    {
        const FrameNumbering parts = numberingOf(sets);
        const auto transform = openvdb::math::Transform::createLinearTransform(options.voxelSize);
        const FrameMetadata metadata{3, 0.125, 24.0, 5, "test", "smoke:4", {}};
        const fs::path streamed = mDir / "streamed.vdb", converted = mDir / "converted.vdb";
        writeVdbFileAtomically(streamed, {streamedPointGrid(parts, options, groups, *transform, {})},
                               frameFileMetadata(metadata, options.upAxis));
        writeVdbFileAtomically(converted, {convertedPointGrid(parts, options, groups, *transform, {})},
                               frameFileMetadata(metadata, options.upAxis));
        return {withoutUuid(streamed), withoutUuid(converted)};
    }

    static std::string withoutUuid(const fs::path& path)
    {
        std::ifstream in(path, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        constexpr std::size_t kAt = 21, kLength = 36;
        EXPECT_GT(bytes.size(), kAt + kLength);
        if (bytes.size() <= kAt + kLength) return bytes;
        for (std::size_t dash : {8u, 13u, 18u, 23u})
            EXPECT_EQ(bytes[kAt + dash], '-') << path << ": no UUID where expected";
        bytes.replace(kAt, kLength, kLength, '?');
        return bytes;
    }

    fs::path mDir;
};

// Points over a 20 m box (or, when `clustered`, in a few tight clumps with the same life, so many
// leaves hold one point or values that are all one), velocities and spins of both signs and many
// magnitudes, colours over [0, 1.2] (so unit codecs clamp), and orientations when the set turns.
ParticleSet someParticles(std::size_t n, bool turns, std::uint32_t stream, bool clustered = false)
{
    ParticleSet set(false, turns);
    set.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        CounterRng rng(/*seed=*/23, stream, i);
        const double spread = clustered ? 0.01 : 10.0;
        const double cx = clustered ? 3.0 * double(i % 7) : 0.0;
        set.px[i] = float(cx + rng.uniform(-spread, spread)), set.py[i] = float(rng.uniform(-spread, spread));
        set.pz[i] = float(rng.uniform(0.0, spread));
        auto signedMagnitude = [&] {
            const double m = std::pow(10.0, rng.uniform(-7.0, 2.0));
            return float(rng.uniform() < 0.5 ? -m : m);
        };
        set.vx[i] = signedMagnitude(), set.vy[i] = signedMagnitude(), set.vz[i] = signedMagnitude();
        set.cr[i] = float(rng.uniform(0.0, 1.2)), set.cg[i] = float(rng.uniform()), set.cb[i] = float(rng.uniform());
        set.life[i] = clustered ? 4.0f : float(rng.uniform(1.0, 8.0));
        set.age[i] = float(rng.uniform(0.0, set.life[i]));
        set.pscale[i] = float(rng.uniform(0.002, 0.1));
        set.id[i] = std::int64_t(stream) << 40 | std::int64_t(i);
        set.emitter[i] = static_cast<std::uint16_t>(stream + i % 2);
        if (turns) {
            const Quatf q = uniformOrientation(rng.uniform(), rng.uniform(), rng.uniform());
            set.qw[i] = q.w, set.qx[i] = q.x, set.qy[i] = q.y, set.qz[i] = q.z;
            set.wx[i] = signedMagnitude(), set.wy[i] = signedMagnitude(), set.wz[i] = signedMagnitude();
        }
    }
    return set;
}

CacheOptions options(PositionCodec p, VectorCodec v, ColorCodec c, ScalarCodec s, UpAxis up = UpAxis::Z)
{
    return CacheOptions{
        .voxelSize = 0.1, .upAxis = up, .positionCodec = p, .velocityCodec = v, .colorCodec = c, .scalarCodec = s};
}

TEST_F(PointGrids, StreamedFilesAreOpenVdbsOwnForEveryCodec)
{
    const ParticleSet leaves = someParticles(5000, /*turns=*/true, 1), smoke = someParticles(4000, false, 3);
    const FrameGroups groups{{"leaves", "smoke"}, {"e0", "e1", "e2", "e3", "e4"}};
    for (const CacheOptions& o :
         {options(PositionCodec::Fixed16, VectorCodec::Float, ColorCodec::Float, ScalarCodec::Float),
          options(PositionCodec::Fixed8, VectorCodec::Half, ColorCodec::Half, ScalarCodec::Half),
          options(PositionCodec::Float, VectorCodec::Float, ColorCodec::Unit8, ScalarCodec::Half, UpAxis::Y),
          options(PositionCodec::Fixed16, VectorCodec::Half, ColorCodec::Unit16, ScalarCodec::Float)}) {
        const auto [streamed, converted] = writeBothWays({&leaves, &smoke}, o, &groups);
        EXPECT_GT(streamed.size(), 9000u * 20);
        EXPECT_TRUE(streamed == converted)
            << "position codec " << int(o.positionCodec) << ", colours " << int(o.colorCodec) << ": " << streamed.size()
            << " vs " << converted.size() << " bytes";
    }
}

// The hit attributes: a set that keeps hits (half of them hitters) beside one that does not,
// whose points get hittime −1 and zeros; every vector codec and both up axes.
TEST_F(PointGrids, StreamedFilesMatchWithHitAttributes)
{
    ParticleSet dust = someParticles(3000, false, 4), smoke = someParticles(2000, false, 5);
    dust.setTracksHits(true);
    for (std::size_t i = 0; i < dust.size(); i += 2) {
        CounterRng rng(/*seed=*/29, 4, i);
        dust.hitpx[i] = float(rng.uniform(-10.0, 10.0)), dust.hitpy[i] = float(rng.uniform(-10.0, 10.0));
        dust.hitpz[i] = float(rng.uniform(0.0, 10.0));
        const Quatf q = uniformOrientation(rng.uniform(), rng.uniform(), rng.uniform());
        dust.hitnx[i] = q.x, dust.hitny[i] = q.y, dust.hitnz[i] = q.z;
        dust.hitvx[i] = float(rng.uniform(-8.0, 8.0)), dust.hitvy[i] = 0.0f, dust.hitvz[i] = float(rng.uniform());
        dust.hittime[i] = float(rng.uniform(0.0, 4.0));
    }
    const FrameGroups groups{{"dust", "smoke"}, {"e0", "e1", "e2", "e3", "e4", "e5"}};
    for (const CacheOptions& o :
         {options(PositionCodec::Fixed16, VectorCodec::Float, ColorCodec::Float, ScalarCodec::Float),
          options(PositionCodec::Fixed8, VectorCodec::Half, ColorCodec::Half, ScalarCodec::Half, UpAxis::Y)}) {
        const auto [streamed, converted] = writeBothWays({&dust, &smoke}, o, &groups);
        EXPECT_TRUE(streamed == converted) << "vector codec " << int(o.velocityCodec);
    }
}

// More than eight groups take a second group array; no groups, none.
TEST_F(PointGrids, StreamedFilesMatchWithManyGroupsAndWithNone)
{
    const ParticleSet smoke = someParticles(3000, false, 2);
    FrameGroups many{{"smoke"}, {}};
    for (int e = 0; e < 11; ++e) many.emitterNames.push_back("emitter" + std::to_string(e));
    const CacheOptions o = options(PositionCodec::Fixed16, VectorCodec::Float, ColorCodec::Float, ScalarCodec::Float);
    for (const FrameGroups* groups :
         {static_cast<const FrameGroups*>(&many), static_cast<const FrameGroups*>(nullptr)}) {
        const auto [streamed, converted] = writeBothWays({&smoke}, o, groups);
        EXPECT_TRUE(streamed == converted) << (groups ? "12 groups" : "no groups");
    }
}

// Clumps a few millimetres wide: leaves of one point and arrays whose values are all one, which
// OpenVDB stores as a single value; a point at NaN and one at infinity, which it leaves out.
TEST_F(PointGrids, StreamedFilesMatchOnUniformLeavesAndDroppedPoints)
{
    ParticleSet clumps = someParticles(40, false, 4, /*clustered=*/true);
    ParticleSet lone = someParticles(3, false, 5);
    lone.px[1] = std::numeric_limits<float>::quiet_NaN();
    lone.pz[2] = std::numeric_limits<float>::infinity();
    const FrameGroups groups{{"clumps", "lone"}, {"e4", "e5", "e6"}};
    const CacheOptions o = options(PositionCodec::Fixed16, VectorCodec::Float, ColorCodec::Unit8, ScalarCodec::Float);
    const auto [streamed, converted] = writeBothWays({&clumps, &lone}, o, &groups);
    EXPECT_TRUE(streamed == converted) << streamed.size() << " vs " << converted.size() << " bytes";

    openvdb::io::File file((mDir / "streamed.vdb").string());
    file.open(false);
    const auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
    file.close();
    std::size_t points = 0, uniformLife = 0, leaves = 0;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf, ++leaves) {
        points += leaf->pointCount();
        uniformLife += leaf->constAttributeArray("life").isUniform();
    }
    EXPECT_EQ(points, 41u) << "the NaN and infinite points are left out";
    EXPECT_EQ(uniformLife, leaves) << "every clump has one life";
}

TEST_F(PointGrids, StreamedFilesMatchOnAnEmptyFrame)
{
    const ParticleSet none;
    const FrameGroups groups{{"smoke"}, {"e0"}};
    const CacheOptions o = options(PositionCodec::Fixed16, VectorCodec::Float, ColorCodec::Float, ScalarCodec::Float);
    const auto [streamed, converted] = writeBothWays({&none}, o, &groups);
    EXPECT_TRUE(streamed == converted);
}

// The layout's order is OpenVDB's: leaves by origin, voxels in x-major order, points of a voxel by
// index; each leaf's voxel ends are its points' counts summed.
TEST(PointLayout, OrdersPointsByLeafThenVoxelThenIndex)
{
    const std::vector<openvdb::Coord> voxels = {{9, 0, 0}, {0, 0, 1}, {8, 1, 0}, {0, 0, 1}, {-1, 0, 0},
                                                {0, 1, 0}, {0, 0, 0}, {9, 0, 0}, {1, 0, 0}};
    const PointLayout layout = layoutPoints(voxels.size() + 1, [&](std::size_t i, openvdb::Coord& ijk) {
        if (i == voxels.size()) return false;  // dropped
        ijk = voxels[i];
        return true;
    });
    ASSERT_EQ(layout.leaves.size(), 3u);
    EXPECT_EQ(layout.leaves[0].origin, openvdb::Coord(-8, 0, 0));
    EXPECT_EQ(layout.leaves[1].origin, openvdb::Coord(0, 0, 0));
    EXPECT_EQ(layout.leaves[2].origin, openvdb::Coord(8, 0, 0));
    // Leaf (0,0,0): voxel 0 = (0,0,0) point 6; voxel 1 = (0,0,1) points 1 and 3; voxel 8 = (0,1,0)
    // point 5; voxel 64 = (1,0,0) point 8. Leaf (8,0,0): voxel 8 = (8,1,0) point 2, voxel 64 =
    // (9,0,0) points 0 and 7.
    EXPECT_EQ(layout.order, (std::vector<std::uint32_t>{4, 6, 1, 3, 5, 8, 2, 0, 7}));
    EXPECT_EQ(layout.leaves[1].begin, 1u);
    EXPECT_EQ(layout.leaves[1].end, 6u);
    const std::uint32_t* ends = layout.voxelEnds.data() + PointLayout::kVoxelsPerLeaf;
    EXPECT_EQ(ends[0], 1u);
    EXPECT_EQ(ends[1], 3u);
    EXPECT_EQ(ends[7], 3u);
    EXPECT_EQ(ends[8], 4u);
    EXPECT_EQ(ends[64], 5u);
    EXPECT_EQ(ends[511], 5u);
}

}  // namespace
}  // namespace windfx
