// The pre-read check accepts every file OpenVDB 10 writes for the grid types windfx reads — value
// grids of every compression, half floats, streams, empty and instanced grids, point grids with
// every kind of attribute — and refuses cut-off files and files with damaged structure. The files
// are written here by OpenVDB's own API. (The mutation sweep of real frames through the commands,
// timed and measured, is tests/cli/damaged_files_test.cpp.)
#include "core/vdb_file_check.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/PointAttribute.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointGroup.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "core/errors.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;
namespace vdbp = openvdb::points;

class VdbFileCheck : public ::testing::Test {
protected:
    void SetUp() override
    {
        openvdb::initialize();
        mDir = fs::temp_directory_path() / ("windfx_vdb_check_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    fs::path write(const std::string& name, const openvdb::GridPtrVec& grids, std::uint32_t compression)
    {
        const fs::path path = mDir / name;
        openvdb::io::File file(path.string());
        file.setCompression(compression);
        file.write(grids);
        file.close();
        return path;
    }
    fs::path mDir;
};

openvdb::GridPtrVec valueGrids()
{
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.5f, 0, 0), 0.05f);
    sphere->setName("surface");
    auto fog = openvdb::FloatGrid::create(0.0f);
    fog->setName("density");
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    fog->tree().addTile(2, openvdb::Coord(0, 0, 0), 0.5f, true);  // an active tile in a node
    for (int i = 0; i < 3000; ++i) fog->tree().setValue(openvdb::Coord(i % 41, 300 + i / 41, i % 13), float(i % 17));
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    for (int i = 0; i < 2000; ++i)
        vel->tree().setValue(openvdb::Coord(-i % 29, i / 29, 7), openvdb::Vec3s(float(i), 1.0f, -2.0f));
    auto empty = openvdb::DoubleGrid::create();
    empty->setName("empty");
    auto ints = openvdb::Int32Grid::create(7);
    ints->setName("ints");
    ints->tree().setValue(openvdb::Coord(5000, -9000, 3), 4);
    return {sphere, fog, vel, empty, ints};
}

vdbp::PointDataGrid::Ptr pointGrid(std::size_t n, bool allKinds)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-4.0f, 4.0f);
    std::vector<openvdb::Vec3f> positions(n);
    for (auto& p : positions) p = openvdb::Vec3f(u(rng), u(rng), u(rng));
    const vdbp::PointAttributeVector<openvdb::Vec3f> wrapper(positions);
    const auto transform = openvdb::math::Transform::createLinearTransform(0.5);
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(wrapper, *transform);
    auto grid =
        vdbp::createPointDataGrid<vdbp::FixedPointCodec<false>, vdbp::PointDataGrid>(*index, wrapper, *transform);
    grid->setName("points");
    auto& tree = grid->tree();
    std::vector<float> floats(n);
    std::vector<std::int64_t> ids(n);
    std::vector<openvdb::Vec3f> vectors(n);
    for (std::size_t i = 0; i < n; ++i) floats[i] = u(rng), ids[i] = std::int64_t(i), vectors[i] = {u(rng), 0, 1};
    vdbp::appendAttribute<float>(tree, "age");
    vdbp::populateAttribute(tree, index->tree(), "age", vdbp::PointAttributeVector<float>(floats));
    vdbp::appendAttribute<std::int64_t>(tree, "id");
    vdbp::populateAttribute(tree, index->tree(), "id", vdbp::PointAttributeVector<std::int64_t>(ids));
    vdbp::appendAttribute<openvdb::Vec3f>(tree, "v");
    vdbp::populateAttribute(tree, index->tree(), "v", vdbp::PointAttributeVector<openvdb::Vec3f>(vectors));
    if (allKinds) {
        vdbp::appendAttribute<float, vdbp::TruncateCodec>(tree, "pscale");
        vdbp::populateAttribute(tree, index->tree(), "pscale", vdbp::PointAttributeVector<float>(floats));
        vdbp::appendAttribute<openvdb::math::Quat<float>>(tree, "orient");  // uniform: never populated
        vdbp::appendAttribute<openvdb::Vec3f, vdbp::FixedPointCodec<false, vdbp::UnitRange>>(tree, "Cd",
                                                                                             openvdb::Vec3f(0.5f));
        vdbp::appendGroup(tree, "smoke");
        vdbp::appendGroup(tree, "chimney");
        std::vector<short> in(n);
        for (std::size_t i = 0; i < n; ++i) in[i] = i % 3 == 0;
        vdbp::setGroup(tree, index->tree(), in, "smoke");
    }
    return grid;
}

TEST_F(VdbFileCheck, AcceptsValueGridsOfEveryCompressionAndHalfFloats)
{
    using openvdb::io::COMPRESS_ACTIVE_MASK, openvdb::io::COMPRESS_BLOSC, openvdb::io::COMPRESS_ZIP;
    const std::uint32_t compressions[] = {COMPRESS_BLOSC | COMPRESS_ACTIVE_MASK,
                                          COMPRESS_ZIP | COMPRESS_ACTIVE_MASK,
                                          0u,
                                          COMPRESS_ACTIVE_MASK,
                                          COMPRESS_BLOSC,
                                          COMPRESS_ZIP};
    for (std::uint32_t c : compressions) {
        for (bool half : {false, true}) {
            openvdb::GridPtrVec grids = valueGrids();
            for (auto& g : grids) g->setSaveFloatAsHalf(half);
            const fs::path path = write("values.vdb", grids, c);
            EXPECT_EQ(vdbFileProblem(path), std::nullopt) << "compression " << c << (half ? " half" : "");
        }
    }
}

TEST_F(VdbFileCheck, AcceptsPointGridsWithEveryKindOfAttributeAndLargePages)
{
    using openvdb::io::COMPRESS_ACTIVE_MASK, openvdb::io::COMPRESS_BLOSC, openvdb::io::COMPRESS_ZIP;
    const std::uint32_t compressions[] = {COMPRESS_BLOSC | COMPRESS_ACTIVE_MASK, COMPRESS_ZIP | COMPRESS_ACTIVE_MASK,
                                          0u};
    for (std::uint32_t c : compressions) {
        for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(20000)}) {
            const fs::path path = write("points.vdb", {pointGrid(n, true)}, c);
            EXPECT_EQ(vdbFileProblem(path), std::nullopt) << "compression " << c << ", " << n << " points";
        }
    }
    // Many points in few leaves: pages of one array above 1 MiB.
    auto dense = pointGrid(300000, false);
    dense->setTransform(openvdb::math::Transform::createLinearTransform(8.0));
    EXPECT_EQ(vdbFileProblem(write("dense.vdb", {dense}, COMPRESS_BLOSC)), std::nullopt);
}

TEST_F(VdbFileCheck, AcceptsStreamsInstancesAndFilesOfManyGrids)
{
    const fs::path stream = mDir / "stream.vdb";
    {
        std::ofstream out(stream, std::ios::binary);
        openvdb::GridPtrVec grids = valueGrids();
        grids.push_back(pointGrid(500, true));
        openvdb::io::Stream(out).write(grids);
    }
    EXPECT_EQ(vdbFileProblem(stream), std::nullopt);
    // An instance shares its parent's tree: only its metadata and transform are written.
    openvdb::GridPtrVec grids = valueGrids();
    openvdb::GridBase::Ptr copy = grids[0]->copyGrid();
    copy->setName("surface_copy");
    grids.push_back(copy);
    const fs::path instanced = write("instanced.vdb", grids, openvdb::io::COMPRESS_BLOSC);
    EXPECT_EQ(vdbFileProblem(instanced), std::nullopt);
    EXPECT_EQ(vdbFileProblem(instanced, {"surface_copy"}), std::nullopt);
}

TEST_F(VdbFileCheck, RefusesGridsItCannotCheckOnlyWhenTheyAreRead)
{
    auto mask = openvdb::BoolGrid::create(false);
    mask->setName("mask");
    mask->tree().setValue(openvdb::Coord(1, 2, 3), true);
    openvdb::GridPtrVec grids = valueGrids();
    grids.push_back(mask);
    const fs::path path = write("mixed.vdb", grids, openvdb::io::COMPRESS_BLOSC);
    EXPECT_EQ(vdbFileProblem(path, {"surface"}), std::nullopt);
    const auto why = vdbFileProblem(path);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find("grid \"mask\" is a Tree_bool_5_4_3, which windfx does not read"), std::string::npos) << *why;
}

// Every cut of a file is refused, whatever grid it falls in, and by name.
TEST_F(VdbFileCheck, RefusesEveryCutOfAFile)
{
    openvdb::GridPtrVec grids = valueGrids();
    grids.push_back(pointGrid(3000, true));
    const fs::path path = write("whole.vdb", grids, openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const fs::path cut = mDir / "cut.vdb";
    for (std::size_t k = 1; k < 64; ++k) {
        const std::size_t at = bytes.size() * k / 64;
        std::ofstream(cut, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(at));
        const auto why = vdbFileProblem(cut);
        ASSERT_TRUE(why.has_value()) << "a cut at byte " << at << " of " << bytes.size() << " was accepted";
    }
    std::ofstream(cut, std::ios::trunc) << "not a vdb file at all";
    EXPECT_EQ(vdbFileProblem(cut), std::optional<std::string>("no VDB magic number"));
    try {
        checkVdbFile(cut);
        ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), cut.string() + ": not a readable VDB file: no VDB magic number");
    }
    EXPECT_NE(vdbFileProblem(mDir / "missing.vdb")->find("cannot open it"), std::string::npos);
}

}  // namespace
}  // namespace windfx
