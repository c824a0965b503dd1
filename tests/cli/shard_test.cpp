// `windfx run --shard R/N`: N plain processes, each simulating its share of the cohorts, write
// part files that together hold exactly the whole run's particles.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <thread>

#include "tests/cli/cli_runner.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

struct FilePoint {
    openvdb::Vec3f P{0, 0, 0}, v{0, 0, 0}, Cd{0, 0, 0};
    float age = 0, life = 0, pscale = 0;
    openvdb::Vec4f orient{0, 0, 0, 0};  // x y z w, leaves only
    openvdb::Vec3f w{0, 0, 0};
    std::string groups;  // the point groups it is in

    bool operator==(const FilePoint&) const = default;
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
        const auto& d = leaf->attributeSet().descriptor();
        const bool leaves = d.find("orient") != openvdb::points::AttributeSet::INVALID_POS;
        std::vector<std::pair<std::string, openvdb::points::GroupHandle>> groups;
        for (const auto& [name, offset] : d.groupMap()) groups.emplace_back(name, leaf->groupHandle(name));
        for (auto index = leaf->beginIndexOn(); index; ++index) {
            const openvdb::Vec3d world = grid->transform().indexToWorld(index.getCoord().asVec3d() + P.get(*index));
            FilePoint p;
            p.P = openvdb::Vec3f(world), p.v = v.get(*index), p.Cd = Cd.get(*index);
            p.age = age.get(*index), p.life = life.get(*index), p.pscale = pscale.get(*index);
            if (leaves) {
                const openvdb::math::Quat<float> q =
                    openvdb::points::AttributeHandle<openvdb::math::Quat<float>>(leaf->constAttributeArray("orient"))
                        .get(*index);
                p.orient = {q.x(), q.y(), q.z(), q.w()};
                p.w = openvdb::points::AttributeHandle<openvdb::Vec3f>(leaf->constAttributeArray("w")).get(*index);
            }
            for (const auto& [name, handle] : groups)
                if (handle.get(*index)) p.groups += name + " ";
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
    // Each shard's points (the density is made by the merge); the wind, the same in every shard,
    // once, from shard 0.
    std::vector<std::string> frame10;
    for (const auto& e : fs::directory_iterator(work() / "parts")) {
        const std::string name = e.path().filename().string();
        if (name.find("0010") != std::string::npos) frame10.push_back(name);
    }
    std::sort(frame10.begin(), frame10.end());
    EXPECT_EQ(frame10, (std::vector<std::string>{"storm.0010.part-0-of-3.vdb", "storm.0010.part-1-of-3.vdb",
                                                 "storm.0010.part-2-of-3.vdb", "storm_wind.0010.vdb"}));

    // The check knows part files: each part is a sequence of its own, whole frame by frame.
    const test::CommandResult check = windfx("inspect parts --check");
    EXPECT_EQ(check.exitCode, 0) << check.out << check.err;
    EXPECT_NE(check.out.find("parts/storm.####.part-2-of-3.vdb: frames 1-10 (10 files)"), std::string::npos)
        << check.out;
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
            // A part holds P exactly (shard_parts.h); the whole run's file rounds it to 16-bit fixed
            // point in its voxels. Every other attribute is stored exactly in both.
            const double tolerance = 0.51 * whole.voxelSize / 65535.0 + 1e-6;  // CACHE.md: 0.501 step measured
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

// Every point of `merged` is the point of the same id in `whole`, bit for bit (P as stored).
void expectSamePoints(const FrameFile& whole, const FrameFile& merged, const std::string& what)
{
    ASSERT_EQ(merged.points.size(), whole.points.size()) << what;
    EXPECT_EQ(merged.voxelSize, whole.voxelSize) << what;
    std::size_t differ = 0;
    for (const auto& [id, p] : whole.points) {
        const auto it = merged.points.find(id);
        if (it == merged.points.end() || std::memcmp(&it->second.P, &p.P, sizeof p.P) != 0 || !(it->second == p)) {
            if (++differ <= 3) ADD_FAILURE() << what << ": id " << id << " differs";
        }
    }
    EXPECT_EQ(differ, 0u) << what << ": of " << whole.points.size();
}

TEST_F(ShardRun, MergedPartsAreTheWholeRunsFramesBitForBit)
{
    // y up too: the parts are written z-up and lossless, the merge turns them as the whole run does.
    for (const std::string up : {"z", "y"}) {
        SCOPED_TRACE("--up " + up);
        const std::string run = "run storm --particle-scale 0.1 --frames 1-12 --density --quiet --up " + up;
        ASSERT_EQ(windfx(run + " --out " + up + "/whole/storm.####.vdb").exitCode, 0);
        for (int r = 0; r < 4; ++r)
            ASSERT_EQ(windfx(run + " --shard " + std::to_string(r) + "/4 --out " + up + "/p/storm.####.vdb").exitCode,
                      0);
        const test::CommandResult merge = windfx("merge " + up + "/p/storm.####.vdb --remove-parts --json");
        ASSERT_EQ(merge.exitCode, 0) << merge.err;
        EXPECT_NE(merge.out.find("\"parts_removed\":48"), std::string::npos) << merge.out;
        for (int f = 1; f <= 12; ++f) {
            const std::string n = (f < 10 ? "000" : "00") + std::to_string(f);
            const FrameFile whole = readFrameFile(work() / up / "whole" / ("storm." + n + ".vdb"));
            const FrameFile merged = readFrameFile(work() / up / "p" / ("storm." + n + ".vdb"));
            expectSamePoints(whole, merged, "frame " + n);
            EXPECT_TRUE(fs::exists(work() / up / "p" / ("storm_density." + n + ".vdb")));
            EXPECT_FALSE(fs::exists(work() / up / "p" / ("storm." + n + ".part-0-of-4.vdb")));
        }
    }
}

// A part whose points another part holds too (a copy of a part under another shard's name) is
// refused, naming an id, and writes nothing: the merge finds repeats without sorting the ids.
TEST_F(ShardRun, APartRepeatingAnotherPartsIdsIsRefused)
{
    const std::string run = "run smoke --particle-scale 0.1 --frames 3 --quiet";
    for (int r = 0; r < 2; ++r)
        ASSERT_EQ(windfx(run + " --shard " + std::to_string(r) + "/2 --out p/s.####.vdb").exitCode, 0);
    // Part 1 becomes a copy of part 0's grid with part 1's metadata: every id is in both.
    openvdb::initialize();
    const fs::path part0 = work() / "p" / "s.0003.part-0-of-2.vdb", part1 = work() / "p" / "s.0003.part-1-of-2.vdb";
    openvdb::io::File in0(part0.string()), in1(part1.string());
    in0.open(false), in1.open(false);
    openvdb::GridPtrVecPtr grids = in0.getGrids();
    const openvdb::MetaMap::Ptr meta = in1.getMetadata();
    in0.close(), in1.close();
    ASSERT_GT(openvdb::points::pointCount(openvdb::gridPtrCast<openvdb::points::PointDataGrid>(grids->front())->tree()),
              0u);
    openvdb::io::File(part1.string()).write(*grids, *meta);
    const test::CommandResult r = windfx("merge p/s.####.vdb --frames 3");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("s.0003.vdb: particle id "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" is in two parts"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(work() / "p" / "s.0003.vdb"));
}

TEST_F(ShardRun, AMissingOrForeignPartIsRefused)
{
    const std::string run = "run smoke --particle-scale 0.1 --frames 1-2 --quiet";
    for (int r = 0; r < 3; ++r)
        ASSERT_EQ(windfx(run + " --shard " + std::to_string(r) + "/3 --out p/s.####.vdb").exitCode, 0);
    fs::remove(work() / "p" / "s.0002.part-1-of-3.vdb");
    test::CommandResult r = windfx("merge p/s.####.vdb --frames 2");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("p/s.0002.part-1-of-3.vdb: no such file"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(work() / "p" / "s.0002.vdb"));
    // A part of a run with another seed.
    ASSERT_EQ(windfx(run + " --seed 9 --shard 1/3 --out q/s.####.vdb").exitCode, 0);
    fs::copy_file(work() / "q" / "s.0002.part-1-of-3.vdb", work() / "p" / "s.0002.part-1-of-3.vdb");
    r = windfx("merge p/s.####.vdb");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("a part of another run"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(work() / "p" / "s.0001.vdb")) << "frame 1 merged before frame 2 was refused";
    EXPECT_FALSE(fs::exists(work() / "p" / "s.0002.vdb"));
    r = windfx("merge nothing/s.####.vdb");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("no part files"), std::string::npos) << r.err;
}

// A farm kills one shard's job; it resumes alone, from its own last frame, and the merge is still
// the whole run's.
TEST_F(ShardRun, AKilledShardResumesAloneAndTheMergeIsStillTheWholeRun)
{
    const std::string run = "run storm --particle-scale 0.15 --frames 1-30 --quiet";
    ASSERT_EQ(windfx(run + " --out whole/s.####.vdb").exitCode, 0);
    for (int r : {0, 2}) ASSERT_EQ(windfx(run + " --shard " + std::to_string(r) + "/3 --out p/s.####.vdb").exitCode, 0);
    const std::string shard1 = "'" WINDFX_BINARY "' " + run + " --shard 1/3 --out p/s.####.vdb";
    // Started in the background, killed once its frame 8 is on disk.
    ASSERT_EQ(runProgram("(" + shard1 + " & echo $! > pid; wait) >/dev/null 2>&1 &").exitCode, 0);
    const fs::path frame8 = work() / "p" / "s.0008.part-1-of-3.vdb";
    for (int i = 0; i < 4000 && !fs::exists(frame8); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(fs::exists(frame8));
    ASSERT_EQ(runProgram("kill -KILL $(cat pid)").exitCode, 0);
    for (int i = 0; i < 400 && runProgram("kill -0 $(cat pid) 2>/dev/null").exitCode == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_FALSE(fs::exists(work() / "p" / "s.0030.part-1-of-3.vdb")) << "killed before the end";
    const test::CommandResult resumed = windfx(run + " --shard 1/3 --out p/s.####.vdb --resume --json");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    EXPECT_NE(resumed.out.find("\"resumed_after\":"), std::string::npos) << resumed.out;
    ASSERT_EQ(windfx("merge p/s.####.vdb --quiet").exitCode, 0);
    for (int f : {8, 9, 20, 30}) {
        const std::string n = (f < 10 ? "000" : "00") + std::to_string(f);
        expectSamePoints(readFrameFile(work() / "whole" / ("s." + n + ".vdb")),
                         readFrameFile(work() / "p" / ("s." + n + ".vdb")), "frame " + n);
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

namespace windfx {
namespace {

#ifdef WINDFX_TEST_MPIEXEC
// The same runs as MPI ranks: `mpirun -np 3 windfx run` gives the whole run's frames, merged by the
// ranks or left as parts for `windfx merge`; a rank killed mid-run is resumed with the job.
class MpiRun : public test::WorkFolderTest {
protected:
    std::string mpirun(int ranks) const
    {
        // Open MPI's plugins stay loaded and LeakSanitizer unwinds them fully, so that in a sanitizer
        // build tests/lsan.supp can name Open MPI's own leaks (no effect in other builds).
        return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
               "OMPI_MCA_mca_base_component_disable_dlclose=1 LSAN_OPTIONS=\"$LSAN_OPTIONS:fast_unwind_on_malloc=0\" "
               "'" +
               std::string(WINDFX_TEST_MPIEXEC) + "' --oversubscribe -np " + std::to_string(ranks) +
               " '" WINDFX_BINARY "' ";
    }
};

TEST_F(MpiRun, ThreeRanksWriteTheWholeRunsFramesBitForBit)
{
    const std::string run = "run storm --particle-scale 0.1 --frames 1-12 --quiet --threads 1";
    ASSERT_EQ(windfx(run + " --out whole/s.####.vdb").exitCode, 0);
    const test::CommandResult merged = runProgram(mpirun(3) + run + " --out m/s.####.vdb --json");
    ASSERT_EQ(merged.exitCode, 0) << merged.err;
    EXPECT_NE(merged.out.find("\"shard\":{\"rank\":0,\"count\":3}"), std::string::npos) << "rank 0 speaks";
    const test::CommandResult parts = runProgram(mpirun(3) + run + " --out p/s.####.vdb --mpi-frames parts");
    ASSERT_EQ(parts.exitCode, 0) << parts.err;
    EXPECT_TRUE(fs::exists(work() / "p" / "s.0012.part-2-of-3.vdb"));
    EXPECT_FALSE(fs::exists(work() / "m" / "s.0012.part-2-of-3.vdb")) << "merged frames leave no parts";
    ASSERT_EQ(windfx("merge p/s.####.vdb --quiet").exitCode, 0);
    for (int f = 1; f <= 12; ++f) {
        const std::string n = (f < 10 ? "000" : "00") + std::to_string(f);
        const FrameFile whole = readFrameFile(work() / "whole" / ("s." + n + ".vdb"));
        expectSamePoints(whole, readFrameFile(work() / "m" / ("s." + n + ".vdb")), "mpirun, frame " + n);
        expectSamePoints(whole, readFrameFile(work() / "p" / ("s." + n + ".vdb")), "parts + merge, frame " + n);
    }
}

TEST_F(MpiRun, ARankKilledMidRunIsResumedWithTheJobAndTheFramesAreTheWholeRuns)
{
    const std::string run = "run storm --particle-scale 0.15 --frames 1-30 --quiet --threads 1 --out m/s.####.vdb";
    ASSERT_EQ(windfx("run storm --particle-scale 0.15 --frames 1-30 --quiet --out whole/s.####.vdb").exitCode, 0);
    ASSERT_EQ(runProgram("(" + mpirun(3) + run + " & echo $! > pid; wait) >/dev/null 2>&1 &").exitCode, 0);
    const fs::path frame8 = work() / "m" / "s.0008.part-1-of-3.vdb";
    for (int i = 0; i < 4000 && !fs::exists(frame8); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(fs::exists(frame8));
    // Rank 1 alone is killed; mpirun then ends the others.
    const test::CommandResult kill = runProgram(
        "for p in $(pgrep -f 'm/s.####.vdb'); do grep -qz '^OMPI_COMM_WORLD_RANK=1$' /proc/$p/environ 2>/dev/null && "
        "kill -KILL $p && echo $p; done");
    EXPECT_FALSE(kill.out.empty()) << "no rank 1 found to kill";
    for (int i = 0; i < 2000 && runProgram("kill -0 $(cat pid) 2>/dev/null").exitCode == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_FALSE(fs::exists(work() / "m" / "s.0030.vdb")) << "the job was stopped before its end";
    const test::CommandResult resumed = runProgram(mpirun(3) + run + " --resume");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    for (int f : {1, 8, 9, 20, 30}) {
        const std::string n = (f < 10 ? "000" : "00") + std::to_string(f);
        expectSamePoints(readFrameFile(work() / "whole" / ("s." + n + ".vdb")),
                         readFrameFile(work() / "m" / ("s." + n + ".vdb")), "frame " + n);
    }
}
#else
// Without MPI a launcher's ranks are refused, not run as N whole runs over each other.
TEST_F(ShardRun, RanksOfABuildWithoutMpiAreRefused)
{
    const test::CommandResult r = runProgram("env OMPI_COMM_WORLD_SIZE=3 '" WINDFX_BINARY "' run smoke --frames 1");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("built without MPI"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(work() / "cache"));
}
#endif

}  // namespace
}  // namespace windfx
