#include "engine/cache/cache_check.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/errors.h"
#include "emitters/births.h"
#include "engine/cache/frame_writer.h"
#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

constexpr double kFps = 24.0;

// Every problem, one per line, for failure messages.
std::string describe(const CacheCheckReport& r)
{
    std::ostringstream s;
    for (const CacheIssue& i : r.problems) s << "  " << i.describe() << " [" << i.check << "]\n";
    for (const CacheIssue& i : r.warnings) s << "  warning " << i.describe() << "\n";
    return s.str() + r.summary();
}

// A hand-made cache with known ids and ages: particle k (emitter 0, birth index k) is born in
// frame 1 + k / 4, 0.01 s before that frame's time, and ages 1/24 s per frame; particles
// 0 and 4 die after frame 2. So frames 1..4 hold 4, 8, 10 and 10 particles.
ParticleSet syntheticParticles(std::int64_t frame, bool turning = false)
{
    ParticleSet p(false, turning);
    for (std::int64_t k = 0; k < 12; ++k) {
        const std::int64_t born = 1 + k / 4;
        const bool dies = k % 4 == 0 && k < 8;
        if (frame < born || (dies && frame > 2)) continue;
        const std::size_t i = p.size();
        p.resize(i + 1);
        p.px[i] = 0.1f * float(k), p.py[i] = 0.05f * float(frame), p.pz[i] = 1.0f;
        p.vx[i] = 1.0f, p.vy[i] = 0.0f, p.vz[i] = 0.5f;
        p.age[i] = float(0.01 + double(frame - born) / kFps);
        p.life[i] = dies ? float(0.02 + 1.0 / kFps) : 10.0f;
        p.pscale[i] = 0.05f, p.cr[i] = p.cg[i] = p.cb[i] = 1.0f;
        p.id[i] = particleId(0, std::uint64_t(k));
        if (turning) p.qw[i] = 1.0f, p.qx[i] = p.qy[i] = p.qz[i] = 0.0f, p.wx[i] = p.wy[i] = p.wz[i] = 0.0f;
    }
    return p;
}

FrameMetadata syntheticMetadata(std::int64_t frame)
{
    return {frame, double(frame) / kFps, kFps, 7, "synthetic", "", {}};
}

using Mutation = std::function<void(std::int64_t frame, ParticleSet&, FrameMetadata&)>;

class CacheCheck : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_cache_check_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir / "c");
    }
    void TearDown() override { fs::remove_all(mDir); }

    fs::path frame(std::int64_t f) const
    {
        return mDir / "c" / ("a." + std::string(f < 10 ? "000" : "00") + std::to_string(f) + ".vdb");
    }
    // Writes frames 1..last, each changed by `mutate` before it is written.
    void writeSynthetic(std::int64_t last = 4, const Mutation& mutate = {}, bool turning = false)
    {
        for (std::int64_t f = 1; f <= last; ++f) {
            ParticleSet p = syntheticParticles(f, turning);
            FrameMetadata meta = syntheticMetadata(f);
            if (mutate) mutate(f, p, meta);
            writeFrame(frame(f), p, meta, CacheOptions{});
        }
    }
    // The report, which must hold exactly one problem, of this check.
    CacheIssue onlyProblem(const std::string& check)
    {
        const CacheCheckReport r = checkCache(mDir / "c");
        EXPECT_EQ(r.problems.size(), 1u) << describe(r);
        if (r.problems.empty()) return {};
        EXPECT_EQ(r.problems[0].check, check) << describe(r);
        return r.problems[0];
    }
    fs::path mDir;
};

TEST_F(CacheCheck, ASyntheticCachePasses)
{
    writeSynthetic();
    const CacheCheckReport r = checkCache(mDir / "c");
    EXPECT_TRUE(r.valid()) << describe(r);
    EXPECT_EQ(r.frames, 4u);
    ASSERT_EQ(r.sequences.size(), 1u);
    EXPECT_EQ(r.sequences[0].pattern, (mDir / "c" / "a.####.vdb").string());
    EXPECT_EQ(*r.sequences[0].first, 1);
    EXPECT_EQ(*r.sequences[0].last, 4);
    EXPECT_EQ(r.sequences[0].minPoints, 4u);
    EXPECT_EQ(r.sequences[0].maxPoints, 10u);
    EXPECT_EQ(r.summary(), "4 frames in 1 sequence, 0 problems");
}

// Two kinds, groups, collisions with the courtyard's building and the cache writer's own
// metadata, as `windfx run` writes them.
TEST_F(CacheCheck, ASimulatedCourtyardPasses)
{
    SceneDef scene = loadScene("courtyard");
    const double fps = scene.simulation.fps;
    const std::uint64_t seed = scene.simulation.seed;
    const CacheOptions options = scene.cache;
    Simulation sim(std::move(scene.simulation));
    for (std::int64_t f = 1; f <= 8; ++f) {
        sim.advanceFrame();
        writeFrame(frame(f), sim.captureState().particleSets(),
                   FrameMetadata{f, sim.time(), fps, seed, "courtyard", "", {}}, options);
    }
    const CacheCheckReport r = checkCache(mDir / "c");
    EXPECT_TRUE(r.valid()) << describe(r);
    EXPECT_GT(r.sequences[0].maxPoints, 1000u);
}

TEST_F(CacheCheck, AGapIsOneMissingFrameProblem)
{
    writeSynthetic(6);
    fs::remove(frame(3));
    fs::remove(frame(4));
    const CacheIssue p = onlyProblem("missing_frame");
    EXPECT_EQ(p.file, frame(3).string());
    EXPECT_EQ(*p.frame, 3);
    EXPECT_EQ(p.message, "missing frames 3-4 (2 frames)");
    fs::remove(frame(2));
    fs::rename(frame(5), frame(4));  // frames 1, 4 and 6: but frame 4's metadata says 5
    const CacheCheckReport r = checkCache(mDir / "c");
    ASSERT_GE(r.problems.size(), 3u) << describe(r);
    EXPECT_EQ(r.problems[0].message, "missing frames 2-3 (2 frames)");
    EXPECT_EQ(r.problems[1].message, "frame metadata 5 but the file name says 4") << describe(r);
}

TEST_F(CacheCheck, TwoFilesOfOneFrameAreAProblem)
{
    writeSynthetic(2);
    fs::copy_file(frame(2), mDir / "c" / "a.2.vdb");
    const CacheIssue p = onlyProblem("duplicate_frame");
    EXPECT_EQ(p.message, "frame 2 is also in a.0002.vdb");
}

TEST_F(CacheCheck, ATruncatedFileIsUnreadable)
{
    writeSynthetic();
    fs::resize_file(frame(3), fs::file_size(frame(3)) / 2);
    const CacheIssue p = onlyProblem("unreadable");
    EXPECT_EQ(p.file, frame(3).string());
    EXPECT_EQ(p.describe().rfind(frame(3).string() + ":3: not a readable VDB file", 0), 0u) << p.describe();
    std::ofstream(frame(2), std::ios::trunc) << "not a vdb";
    EXPECT_EQ(checkCache(mDir / "c").problems.size(), 2u);
}

TEST_F(CacheCheck, ANanVelocityIsNonFinite)
{
    writeSynthetic(4, [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
        if (f == 3) p.vy[2] = std::nanf("");
    });
    const CacheIssue p = onlyProblem("non_finite");
    EXPECT_EQ(*p.frame, 3);
    EXPECT_NE(p.message.find("1 non-finite value in v (first: id "), std::string::npos) << p.message;
}

TEST_F(CacheCheck, EveryFloatingPointAttributeIsChecked)
{
    writeSynthetic(
        3,
        [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
            if (f == 2) p.qx[0] = INFINITY, p.wz[1] = std::nanf(""), p.pscale[3] = std::nanf(""), p.cg[3] = INFINITY;
        },
        /*turning=*/true);
    const CacheCheckReport r = checkCache(mDir / "c");
    std::string found;
    for (const CacheIssue& i : r.problems) {
        EXPECT_EQ(i.check, "non_finite") << i.describe();
        found += i.message.substr(0, i.message.find(" (first")) + ";";
    }
    EXPECT_EQ(
        found,
        "1 non-finite value in Cd;1 non-finite value in orient;1 non-finite value in pscale;1 non-finite value in w;")
        << describe(r);
}

TEST_F(CacheCheck, FpsUnlikeTheFirstFrameIsOneProblem)
{
    writeSynthetic(4, [](std::int64_t f, ParticleSet&, FrameMetadata& m) {
        if (f == 3) m.fps = 30.0, m.time = 3.0 / 30.0;
    });
    // Ages keep to the first frame's fps, so only the metadata is wrong.
    const CacheIssue p = onlyProblem("metadata");
    EXPECT_EQ(p.describe(), frame(3).string() + ":3: fps 30 differs from 24 in a.0001.vdb");
}

TEST_F(CacheCheck, SeedAndPresetMustAgreeAndTimeMustBeFrameOverFps)
{
    writeSynthetic(4, [](std::int64_t f, ParticleSet&, FrameMetadata& m) {
        if (f == 2) m.seed = 8;
        if (f == 3) m.preset = "other";
        if (f == 4) m.time = 0.5;
    });
    const CacheCheckReport r = checkCache(mDir / "c");
    ASSERT_EQ(r.problems.size(), 3u) << describe(r);
    EXPECT_EQ(r.problems[0].message, "seed 8 differs from 7 in a.0001.vdb");
    EXPECT_EQ(r.problems[1].message, "preset other differs from synthetic in a.0001.vdb");
    EXPECT_EQ(r.problems[2].message, "time 0.5 s is not frame / fps = 0.166666667 s");
}

TEST_F(CacheCheck, ADuplicateIdIsAProblem)
{
    writeSynthetic(4, [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
        if (f == 4) p.id[5] = p.id[4], p.age[5] = p.age[4];
    });
    const CacheIssue p = onlyProblem("duplicate_id");
    EXPECT_EQ(*p.frame, 4);
    EXPECT_NE(p.message.find("1 duplicate id (first: id "), std::string::npos) << p.message;
}

TEST_F(CacheCheck, AnIdThatVanishedMustNotReappear)
{
    // Particle 5 is missing from frame 3 only: a death, then a resurrection in frame 4.
    writeSynthetic(4, [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
        if (f != 3) return;
        std::vector<std::uint8_t> dead(p.size(), 0);
        for (std::size_t i = 0; i < p.size(); ++i) dead[i] = p.id[i] == particleId(0, 5);
        p.removeIf(dead);
    });
    const CacheIssue p = onlyProblem("reappearing_id");
    EXPECT_EQ(*p.frame, 4);
    EXPECT_EQ(p.message, "1 reappearing id (first: id 5: emitter 0, birth 5, absent from frame 3)");
}

TEST_F(CacheCheck, ASurvivorsAgeGrowsByTheFrameTime)
{
    writeSynthetic(4, [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
        if (f == 4) p.age[1] -= float(1.0 / kFps);  // did not age since frame 3
    });
    const CacheIssue p = onlyProblem("age_step");
    EXPECT_NE(p.message.find("1 survivor whose age did not grow by 0.0416666667 s since frame 3"), std::string::npos)
        << p.message;
}

TEST_F(CacheCheck, AMissingFrameWidensTheExpectedAgeStep)
{
    writeSynthetic(5);
    fs::remove(frame(3));
    const CacheIssue p = onlyProblem("missing_frame");  // ages from frame 2 to 4 grew by 2/24 s: fine
    EXPECT_EQ(*p.frame, 3);
}

TEST_F(CacheCheck, ANewIdCannotBeOlderThanTheFrameGap)
{
    writeSynthetic(4, [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
        if (f == 3)
            for (std::size_t i = 0; i < p.size(); ++i)
                if (p.id[i] >= particleId(0, 8)) p.age[i] += 0.5f, p.life[i] += 1.0f;
        if (f == 4)
            for (std::size_t i = 0; i < p.size(); ++i)
                if (p.id[i] >= particleId(0, 8)) p.age[i] += 0.5f, p.life[i] += 1.0f;
    });
    const CacheIssue p = onlyProblem("newborn_age");
    EXPECT_EQ(*p.frame, 3);
    EXPECT_NE(p.message.find("4 new ids older than the 0.0416666667 s since frame 2"), std::string::npos) << p.message;
}

TEST_F(CacheCheck, AgeMustNotExceedLife)
{
    writeSynthetic(4, [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
        if (f == 2) p.life[0] = 0.001f;
    });
    const CacheIssue p = onlyProblem("age_range");
    EXPECT_NE(p.message.find("1 point with age outside [0, life] (first: id 0, age "), std::string::npos) << p.message;
}

void writeGrids(const fs::path& path, const openvdb::GridPtrVec& grids, std::int64_t frame)
{
    openvdb::MetaMap meta;
    meta.insertMeta("frame", openvdb::Int64Metadata(frame));
    meta.insertMeta("time", openvdb::DoubleMetadata(double(frame) / kFps));
    meta.insertMeta("fps", openvdb::DoubleMetadata(kFps));
    openvdb::io::File file(path.string());
    file.write(grids, meta);
    file.close();
}

TEST_F(CacheCheck, DensityAndVelocityGridsAreChecked)
{
    openvdb::initialize();
    auto grids = [](float density, float speed) {
        auto fog = openvdb::FloatGrid::create(0.0f);
        fog->setName("density");
        fog->tree().setValue(openvdb::Coord(1, 2, 3), density);
        auto vel = openvdb::Vec3SGrid::create();
        vel->setName("vel");
        vel->tree().setValue(openvdb::Coord(0, 0, 0), openvdb::Vec3s(speed, 0, 0));
        return openvdb::GridPtrVec{fog, vel};
    };
    for (std::int64_t f = 1; f <= 3; ++f)
        writeGrids(mDir / "c" / ("wind." + std::to_string(f) + ".vdb"), grids(0.5f, 1), f);
    const CacheCheckReport good = checkCache(mDir / "c");
    EXPECT_TRUE(good.valid()) << describe(good) << ": a sequence without points holds volumes";
    ASSERT_EQ(good.sequences.size(), 1u);
    EXPECT_FALSE(good.sequences[0].points);
    EXPECT_EQ(good.sequences[0].grids, (std::vector<std::string>{"density", "vel"}));

    writeGrids(mDir / "c" / "wind.2.vdb", grids(-0.25f, std::nanf("")), 2);
    const CacheCheckReport bad = checkCache(mDir / "c");
    ASSERT_EQ(bad.problems.size(), 2u) << describe(bad);
    EXPECT_EQ(bad.problems[0].check, "negative_density");
    EXPECT_EQ(bad.problems[0].message, "grid density: 1 negative value (first: -0.25 at voxel [1, 2, 3])");
    EXPECT_EQ(bad.problems[1].check, "non_finite");
    EXPECT_EQ(bad.problems[1].message, "grid vel: 1 non-finite value (first: voxel [0, 0, 0])");
}

TEST_F(CacheCheck, AFrameWithoutPointsInAPointSequence)
{
    writeSynthetic(3);
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    writeGrids(frame(2), {vel}, 2);
    const CacheCheckReport r = checkCache(mDir / "c");
    ASSERT_EQ(r.problems.size(), 2u) << describe(r);
    EXPECT_EQ(r.problems[0].describe(),
              frame(2).string() + ":2: no seed, preset, up_axis, windfx_version metadata, which a.0001.vdb has");
    EXPECT_EQ(r.problems[1].describe(), frame(2).string() + ":2: no PointDataGrid \"points\"");
}

TEST_F(CacheCheck, AStaleTemporaryIsAWarningNotAProblem)
{
    writeSynthetic(3);
    // No pid reaches 10⁸ (Linux's pid_max is at most 2²²): this writer is surely gone.
    std::ofstream(mDir / "c" / ".a.0004.vdb.tmp-99999999") << "half a frame";
    const CacheCheckReport r = checkCache(mDir / "c");
    EXPECT_TRUE(r.valid()) << describe(r);
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_EQ(r.warnings[0].check, "stale_temporary");
    EXPECT_EQ(r.warnings[0].describe(),
              (mDir / "c" / ".a.0004.vdb.tmp-99999999").string() +
                  ":4: stale temporary of an interrupted write of a.0004.vdb (pid 99999999 is no longer running); "
                  "a.0004.vdb itself is absent");
    EXPECT_EQ(r.summary(), "3 frames in 1 sequence, 0 problems, 1 warning");
}

TEST_F(CacheCheck, OneFileIsASequenceOfOne)
{
    writeSynthetic(2, [](std::int64_t f, ParticleSet& p, FrameMetadata&) {
        if (f == 2) p.vx[0] = INFINITY;
    });
    std::ofstream(mDir / "c" / ".a.0002.vdb.tmp-99999999") << "x";
    std::ofstream(mDir / "c" / ".a.0001.vdb.tmp-99999999") << "x";
    const CacheCheckReport one = checkCache(frame(1));
    EXPECT_TRUE(one.valid()) << describe(one);
    EXPECT_EQ(one.frames, 1u);
    const CacheCheckReport two = checkCache(frame(2));
    ASSERT_EQ(two.problems.size(), 1u) << describe(two);
    EXPECT_EQ(two.problems[0].check, "non_finite");
    ASSERT_EQ(two.warnings.size(), 1u) << "only the file's own temporary";
    EXPECT_NE(two.warnings[0].file.find(".a.0002.vdb.tmp-"), std::string::npos);
}

TEST_F(CacheCheck, PathsThatAreNoCacheAreInputErrors)
{
    EXPECT_THROW(checkCache(mDir / "missing"), InputError);
    EXPECT_THROW(checkCache(mDir / "c"), InputError) << "an empty folder";
    std::ofstream(mDir / "c" / "notes.txt") << "x";
    EXPECT_THROW(checkCache(mDir / "c" / "notes.txt"), InputError);
    EXPECT_THROW(checkCache(mDir / "c"), InputError) << "a folder without .vdb files";
}

}  // namespace
}  // namespace windfx
