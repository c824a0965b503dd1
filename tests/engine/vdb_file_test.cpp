#include "engine/vdb_file.h"

#include <gtest/gtest.h>

namespace windfx {
namespace {

TEST(VdbFile, FrameFileMetadataNamesTheFrameAndTheUpAxis)
{
    const openvdb::MetaMap meta = frameFileMetadata(FrameMetadata{7, 0.25, 28.0, 99, "storm", "dust:3"}, UpAxis::Y);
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

}  // namespace
}  // namespace windfx
