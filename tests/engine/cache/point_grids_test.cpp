// The streamed point grid against the one OpenVDB's converters build: OpenVDB must read the same
// grid back from both files (the same leaves, voxel offsets, descriptors, arrays bit for bit,
// uniform where the converter's are, and the same metadata), for every codec, with groups,
// turning sets, y-up, leaves of one point, uniform values, points OpenVDB drops, attributes of
// many pages and leaves larger than a page. The streamed file's pages are its own (compressed on
// every thread, shuffled by each attribute's element size), so its bytes differ from the
// converter's; both must pass the file check every reader of a cache runs first.
#include "engine/cache/point_grids.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "core/parallel.h"
#include "core/vdb_file_check.h"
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

    // Writes the frame both ways, checks both files, and returns how the grids OpenVDB reads
    // back from them differ ("" when they do not) and the streamed file's size.
    std::pair<std::string, std::uintmax_t> writeBothWays(const std::vector<const ParticleSet*>& sets,
                                                         const CacheOptions& options, const FrameGroups* groups)
    {
        const FrameNumbering parts = numberingOf(sets);
        const auto transform = openvdb::math::Transform::createLinearTransform(options.voxelSize);
        const FrameMetadata metadata{3, 0.125, 24.0, 5, "test", "smoke:4", {}};
        const fs::path streamed = mDir / "streamed.vdb", converted = mDir / "converted.vdb";
        const auto headers = std::make_shared<FramePages>();
        writeVdbFileAtomically(streamed, {streamedPointGrid(parts, options, groups, *transform, {}, headers)},
                               frameFileMetadata(metadata, options.upAxis),
                               [&](std::ostream& os) { headers->fill(os); });
        writeVdbFileAtomically(converted, {convertedPointGrid(parts, options, groups, *transform, {})},
                               frameFileMetadata(metadata, options.upAxis));
        for (const fs::path& p : {streamed, converted}) {
            const auto problem = vdbFileProblem(p, {"points"});
            EXPECT_FALSE(problem) << p << ": " << problem.value_or("");
        }
        return {differences(streamed, converted), fs::file_size(streamed)};
    }

    static openvdb::points::PointDataGrid::Ptr readPoints(const fs::path& path, openvdb::MetaMap::Ptr& fileMetadata)
    {
        openvdb::io::File file(path.string());
        file.open(false);
        fileMetadata = file.getMetadata();
        const auto grids = file.getGrids();
        file.close();
        if (grids->size() != 1) return nullptr;
        return openvdb::gridPtrCast<openvdb::points::PointDataGrid>((*grids)[0]);
    }

    static std::string metadataText(const openvdb::MetaMap& meta)
    {
        std::string text;
        for (auto it = meta.beginMeta(); it != meta.endMeta(); ++it)
            text += it->first + "=" + it->second->typeName() + ":" + it->second->str() + ";";
        return text;
    }

    // Everything a reader of the file gets, compared: "" when all is the same.
    static std::string differences(const fs::path& aPath, const fs::path& bPath)
    {
        openvdb::MetaMap::Ptr aMeta, bMeta;
        const auto a = readPoints(aPath, aMeta), b = readPoints(bPath, bMeta);
        if (!a || !b) return "a file without exactly one grid";
        if (metadataText(*aMeta) != metadataText(*bMeta)) return "file metadata";
        if (a->getName() != b->getName()) return "grid names";
        if (metadataText(*a) != metadataText(*b))
            return "grid metadata " + metadataText(*a) + " vs " + metadataText(*b);
        if (a->transform() != b->transform()) return "transforms";
        if (a->tree().leafCount() != b->tree().leafCount()) return "leaf counts";
        auto bLeaf = b->tree().cbeginLeaf();
        std::size_t l = 0;
        for (auto aLeaf = a->tree().cbeginLeaf(); aLeaf; ++aLeaf, ++bLeaf, ++l) {
            const std::string leaf = "leaf " + std::to_string(l) + ": ";
            if (aLeaf->origin() != bLeaf->origin()) return leaf + "origins";
            if (aLeaf->getValueMask() != bLeaf->getValueMask()) return leaf + "value masks";
            for (openvdb::Index v = 0; v < aLeaf->SIZE; ++v)
                if (aLeaf->getValue(v) != bLeaf->getValue(v)) return leaf + "voxel offsets";
            const auto& aSet = aLeaf->attributeSet();
            const auto& bSet = bLeaf->attributeSet();
            if (aSet.descriptor() != bSet.descriptor()) return leaf + "descriptors";
            for (std::size_t k = 0; k < aSet.size(); ++k) {
                const auto& x = *aSet.getConst(k);
                const auto& y = *bSet.getConst(k);
                const std::string array = leaf + "attribute " + std::to_string(k) + ": ";
                if (x.type() != y.type() || x.flags() != y.flags()) return array + "types or flags";
                if (x.isUniform() != y.isUniform()) return array + "uniform in one file only";
                if (!(x == y)) return array + "values";
            }
        }
        return "";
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
        set.id[i] = particleId(static_cast<std::uint32_t>(stream + i % 2), i);  // two emitters a set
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
        const auto [difference, bytes] = writeBothWays({&leaves, &smoke}, o, &groups);
        EXPECT_GT(bytes, 9000u * 20);
        EXPECT_EQ(difference, "") << "position codec " << int(o.positionCodec) << ", colours " << int(o.colorCodec);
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
        EXPECT_EQ(writeBothWays({&dust, &smoke}, o, &groups).first, "") << "vector codec " << int(o.velocityCodec);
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
        EXPECT_EQ(writeBothWays({&smoke}, o, groups).first, "") << (groups ? "12 groups" : "no groups");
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
    EXPECT_EQ(writeBothWays({&clumps, &lone}, o, &groups).first, "");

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
    EXPECT_EQ(writeBothWays({&none}, o, &groups).first, "");
}

// A frame of many pages per attribute (more than a batch compressed ahead), with one leaf larger
// than a page (a page of its own) among small ones, on every position codec.
TEST_F(PointGrids, StreamedFilesMatchOverManyPagesAndALeafLargerThanAPage)
{
    ParticleSet spread = someParticles(400000, /*turns=*/true, 6);
    ParticleSet packed = someParticles(120000, false, 7);
    for (std::size_t i = 0; i < packed.size(); ++i) {  // all in one leaf of 0.8 m
        packed.px[i] = 0.05f + 0.7f * float(i % 97) / 97.0f, packed.py[i] = 0.05f + 0.7f * float(i % 89) / 89.0f;
        packed.pz[i] = 0.05f + 0.7f * float(i % 83) / 83.0f;
    }
    const FrameGroups groups{{"leaves", "smoke"}, {"e0", "e1", "e2", "e3", "e4", "e5", "e6", "e7", "e8"}};
    for (const CacheOptions& o :
         {options(PositionCodec::Fixed16, VectorCodec::Float, ColorCodec::Float, ScalarCodec::Float),
          options(PositionCodec::Float, VectorCodec::Half, ColorCodec::Unit8, ScalarCodec::Half, UpAxis::Y)}) {
        const auto [difference, bytes] = writeBothWays({&spread, &packed}, o, &groups);
        EXPECT_EQ(difference, "") << "position codec " << int(o.positionCodec);
        EXPECT_GT(bytes, 520000u * 20);
    }
}

// The layout's order is OpenVDB's: leaves by origin, voxels in x-major order, points of a voxel by
// index; each leaf's voxel ends are its points' counts summed.
TEST(PointLayout, OrdersPointsByLeafThenVoxelThenIndex)
{
    const std::vector<openvdb::Coord> voxels = {{9, 0, 0}, {0, 0, 1}, {8, 1, 0}, {0, 0, 1}, {-1, 0, 0},
                                                {0, 1, 0}, {0, 0, 0}, {9, 0, 0}, {1, 0, 0}};
    const PointLayout layout = layoutPoints(
        voxels.size() + 1, [&](std::size_t begin, std::size_t end, openvdb::Coord* out, std::uint8_t* kept) {
            for (std::size_t i = begin; i < end; ++i) {
                kept[i - begin] = i < voxels.size();  // the last is dropped
                if (kept[i - begin]) out[i - begin] = voxels[i];
            }
        });
    ASSERT_EQ(layout.leaves.size(), 3u);
    EXPECT_EQ(layout.leaves[0].origin, openvdb::Coord(-8, 0, 0));
    EXPECT_EQ(layout.leaves[1].origin, openvdb::Coord(0, 0, 0));
    EXPECT_EQ(layout.leaves[2].origin, openvdb::Coord(8, 0, 0));
    // Leaf (0,0,0): voxel 0 = (0,0,0) point 6; voxel 1 = (0,0,1) points 1 and 3; voxel 8 = (0,1,0)
    // point 5; voxel 64 = (1,0,0) point 8. Leaf (8,0,0): voxel 8 = (8,1,0) point 2, voxel 64 =
    // (9,0,0) points 0 and 7.
    EXPECT_EQ(layout.order, (Column<std::uint32_t>{4, 6, 1, 3, 5, 8, 2, 0, 7}));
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

// Many chunks of points, some dropped, over leaves of many sizes: the parallel sort gives the
// order of a plain stable sort by (leaf, voxel), with groups of one chunk and of several (few
// group counts allowed), whatever the threads.
TEST(PointLayout, MatchesAStableSortOverManyChunksAndGroups)
{
    const std::size_t n = 700000;
    std::vector<openvdb::Coord> voxels(n);
    std::vector<std::uint8_t> kept(n);
    for (std::size_t i = 0; i < n; ++i) {
        CounterRng rng(/*seed=*/31, 0, i);
        const int spread = rng.uniform() < 0.3 ? 120 : 24;  // a dense core and a sparse halo
        voxels[i] = openvdb::Coord(int(rng.uniform(-spread, spread)), int(rng.uniform(-spread, spread)),
                                   int(rng.uniform(0, spread)));
        kept[i] = rng.uniform() > 0.01;
    }
    // Leaves over a small box are numbered from a dense table, over a wide one through hashing.
    for (const bool wide : {false, true}) {
        if (wide) {
            voxels[5] = openvdb::Coord(200000000, -3, 7), voxels[n - 2] = openvdb::Coord(-5, -300000000, 1);
            kept[5] = kept[n - 2] = 1;
        }
        auto voxelsOf = [&](std::size_t begin, std::size_t end, openvdb::Coord* out, std::uint8_t* keep) {
            for (std::size_t i = begin; i < end; ++i) out[i - begin] = voxels[i], keep[i - begin] = kept[i];
        };
        auto key = [&](std::uint32_t i) {
            const openvdb::Coord& c = voxels[i];
            return std::make_pair(c & ~7, ((c.x() & 7) << 6) | ((c.y() & 7) << 3) | (c.z() & 7));
        };
        std::vector<std::uint32_t> expected;
        for (std::uint32_t i = 0; i < n; ++i)
            if (kept[i]) expected.push_back(i);
        std::stable_sort(expected.begin(), expected.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });

        const std::size_t leaves = layoutPoints(n, voxelsOf).leaves.size();
        ASSERT_GT(leaves, 5000u);
        // One chunk per group (11 groups), three per group (4 groups), all in one group.
        for (std::size_t groupCounts : {std::size_t(1) << 22, 4 * leaves, std::size_t(1000)}) {
            const PointLayout layout = layoutPoints(n, voxelsOf, nullptr, groupCounts);
            ASSERT_EQ(layout.order.size(), expected.size());
            EXPECT_TRUE(std::equal(layout.order.begin(), layout.order.end(), expected.begin(), expected.end()))
                << "group counts " << groupCounts << (wide ? ", wide" : "");
            for (std::size_t l = 0; l < layout.leaves.size(); ++l) {
                const PointLayout::Leaf& leaf = layout.leaves[l];
                ASSERT_LT(leaf.begin, leaf.end);
                for (std::uint32_t j = leaf.begin; j < leaf.end; ++j)
                    ASSERT_EQ(key(layout.order[j]).first, leaf.origin);
                const std::uint32_t* ends = layout.voxelEnds.data() + l * PointLayout::kVoxelsPerLeaf;
                ASSERT_EQ(ends[511], leaf.end - leaf.begin);
                for (std::uint32_t j = leaf.begin; j < leaf.end; ++j) {
                    const int v = key(layout.order[j]).second;
                    ASSERT_LT(j - leaf.begin, ends[v]);
                    ASSERT_GE(j - leaf.begin, v == 0 ? 0u : ends[v - 1]);
                }
            }
            SerialScope serial;
            const PointLayout one = layoutPoints(n, voxelsOf, nullptr, groupCounts);
            EXPECT_TRUE(one.order == layout.order && one.voxelEnds == layout.voxelEnds) << "serial differs";
        }
        // The kept voxels' box given by the caller: the same layout without the pass that finds it;
        // a box that misses a point is refused, never indexed past.
        openvdb::CoordBBox box;
        for (std::size_t i = 0; i < n; ++i)
            if (kept[i]) box.expand(voxels[i]);
        const PointLayout boxed = layoutPoints(n, voxelsOf, &box);
        EXPECT_TRUE(std::equal(boxed.order.begin(), boxed.order.end(), expected.begin(), expected.end()))
            << (wide ? "wide" : "dense");
        openvdb::CoordBBox smaller = box;
        smaller.min().z() += 8;  // one leaf row short
        if (!wide) {
            EXPECT_THROW(layoutPoints(n, voxelsOf, &smaller), std::logic_error);
        }
    }
}

}  // namespace
}  // namespace windfx
