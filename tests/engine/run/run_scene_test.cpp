#include "engine/run/run_scene.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/errors.h"
#include "engine/cache/state_file.h"
#include "engine/run/frame_outputs.h"
#include "engine/run/resume.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

class RunScene : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_run_scene_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    // The smoke preset, thinned, frames 1-6.
    RunSettings settings(const std::string& folder) const
    {
        RunSettings s;
        s.scene = loadScene("smoke");
        scaleParticleCount(s.scene, 0.1);
        s.scene.firstFrame = 1, s.scene.lastFrame = 6;
        s.pattern = (mDir / folder / "smoke.####.vdb").string();
        s.threads = 2;
        return s;
    }
    // A frame's bytes, OpenVDB's random UUID (36 characters at byte 21) blanked.
    static std::string frameBytes(const fs::path& p)
    {
        std::ifstream in(p, std::ios::binary);
        std::ostringstream s;
        s << in.rdbuf();
        std::string bytes = s.str();
        if (bytes.size() > 57) bytes.replace(21, 36, 36, '0');
        return bytes;
    }
    fs::path mDir;
};

TEST_F(RunScene, WritesEveryFrameAndReportsEachInTurn)
{
    std::vector<FrameDone> reported;
    std::int64_t announced = -1;
    RunObserver observer;
    observer.started = [&](std::int64_t frames) { announced = frames; };
    observer.frameDone = [&](const FrameDone& f) { reported.push_back(f); };
    const RunResult r = runScene(settings("a"), observer);
    EXPECT_EQ(announced, 6);
    ASSERT_EQ(reported.size(), 6u);
    for (std::size_t i = 0; i < reported.size(); ++i) {
        EXPECT_EQ(reported[i].frame, std::int64_t(i) + 1);
        EXPECT_EQ(reported[i].done, std::int64_t(i) + 1);
        EXPECT_EQ(reported[i].total, 6);
        EXPECT_NE(reported[i].steps.find("smoke:"), std::string::npos) << reported[i].steps;
    }
    EXPECT_GT(reported.back().particles, 0u);
    EXPECT_EQ(r.written, 6);
    EXPECT_FALSE(r.stopped);
    EXPECT_EQ(r.frame, 6);
    EXPECT_EQ(r.live, reported.back().particles);
    ASSERT_EQ(r.files.size(), 6u);
    for (int f = 1; f <= 6; ++f) {
        const fs::path frame = mDir / "a" / ("smoke.000" + std::to_string(f) + ".vdb");
        EXPECT_EQ(r.files[std::size_t(f) - 1], frame.string());
        EXPECT_TRUE(fs::is_regular_file(frame)) << frame;
    }
    EXPECT_TRUE(fs::is_regular_file(mDir / "a" / ".smoke.####.vdb.state")) << "the resume state";
}

// A stop between frames leaves whole frames and a state; the resumed run's frames are the bytes an
// uninterrupted run writes.
TEST_F(RunScene, StopsBetweenFramesAndResumesToTheSameBytes)
{
    runScene(settings("whole"));
    RunObserver stopAfterThree;
    int frames = 0;
    stopAfterThree.frameDone = [&](const FrameDone&) { ++frames; };
    stopAfterThree.stopRequested = [&] { return frames >= 3; };
    const RunResult first = runScene(settings("parts"), stopAfterThree);
    EXPECT_TRUE(first.stopped);
    EXPECT_EQ(first.frame, 3);
    EXPECT_EQ(first.written, 3);
    EXPECT_TRUE(fs::exists(mDir / "parts" / "smoke.0003.vdb"));
    EXPECT_FALSE(fs::exists(mDir / "parts" / "smoke.0004.vdb"));

    RunSettings again = settings("parts");
    again.resume = true;
    std::string note;
    RunObserver observer;
    observer.note = [&](const std::string& text) { note = text; };
    const RunResult second = runScene(again, observer);
    EXPECT_EQ(second.resumedAfter, 3);
    EXPECT_EQ(second.written, 3);
    EXPECT_NE(note.find("resuming after frame 3"), std::string::npos) << note;
    for (int f = 1; f <= 6; ++f) {
        const std::string name = "smoke.000" + std::to_string(f) + ".vdb";
        EXPECT_EQ(frameBytes(mDir / "parts" / name), frameBytes(mDir / "whole" / name)) << name;
    }

    // Resuming a complete run simulates nothing and says so.
    const RunResult third = runScene(again, observer);
    EXPECT_TRUE(third.alreadyComplete);
    EXPECT_EQ(third.written, 0);
    EXPECT_NE(note.find("nothing to resume"), std::string::npos) << note;
}

// A run whose saves are never due but at the first and last frames (a save costly next to its
// frames): a stop between saves still saves the state of the last frame written, and a resume
// from an older state, the frames after it already on disk, writes them again to the same bytes.
TEST_F(RunScene, TheStateIsSavedAtAStopAndAnOlderStateResumesToTheSameBytes)
{
    runScene(settings("whole"));
    RunSettings rare = settings("rare");
    rare.stateSaveRatio = 1e9;
    RunObserver stopAfterFour;
    int frames = 0;
    stopAfterFour.frameDone = [&](const FrameDone&) { ++frames; };
    stopAfterFour.stopRequested = [&] { return frames >= 4; };
    const RunResult stopped = runScene(rare, stopAfterFour);
    ASSERT_TRUE(stopped.stopped);
    const fs::path state = mDir / "rare" / ".smoke.####.vdb.state";
    const FrameOutputs outputs = [&] {
        FrameOutputs o;
        o.points = rare.pattern, o.state = state;
        return o;
    }();
    EXPECT_EQ(readStateFile(state, runFingerprint(rare.scene, outputs)).state.frame, 4)
        << "a stop saves the state of its last frame";

    // Frames 1-2 saved at frame 2 (a short run's last frame), then frames 3-6 on disk after it.
    RunSettings shortRun = settings("older");
    shortRun.scene.lastFrame = 2;
    runScene(shortRun);
    const fs::path olderState = mDir / "older" / ".smoke.####.vdb.state";
    std::string saved;
    {
        std::ifstream in(olderState, std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        saved = bytes.str();
    }
    ASSERT_FALSE(saved.empty());
    runScene(settings("older"));
    {
        std::ofstream out(olderState, std::ios::binary | std::ios::trunc);
        out << saved;
    }
    RunSettings resume = settings("older");
    resume.resume = true;
    const RunResult resumed = runScene(resume);
    EXPECT_EQ(resumed.resumedAfter, 2);
    EXPECT_EQ(resumed.written, 4);
    for (int f = 1; f <= 6; ++f) {
        const std::string name = "smoke.000" + std::to_string(f) + ".vdb";
        EXPECT_EQ(frameBytes(mDir / "older" / name), frameBytes(mDir / "whole" / name)) << name;
    }
}

// The schedule: the first and last frames always, then a save once ten times the last one's cost
// has passed since it ended.
TEST(StateSchedule, SavesAtTheEndsAndThenAfterTenTimesALastSavesCost)
{
    StateSchedule schedule;
    EXPECT_TRUE(schedule.due(1, 100, 0.0)) << "never saved";
    schedule.saved(0.5, 10.0);
    EXPECT_FALSE(schedule.due(2, 100, 10.1));
    EXPECT_FALSE(schedule.due(3, 100, 14.9));
    EXPECT_TRUE(schedule.due(4, 100, 15.0));
    EXPECT_TRUE(schedule.due(100, 100, 10.1)) << "the last frame";
    schedule.saved(0.01, 20.0);
    EXPECT_TRUE(schedule.due(5, 100, 20.1));
    StateSchedule everyFrame(0.0);
    everyFrame.saved(3.0, 1.0);
    EXPECT_TRUE(everyFrame.due(2, 100, 1.0));
}

TEST_F(RunScene, LowMemoryWritesTheSameBytes)
{
    runScene(settings("copy"));
    RunSettings lend = settings("lend");
    lend.lowMemory = true;
    runScene(lend);
    for (int f = 1; f <= 6; ++f) {
        const std::string name = "smoke.000" + std::to_string(f) + ".vdb";
        EXPECT_EQ(frameBytes(mDir / "lend" / name), frameBytes(mDir / "copy" / name)) << name;
    }
}

TEST_F(RunScene, BadSettingsAreRefusedBeforeAnyFileIsTouched)
{
    RunSettings noFrameNumber = settings("x");
    noFrameNumber.pattern = (mDir / "x" / "smoke.vdb").string();
    EXPECT_THROW(runScene(noFrameNumber), InputError);
    RunSettings tooManyShards = settings("y");
    tooManyShards.shard = Shard{0, 65};
    try {
        runScene(tooManyShards);
        ADD_FAILURE() << "65 shards of 64 cohorts were accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("cohorts = 64"), std::string::npos) << e.what();
    }
    RunSettings threads = settings("z");
    threads.threads = -1;
    EXPECT_THROW(runScene(threads), InputError);
    EXPECT_FALSE(fs::exists(mDir / "x"));
    EXPECT_FALSE(fs::exists(mDir / "y"));
    EXPECT_FALSE(fs::exists(mDir / "z"));
}

}  // namespace
}  // namespace windfx
