#include "engine/cache/wind_grid.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/GridOperators.h>

#include "engine/scene/scene.h"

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
    writeWindGrid(dir / "coarse.vdb", scene.simulation.wind, o, FrameMetadata{12, 0.5, 24, 1, "smoke", "", {}});
    o.voxelSize = 0.05;
    writeWindGrid(dir / "fine.vdb", scene.simulation.wind, o, FrameMetadata{12, 0.5, 24, 1, "smoke", "", {}});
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

// A wind grid carries no wind inside solids and does not make any: the smoke preset's frame,
// written over its whole domain, is zero at every voxel inside the building and below the
// ground, and no faster anywhere than 2.5 times the same primitives without obstacles.
TEST(WindGrid, HoldsStillAirInsideSolidsAndNoJets)
{
    openvdb::initialize();
    const SceneDef scene = loadScene("smoke");
    const fs::path path =
        fs::temp_directory_path() / ("windfx_wind_grid_solids_" + std::to_string(::getpid()) + ".vdb");
    WindGridOptions o = windFrameOptions(scene, 0.5);
    o.voxelSize = 0.2;
    o.min.z = -0.6;  // a few voxels below the ground
    writeWindGrid(path, scene.simulation.wind, o, FrameMetadata{});
    const auto grid = [&] {
        openvdb::io::File file(path.string());
        file.open(false);
        auto g = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("vel"));
        file.close();
        return g;
    }();
    fs::remove(path);
    const WindField free(scene.simulation.wind.terms(), {});
    int inside = 0, air = 0;
    double fastest = 0.0, freeFastest = 0.0;
    // Every voxel of the lattice, active or not (still air is the zero background).
    const auto acc = grid->getConstAccessor();
    const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
    for (auto it = box.begin(); it != box.end(); ++it) {
        const openvdb::Vec3d w = grid->indexToWorld(*it);
        const Vec3d x{w.x(), w.y(), w.z()};
        const openvdb::Vec3s value = acc.getValue(*it);
        double d = 1e9;
        for (const Obstacle& obstacle : scene.simulation.wind.obstacles())
            d = std::min(d, obstacle.distanceAt(x).distance);
        freeFastest = std::max(freeFastest, free.sampleAt(x, 0.5).velocity.norm());
        if (d < 0.0) {
            ++inside;
            ASSERT_EQ(value, openvdb::Vec3s(0.0f, 0.0f, 0.0f)) << "inside a solid at " << x;
        } else {
            ++air;
            fastest = std::max(fastest, double(value.length()));
        }
    }
    EXPECT_GT(inside, 1000);
    EXPECT_GT(air, 10000);
    EXPECT_LE(fastest, 2.5 * freeFastest);
    EXPECT_GT(fastest, 0.5 * freeFastest);
}

openvdb::Vec3SGrid::Ptr readVel(const fs::path& path, openvdb::MetaMap::Ptr* meta = nullptr)
{
    openvdb::io::File file(path.string());
    file.open(false);
    if (meta) *meta = file.getMetadata();
    auto grid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("vel"));
    file.close();
    return grid;
}

TEST(WindGrid, FrameOptionsComeFromTheScene)
{
    SceneDef scene = loadScene("smoke");
    WindGridOptions o = windFrameOptions(scene, 1.25);
    EXPECT_EQ(o.min, scene.simulation.domainMin);
    EXPECT_EQ(o.max, scene.simulation.domainMax);
    EXPECT_EQ(o.time, 1.25);
    EXPECT_EQ(o.upAxis, UpAxis::Z);
    EXPECT_DOUBLE_EQ(windGridVoxelSize(o), 13.0 / 64.0);  // the smoke domain's longest side is 13 m
    scene.cache.windVoxelSize = 0.25;
    scene.cache.upAxis = UpAxis::Y;
    o = windFrameOptions(scene, 0.0);
    EXPECT_EQ(windGridVoxelSize(o), 0.25);
    EXPECT_EQ(o.upAxis, UpAxis::Y);
    // [-1, 12] × [-4, 4] × [0, 7] at 0.25 m: voxel centres from floor(min/h) to ceil(max/h).
    EXPECT_EQ(windGridVoxelCount(o), 53u * 33u * 29u);
}

// The frame's wind file holds u(ijk·h, t) at every voxel centre, for the scene's own wind at the
// frame time, with the same metadata as the frame's points.
TEST(WindGrid, FrameFileSamplesTheSceneWindAtTheFrameTime)
{
    openvdb::initialize();
    SceneDef scene = loadScene("smoke");
    scene.cache.windVoxelSize = 0.5;
    const fs::path path = fs::temp_directory_path() / ("windfx_wind_frame_" + std::to_string(::getpid()) + ".vdb");
    const FrameMetadata meta{36, 1.5, 24.0, 3, "smoke", "smoke:4", {}};
    writeWindFrame(path, scene.simulation.wind, windFrameOptions(scene, meta.time), meta);
    openvdb::MetaMap::Ptr fileMeta;
    const auto grid = readVel(path, &fileMeta);
    fs::remove(path);
    EXPECT_EQ(fileMeta->metaValue<std::int64_t>("frame"), 36);
    EXPECT_EQ(fileMeta->metaValue<double>("time"), 1.5);
    EXPECT_EQ(fileMeta->metaValue<std::int64_t>("seed"), 3);
    EXPECT_EQ(fileMeta->metaValue<std::string>("up_axis"), "z");
    EXPECT_EQ(grid->voxelSize()[0], 0.5);
    EXPECT_EQ(grid->evalActiveVoxelBoundingBox(), openvdb::CoordBBox({-2, -8, 0}, {24, 8, 14}));
    std::size_t checked = 0;
    double largestError = 0.0;
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        if (it.getCoord().asVec3i().dot(openvdb::Vec3i(1, 3, 7)) % 5 != 0) continue;  // every fifth voxel
        const openvdb::Vec3d x = grid->indexToWorld(it.getCoord());
        const WindSample u = scene.simulation.wind.sampleAt(Vec3d{x.x(), x.y(), x.z()}, 1.5);
        const openvdb::Vec3s v = *it;
        for (int a = 0; a < 3; ++a) largestError = std::max(largestError, std::abs(v[a] - u.velocity[a]));
        ++checked;
    }
    EXPECT_GT(checked, 1000u);
    EXPECT_LT(largestError, 1e-4) << "over " << checked << " voxels";
    // And a different time is a different wind: the file is of its frame.
    const WindSample early = scene.simulation.wind.sampleAt(Vec3d{3.0, 0.0, 5.0}, 0.0);
    const openvdb::Vec3s written = grid->tree().getValue(openvdb::Coord(6, 0, 10));
    EXPECT_GT(
        (openvdb::Vec3d(written) - openvdb::Vec3d(early.velocity[0], early.velocity[1], early.velocity[2])).length(),
        1e-3);
}

// In y-up the lattice is axis-aligned in y-up and every vector is turned: the value at y-up voxel
// (i, k, −j) is the z-up value at (i, j, k) turned, (u, v, w) → (u, w, −v).
TEST(WindGrid, YUpFramesHoldTheTurnedWindOnTheTurnedLattice)
{
    openvdb::initialize();
    SceneDef scene = loadScene("smoke");
    scene.cache.windVoxelSize = 0.5;
    const fs::path dir = fs::temp_directory_path() / ("windfx_wind_yup_" + std::to_string(::getpid()));
    const FrameMetadata meta{36, 1.5, 24.0, 3, "smoke", "", {}};
    writeWindFrame(dir / "z.vdb", scene.simulation.wind, windFrameOptions(scene, meta.time), meta);
    scene.cache.upAxis = UpAxis::Y;
    writeWindFrame(dir / "y.vdb", scene.simulation.wind, windFrameOptions(scene, meta.time), meta);
    openvdb::MetaMap::Ptr yMeta;
    const auto zUp = readVel(dir / "z.vdb"), yUp = readVel(dir / "y.vdb", &yMeta);
    fs::remove_all(dir);
    EXPECT_EQ(yMeta->metaValue<std::string>("up_axis"), "y");
    EXPECT_EQ(yUp->evalActiveVoxelBoundingBox(), openvdb::CoordBBox({-2, 0, -8}, {24, 14, 8}));
    EXPECT_EQ(yUp->activeVoxelCount(), zUp->activeVoxelCount());
    auto yAcc = yUp->getConstAccessor();
    std::size_t checked = 0;
    for (auto it = zUp->cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord();
        const openvdb::Vec3s u = *it, turned = yAcc.getValue(openvdb::Coord(c.x(), c.z(), -c.y()));
        ASSERT_NEAR(turned.x(), u.x(), 1e-6f) << c;
        ASSERT_NEAR(turned.y(), u.z(), 1e-6f) << c;
        ASSERT_NEAR(turned.z(), -u.y(), 1e-6f) << c;
        ++checked;
    }
    EXPECT_GT(checked, 27u * 17u * 15u * 9 / 10);  // the 27 × 17 × 15 lattice but for the still air inside the building
    // Spot check against the field itself: y-up voxel centre X' is the z-up point (X'x, −X'z, X'y).
    const openvdb::Coord c(10, 6, -3);
    const openvdb::Vec3d x = yUp->indexToWorld(c);
    const WindSample u = scene.simulation.wind.sampleAt(Vec3d{x.x(), -x.z(), x.y()}, 1.5);
    const openvdb::Vec3s v = yAcc.getValue(c);
    EXPECT_NEAR(v.x(), u.velocity[0], 1e-5);
    EXPECT_NEAR(v.y(), u.velocity[2], 1e-5);
    EXPECT_NEAR(v.z(), -u.velocity[1], 1e-5);
}

}  // namespace
}  // namespace windfx
