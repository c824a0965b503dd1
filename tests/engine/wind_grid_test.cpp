#include "engine/wind_grid.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/GridOperators.h>

#include "engine/scene.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

// OpenVDB's own operators on our grid: its central-difference divergence, relative to the curl,
// is small and falls about fourfold when the voxel size halves (second order), as it must for
// a divergence-free field sampled exactly.
double meanDivergenceOverCurl(const fs::path& path)
{
    openvdb::io::File file(path.string());
    file.open(false);
    auto grid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("vel"));
    file.close();
    EXPECT_EQ(grid->getVectorType(), openvdb::VEC_CONTRAVARIANT_RELATIVE);
    const auto div = openvdb::tools::divergence(*grid);
    const auto curl = openvdb::tools::curl(*grid);
    // Interior voxels only: the operators see the zero background at the box's faces.
    const openvdb::CoordBBox inner = grid->evalActiveVoxelBoundingBox().expandBy(-2), bbox = inner;
    double sumDiv = 0, sumCurl = 0;
    auto divAcc = div->getConstAccessor();
    auto curlAcc = curl->getConstAccessor();
    for (auto it = bbox.begin(); it != bbox.end(); ++it) {
        sumDiv += std::abs(divAcc.getValue(*it));
        sumCurl += curlAcc.getValue(*it).length();
    }
    return sumDiv / sumCurl;
}

TEST(WindGrid, OpenVdbMeasuresTheWrittenWindAsDivergenceFree)
{
    openvdb::initialize();
    SceneDef scene = loadScene("smoke");
    const fs::path dir = fs::temp_directory_path() / ("windfx_wind_grid_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    WindGridOptions o;
    o.min = {0, -1, 0};
    o.max = {2, 1, 2};
    o.time = 0.5;
    o.voxelSize = 0.1;
    writeWindGrid(dir / "coarse.vdb", scene.wind, o, FrameMetadata{12, 0.5, 24, 1, "smoke", ""});
    o.voxelSize = 0.05;
    writeWindGrid(dir / "fine.vdb", scene.wind, o, FrameMetadata{12, 0.5, 24, 1, "smoke", ""});
    const double coarse = meanDivergenceOverCurl(dir / "coarse.vdb");
    const double fine = meanDivergenceOverCurl(dir / "fine.vdb");
    EXPECT_LT(fine, 0.05);
    EXPECT_GT(coarse / fine, 3.0) << "coarse " << coarse << " fine " << fine;
    EXPECT_LT(coarse / fine, 5.0) << "coarse " << coarse << " fine " << fine;
    fs::remove_all(dir);
}

TEST(WindGrid, SamplesTheWindAtVoxelCentres)
{
    openvdb::initialize();
    const WindField wind({UniformFlow(UniformFlowDef{{1.0, -2.0, 0.5}})});
    const fs::path path =
        fs::temp_directory_path() / ("windfx_wind_grid_uniform_" + std::to_string(::getpid()) + ".vdb");
    WindGridOptions o;
    o.min = {-1, -1, -1};
    o.max = {1, 1, 1};
    o.voxelSize = 0.25;
    writeWindGrid(path, wind, o, FrameMetadata{});
    openvdb::io::File file(path.string());
    file.open(false);
    auto grid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("vel"));
    file.close();
    EXPECT_EQ(grid->activeVoxelCount(), 9u * 9u * 9u);
    for (auto it = grid->cbeginValueOn(); it; ++it) ASSERT_EQ(*it, openvdb::Vec3s(1.0f, -2.0f, 0.5f));
    fs::remove(path);
}

}  // namespace
}  // namespace windfx
