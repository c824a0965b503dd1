// End-to-end tests of `windfx inspect … --check`: a cache written by `windfx run` passes, and
// copies of it with one defect each — a deleted frame, a truncated file, a NaN, a wrong fps, a
// duplicate or reappearing id, a stale temporary — are reported with the file, frame and exit code.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>
#include <cmath>

#include "engine/cache/frame_writer.h"
#include "tests/cli/cli_runner.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;
namespace vdbp = openvdb::points;

struct Frame {
    ParticleSet particles;
    FrameMetadata metadata;
};

// A frame as windfx wrote it, read back with OpenVDB's own API.
Frame readFrame(const fs::path& path)
{
    openvdb::initialize();
    openvdb::io::File file(path.string());
    file.open(false);
    const openvdb::MetaMap::Ptr meta = file.getMetadata();
    auto grid = openvdb::gridPtrCast<vdbp::PointDataGrid>(file.readGrid("points"));
    file.close();
    Frame f;
    f.metadata = {meta->metaValue<std::int64_t>("frame"),
                  meta->metaValue<double>("time"),
                  meta->metaValue<double>("fps"),
                  static_cast<std::uint64_t>(meta->metaValue<std::int64_t>("seed")),
                  meta->metaValue<std::string>("preset"),
                  "",
                  {}};
    ParticleSet& p = f.particles;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        vdbp::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P")), v(leaf->constAttributeArray("v")),
            Cd(leaf->constAttributeArray("Cd"));
        vdbp::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        vdbp::AttributeHandle<float> age(leaf->constAttributeArray("age")), life(leaf->constAttributeArray("life")),
            pscale(leaf->constAttributeArray("pscale"));
        for (auto index = leaf->beginIndexOn(); index; ++index) {
            const openvdb::Vec3d x = grid->transform().indexToWorld(index.getCoord().asVec3d() + P.get(*index));
            const std::size_t i = p.size();
            p.resize(i + 1);
            p.px[i] = float(x.x()), p.py[i] = float(x.y()), p.pz[i] = float(x.z());
            p.vx[i] = v.get(*index).x(), p.vy[i] = v.get(*index).y(), p.vz[i] = v.get(*index).z();
            p.cr[i] = Cd.get(*index).x(), p.cg[i] = Cd.get(*index).y(), p.cb[i] = Cd.get(*index).z();
            p.id[i] = id.get(*index), p.age[i] = age.get(*index), p.life[i] = life.get(*index);
            p.pscale[i] = pscale.get(*index);
        }
    }
    return f;
}

void rewriteFrame(const fs::path& path, const Frame& f) { writeFrame(path, f.particles, f.metadata, CacheOptions{}); }

class InspectCheck : public test::WorkFolderTest {
protected:
    // Frames 1-5 of the smoke preset in work/good, and a copy in work/c for a test to damage.
    void SetUp() override
    {
        test::WorkFolderTest::SetUp();
        const test::CommandResult r = windfx("run smoke --frames 1-5 --quiet --out good/smoke.####.vdb");
        ASSERT_EQ(r.exitCode, 0) << r.err;
        fs::copy(work() / "good", work() / "c", fs::copy_options::recursive);
    }
    fs::path frame(int f) const { return work() / "c" / ("smoke.000" + std::to_string(f) + ".vdb"); }
    // Checks work/c: exit 1, the one problem line, the summary and the one-line reason on stderr.
    void expectOneProblem(const std::string& line, std::size_t frames = 5)
    {
        const test::CommandResult r = windfx("inspect c --check");
        EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
        EXPECT_NE(r.out.find("\n" + line), std::string::npos) << r.out;
        EXPECT_NE(r.out.find(std::to_string(frames) + " frames in 1 sequence, 1 problem\n"), std::string::npos)
            << r.out;
        EXPECT_EQ(r.err, "windfx: error: c: the cache check found 1 problem\n");
    }
};

TEST_F(InspectCheck, ACacheWrittenByRunPasses)
{
    const test::CommandResult r = windfx("inspect good --check");
    EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out.rfind("good/smoke.####.vdb: frames 1-5 (5 files), ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find("\n5 frames in 1 sequence, 0 problems\n"), std::string::npos) << r.out;
    const test::CommandResult json = windfx("inspect good --check --json");
    EXPECT_EQ(json.exitCode, 0) << json.err;
    EXPECT_EQ(json.out.rfind("{\"path\":\"good\",\"valid\":true,\"frames\":5,", 0), 0u) << json.out;
    EXPECT_NE(json.out.find("\"problems\":[],\"warnings\":[]}"), std::string::npos) << json.out;
    const test::CommandResult one = windfx("inspect good/smoke.0003.vdb --check");
    EXPECT_EQ(one.exitCode, 0) << one.out;
    EXPECT_NE(one.out.find("1 frame in 1 sequence, 0 problems"), std::string::npos) << one.out;
}

TEST_F(InspectCheck, ADeletedMiddleFrameIsMissing)
{
    fs::remove(frame(3));
    expectOneProblem("c/smoke.0003.vdb:3: missing frame\n", 4);
    const test::CommandResult json = windfx("inspect c --check --json");
    EXPECT_EQ(json.exitCode, 1);
    EXPECT_EQ(json.out.rfind("{\"path\":\"c\",\"valid\":false,\"frames\":4,", 0), 0u) << json.out;
    EXPECT_NE(json.out.find("\"problems\":[{\"file\":\"c/smoke.0003.vdb\",\"frame\":3,\"check\":\"missing_frame\","
                            "\"message\":\"missing frame\"}]"),
              std::string::npos)
        << json.out;
}

TEST_F(InspectCheck, ATruncatedFrameIsUnreadable)
{
    fs::resize_file(frame(4), fs::file_size(frame(4)) * 2 / 3);
    expectOneProblem("c/smoke.0004.vdb:4: not a readable VDB file: ");
    const test::CommandResult one = windfx("inspect c/smoke.0004.vdb --check");
    EXPECT_EQ(one.exitCode, 1) << one.out;
    EXPECT_NE(one.out.find("c/smoke.0004.vdb:4: not a readable VDB file"), std::string::npos) << one.out;
}

TEST_F(InspectCheck, ANanVelocityIsNonFinite)
{
    Frame f = readFrame(frame(3));
    ASSERT_GT(f.particles.size(), 100u);
    f.particles.vx[17] = std::nanf("");
    rewriteFrame(frame(3), f);
    expectOneProblem("c/smoke.0003.vdb:3: 1 non-finite value in v (first: id " + std::to_string(f.particles.id[17]) +
                     ")\n");
}

TEST_F(InspectCheck, AnFpsUnlikeTheOtherFramesIsAProblem)
{
    Frame f = readFrame(frame(2));
    f.metadata.fps = 25.0, f.metadata.time = 2.0 / 25.0;
    rewriteFrame(frame(2), f);
    expectOneProblem("c/smoke.0002.vdb:2: fps 25 differs from 24 in smoke.0001.vdb\n");
}

TEST_F(InspectCheck, ADuplicateIdIsAProblem)
{
    Frame f = readFrame(frame(5));
    ParticleSet& p = f.particles;
    p.id[1] = p.id[0], p.age[1] = p.age[0];
    rewriteFrame(frame(5), f);
    expectOneProblem("c/smoke.0005.vdb:5: 1 duplicate id (first: id " + std::to_string(p.id[0]) + ")\n");
}

TEST_F(InspectCheck, AnIdThatReappearsIsAProblem)
{
    // The particle vanishes from frame 3 but is back in frame 4.
    Frame f = readFrame(frame(3));
    std::vector<std::uint8_t> dead(f.particles.size(), 0);
    dead[5] = 1;
    const std::int64_t id = f.particles.id[5];
    f.particles.removeIf(dead);
    rewriteFrame(frame(3), f);
    expectOneProblem("c/smoke.0004.vdb:4: 1 reappearing id (first: id " + std::to_string(id) + ": ");
}

TEST_F(InspectCheck, AStaleTemporaryIsAWarning)
{
    std::ofstream(work() / "c" / ".smoke.0006.vdb.tmp-99999999") << "half a frame";
    const test::CommandResult r = windfx("inspect c --check");
    EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("\nc/.smoke.0006.vdb.tmp-99999999:6: warning: stale temporary of an interrupted write of "
                         "smoke.0006.vdb (pid 99999999 is no longer running); smoke.0006.vdb itself is absent\n"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("\n5 frames in 1 sequence, 0 problems, 1 warning\n"), std::string::npos) << r.out;
    const test::CommandResult json = windfx("inspect c --check --json");
    EXPECT_NE(json.out.find("\"warnings\":[{\"file\":\"c/.smoke.0006.vdb.tmp-99999999\",\"frame\":6,\"check\":"
                            "\"stale_temporary\","),
              std::string::npos)
        << json.out;
}

TEST_F(InspectCheck, PathsThatAreNoCacheAreBadUsage)
{
    for (const auto& [args, reason] : std::vector<std::pair<std::string, std::string>>{
             {"inspect nothing --check", "nothing: no such file or folder"},
             {"inspect notes.txt --check", "notes.txt: not a folder or a .vdb file"},
             {"inspect empty --check", "empty: no .vdb files in the folder"},
             {"inspect empty", "empty: no .vdb files in the folder"}}) {
        std::ofstream(work() / "notes.txt") << "x";
        fs::create_directories(work() / "empty");
        const test::CommandResult r = windfx(args);
        EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.out << r.err;
        EXPECT_EQ(r.err, "windfx: error: " + reason + "\n") << args;
    }
}

TEST_F(InspectCheck, InspectOfAFolderListsItsFiles)
{
    const test::CommandResult r = windfx("inspect good");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 6) << r.out;
    EXPECT_EQ(r.out.rfind("good/smoke.0001.vdb  frame 1  ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(" points  grids points  "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\n5 files in 1 sequence\n"), std::string::npos) << r.out;
    std::ofstream(work() / "good" / "smoke.0006.vdb") << "not a vdb";
    const test::CommandResult bad = windfx("inspect good --json");
    EXPECT_EQ(bad.exitCode, 1);
    EXPECT_NE(bad.out.find("{\"path\":\"good/smoke.0006.vdb\",\"frame\":6,\"error\":\"good/smoke.0006.vdb: not a "
                           "readable VDB file"),
              std::string::npos)
        << bad.out;
    const test::CommandResult help = windfx("inspect --help");
    EXPECT_NE(help.out.find("--check"), std::string::npos) << help.out;
}

}  // namespace
}  // namespace windfx
