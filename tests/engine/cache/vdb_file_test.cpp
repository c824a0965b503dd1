#include "engine/cache/vdb_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "core/vdb_file_check.h"

namespace windfx {
namespace {

TEST(VdbFile, FrameFileMetadataNamesTheFrameAndTheUpAxis)
{
    const openvdb::MetaMap meta = frameFileMetadata(FrameMetadata{7, 0.25, 28.0, 99, "storm", "dust:3", {}}, UpAxis::Y);
    EXPECT_EQ(meta.metaValue<std::int64_t>("frame"), 7);
    EXPECT_EQ(meta.metaValue<double>("time"), 0.25);
    EXPECT_EQ(meta.metaValue<double>("fps"), 28.0);
    EXPECT_EQ(meta.metaValue<std::int64_t>("seed"), 99);
    EXPECT_EQ(meta.metaValue<std::string>("preset"), "storm");
    EXPECT_EQ(meta.metaValue<std::string>("up_axis"), "y");
    EXPECT_EQ(meta.metaValue<std::string>("substeps"), "dust:3");
    EXPECT_FALSE(meta.metaValue<std::string>("windfx_version").empty());
    EXPECT_EQ(meta.metaCount(), 8u);
}

TEST(VdbFile, FrameFileMetadataLeavesOutSubstepsWhenNotGiven)
{
    const openvdb::MetaMap meta = frameFileMetadata(FrameMetadata{}, UpAxis::Z);
    EXPECT_EQ(meta.metaValue<std::string>("up_axis"), "z");
    EXPECT_EQ(meta["substeps"], nullptr);
    EXPECT_EQ(meta.metaCount(), 7u);
}

// A file OpenVDB wrote (two grids, file metadata) passes the layout check; cut anywhere, or not
// a VDB file, it is refused before OpenVDB could trust a garbage byte count.
TEST(VdbFileCheck, AWholeFilePassesAndACutOneIsRefusedWherever)
{
    namespace fs = std::filesystem;
    initializeOpenVdb();
    const fs::path dir = fs::temp_directory_path() / ("windfx_vdbcheck_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path file = dir / "f.vdb";
    auto density = openvdb::FloatGrid::create(0.0f);
    density->setName("density");
    for (int i = 0; i < 2000; ++i) density->tree().setValue(openvdb::Coord(i % 37, i / 37, i % 11), float(i));
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1, 2, 3));
    writeVdbFileAtomically(file, {density, vel},
                           frameFileMetadata(FrameMetadata{3, 0.125, 24.0, 1, "smoke", "", {}}, UpAxis::Z));
    EXPECT_EQ(vdbFileProblem(file), std::nullopt);
    const auto size = fs::file_size(file);
    std::string bytes(size, '\0');
    std::ifstream(file, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(size));
    for (const std::uintmax_t cut : {std::uintmax_t(4), size / 7, size / 3, size / 2, size - 100, size - 1}) {
        std::ofstream(file, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(cut));
        const auto why = vdbFileProblem(file);
        ASSERT_TRUE(why.has_value()) << "cut at " << cut << " of " << size;
        EXPECT_NE(why->find("truncated"), std::string::npos) << *why;
        EXPECT_THROW(checkVdbFile(file), InputError);
    }
    std::ofstream(file, std::ios::trunc) << "not a vdb file at all";
    EXPECT_EQ(vdbFileProblem(file), std::optional<std::string>("no VDB magic number"));
    fs::remove_all(dir);
}

}  // namespace
}  // namespace windfx
