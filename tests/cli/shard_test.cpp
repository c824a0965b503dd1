// `windfx run --shard R/N`: N plain processes, each simulating its share of the cohorts, write
// part files that together hold exactly the whole run's particles.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "tests/cli/cli_runner.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

struct FilePoint {
    openvdb::Vec3f P, v, Cd;
    float age, life, pscale;
};

struct FrameFile {
    std::map<std::int64_t, FilePoint> points;
    double voxelSize = 0.0;
    std::string shard;  // the file's "shard" metadata, "" when it has none
};

FrameFile readFrameFile(const fs::path& path)
{
    openvdb::initialize();
    openvdb::io::File file(path.string());
    file.open(false);
    FrameFile frame;
    const openvdb::MetaMap::Ptr meta = file.getMetadata();
    if ((*meta)["shard"]) frame.shard = meta->metaValue<std::string>("shard");
    auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
    file.close();
    frame.voxelSize = grid->voxelSize()[0];
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        openvdb::points::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P")),
            v(leaf->constAttributeArray("v")), Cd(leaf->constAttributeArray("Cd"));
        openvdb::points::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        openvdb::points::AttributeHandle<float> age(leaf->constAttributeArray("age")),
            life(leaf->constAttributeArray("life")), pscale(leaf->constAttributeArray("pscale"));
        for (auto index = leaf->beginIndexOn(); index; ++index) {
            const openvdb::Vec3d world = grid->transform().indexToWorld(index.getCoord().asVec3d() + P.get(*index));
            const FilePoint p{openvdb::Vec3f(world), v.get(*index),    Cd.get(*index),
                              age.get(*index),       life.get(*index), pscale.get(*index)};
            EXPECT_TRUE(frame.points.emplace(id.get(*index), p).second)
                << path << ": id " << id.get(*index) << " twice";
        }
    }
    return frame;
}

class ShardRun : public test::WorkFolderTest {};

TEST_F(ShardRun, ThePartsTogetherHoldExactlyTheWholeRunsParticles)
{
    const std::string run = "run storm --particle-scale 0.1 --frames 1-10 --wind --density --quiet";
    ASSERT_EQ(windfx(run + " --out whole/storm.####.vdb").exitCode, 0);
    for (int r = 0; r < 3; ++r) {
        const test::CommandResult part =
            windfx(run + " --shard " + std::to_string(r) + "/3 --out parts/storm.####.vdb --json");
        ASSERT_EQ(part.exitCode, 0) << part.err;
        EXPECT_NE(part.out.find("\"shard\":{\"rank\":" + std::to_string(r) + ",\"count\":3}"), std::string::npos)
            << part.out;
    }
    // Each shard's points and density; the wind, the same in every shard, once, from shard 0.
    std::vector<std::string> frame10;
    for (const auto& e : fs::directory_iterator(work() / "parts")) {
        const std::string name = e.path().filename().string();
        if (name.find("0010") != std::string::npos) frame10.push_back(name);
    }
    std::sort(frame10.begin(), frame10.end());
    EXPECT_EQ(frame10, (std::vector<std::string>{"storm.0010.part-0-of-3.vdb", "storm.0010.part-1-of-3.vdb",
                                                 "storm.0010.part-2-of-3.vdb", "storm_density.0010.part-0-of-3.vdb",
                                                 "storm_density.0010.part-1-of-3.vdb",
                                                 "storm_density.0010.part-2-of-3.vdb", "storm_wind.0010.vdb"}));

    for (const int f : {1, 10}) {
        const std::string n = f < 10 ? "000" + std::to_string(f) : "00" + std::to_string(f);
        const FrameFile whole = readFrameFile(work() / "whole" / ("storm." + n + ".vdb"));
        ASSERT_GT(whole.points.size(), f == 10 ? 300u : 30u);
        EXPECT_EQ(whole.shard, "");
        std::size_t together = 0, compared = 0;
        for (int r = 0; r < 3; ++r) {
            const std::string tag = std::to_string(r) + "-of-3";
            const FrameFile part = readFrameFile(work() / "parts" / ("storm." + n + ".part-" + tag + ".vdb"));
            EXPECT_EQ(part.shard, std::to_string(r) + "/3");
            EXPECT_NEAR(double(part.points.size()), whole.points.size() / 3.0, 0.15 * whole.points.size()) << tag;
            together += part.points.size();
            // P is stored in 16-bit fixed point inside each file's own voxels: within half a step
            // of both files' voxels; every other attribute is stored exactly.
            const double tolerance = 0.5 * (whole.voxelSize + part.voxelSize) / 65535.0 + 1e-6;
            for (const auto& [id, p] : part.points) {
                const auto it = whole.points.find(id);
                ASSERT_NE(it, whole.points.end())
                    << "frame " << f << ": id " << id << " of part " << tag << " is not in the whole run";
                const FilePoint& q = it->second;
                for (int a = 0; a < 3; ++a) ASSERT_NEAR(p.P[a], q.P[a], tolerance) << "id " << id;
                ASSERT_TRUE(p.v == q.v && p.Cd == q.Cd && p.age == q.age && p.life == q.life && p.pscale == q.pscale)
                    << "frame " << f << " id " << id << ": v (" << p.v << " vs " << q.v << "), age " << p.age << " vs "
                    << q.age;
                ++compared;
            }
        }
        EXPECT_EQ(together, whole.points.size()) << "frame " << f;
        EXPECT_EQ(compared, whole.points.size());
    }
}

TEST_F(ShardRun, ABadShardIsRefusedAndWritesNothing)
{
    for (const char* shard : {"3/3", "1/0", "a/b", "1/2x", "-1/2", "1", "0/65"}) {
        const test::CommandResult r = windfx(std::string("run smoke --frames 1 --quiet --shard ") + shard);
        EXPECT_EQ(r.exitCode, 2) << shard << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find(std::string("--shard ") + shard), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(work() / "cache")) << shard;
    }
}

}  // namespace
}  // namespace windfx
