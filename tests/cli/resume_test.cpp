// A real `windfx run` killed (SIGKILL at random moments), interrupted (SIGINT, SIGTERM, twice),
// or stopped by a full disk (a file-size limit), then resumed with --resume: the cache must end
// up byte for byte what an uninterrupted run writes (OpenVDB's per-file UUID aside), and at every
// moment hold only whole frames.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <regex>
#include <thread>

#include "tests/cli/cli_runner.h"

namespace windfx::test {
namespace {

namespace fs = std::filesystem;

// The storm preset (smoke, dust with Brownian kicks, leaves), small enough for many trials.
const std::vector<std::string> kRun = {"run",   "storm",        "--particle-scale", "0.15", "--frames", "1-40",
                                       "--out", "c/s.####.vdb", "--threads",        "2",    "--quiet"};

std::string withoutUuid(std::string bytes)
{
    static const std::regex uuid("[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}");
    std::smatch match;
    if (std::regex_search(bytes, match, uuid)) bytes.replace(match.position(0), match.length(0), 36, '0');
    return bytes;
}

class Resume : public WorkFolderTest {
protected:
    // Starts windfx in the work folder with stderr to err.txt; `fileSizeLimit` bytes caps every file.
    pid_t start(std::vector<std::string> args, rlim_t fileSizeLimit = RLIM_INFINITY)
    {
        std::fflush(nullptr);
        const pid_t pid = ::fork();
        if (pid == 0) {
            if (::chdir(work().c_str()) != 0) ::_exit(120);
            std::FILE* err = std::fopen((mDir / "err.txt").c_str(), "w");
            if (!err || !std::freopen("/dev/null", "w", stdout)) ::_exit(121);
            ::dup2(::fileno(err), STDERR_FILENO);
            if (fileSizeLimit != RLIM_INFINITY) {
                const rlimit limit{fileSizeLimit, fileSizeLimit};
                ::setrlimit(RLIMIT_FSIZE, &limit);
            }
            std::vector<char*> argv{const_cast<char*>(WINDFX_BINARY)};
            for (std::string& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(WINDFX_BINARY, argv.data());
            ::_exit(122);
        }
        return pid;
    }
    static int wait(pid_t pid)
    {
        int status = 0;
        ::waitpid(pid, &status, 0);
        return status;
    }
    static std::vector<std::string> withResume(std::vector<std::string> args)
    {
        args.push_back("--resume");
        return args;
    }
    std::string err() const { return fileContents(mDir / "err.txt"); }

    // Every file name in c/, sorted.
    std::vector<std::string> cacheFiles(const fs::path& folder) const
    {
        std::vector<std::string> names;
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(folder, ec)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }
    // The reference: the same command, never interrupted, in ref/.
    void writeReference()
    {
        fs::create_directories(mDir / "ref");
        std::string line = "cd '" + (mDir / "ref").string() + "' && '" WINDFX_BINARY "'";
        for (const std::string& a : kRun) line += " " + a;
        ASSERT_EQ(std::system(line.c_str()), 0);
        ASSERT_EQ(cacheFiles(mDir / "ref" / "c").size(), 41u);  // 40 frames and the state
    }
    void expectSameAsReference()
    {
        const std::vector<std::string> names = cacheFiles(work() / "c");
        EXPECT_EQ(names, cacheFiles(mDir / "ref" / "c"));
        for (const std::string& name : names) {
            if (name.ends_with(".state")) continue;  // holds the fingerprint of the same command
            EXPECT_TRUE(withoutUuid(fileContents(work() / "c" / name)) ==
                        withoutUuid(fileContents(mDir / "ref" / "c" / name)))
                << name << " differs from the uninterrupted run";
        }
        EXPECT_EQ(fileContents(work() / "c" / ".s.####.vdb.state"),
                  fileContents(mDir / "ref" / "c" / ".s.####.vdb.state"));
    }
    // Whatever stopped the run, the visible frames are whole: the cache check reads every one.
    void expectOnlyWholeFrames()
    {
        std::size_t frames = 0;
        for (const std::string& name : cacheFiles(work() / "c")) frames += name.ends_with(".vdb") && name[0] != '.';
        if (frames == 0) return;
        const CommandResult check = windfx("inspect c --check");
        EXPECT_EQ(check.exitCode, 0) << check.out << check.err;
    }
    static bool anyTemporary(const std::vector<std::string>& names)
    {
        return std::any_of(names.begin(), names.end(),
                           [](const std::string& n) { return n.find(".tmp-") != std::string::npos; });
    }
    void waitForFile(const fs::path& path)
    {
        for (int i = 0; i < 3000 && !fs::exists(path); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        ASSERT_TRUE(fs::exists(path)) << path;
    }
};

TEST_F(Resume, KilledAtRandomMomentsAndResumedGivesTheUninterruptedFrames)
{
    const auto begin = std::chrono::steady_clock::now();
    writeReference();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    const unsigned seed = std::random_device{}();
    std::mt19937 random(seed);
    SCOPED_TRACE("random seed " + std::to_string(seed) + ", uninterrupted run " + std::to_string(seconds) + " s");
    for (int trial = 0; trial < 4; ++trial) {
        fs::remove_all(work() / "c");
        // One to three kills per trial, each at a random moment of what is left, then a resume to the end.
        const int kills = 1 + int(random() % 3);
        for (int k = 0; k < kills; ++k) {
            const pid_t pid = start(k == 0 ? kRun : withResume(kRun));
            const double at = std::uniform_real_distribution<double>(0.02, 0.9)(random) * seconds;
            std::this_thread::sleep_for(std::chrono::duration<double>(at));
            ::kill(pid, SIGKILL);
            wait(pid);
            SCOPED_TRACE("trial " + std::to_string(trial) + ", kill " + std::to_string(k) + " after " +
                         std::to_string(at) + " s");
            expectOnlyWholeFrames();
        }
        const int status = wait(start(withResume(kRun)));
        ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << err();
        EXPECT_FALSE(anyTemporary(cacheFiles(work() / "c"))) << "a resumed run clears the killed run's temporaries";
        expectSameAsReference();
    }
}

TEST_F(Resume, SigintAndSigtermStopAfterAWholeFrameAndTheRunResumes)
{
    writeReference();
    for (const int signal : {SIGINT, SIGTERM}) {
        SCOPED_TRACE(signal == SIGINT ? "SIGINT" : "SIGTERM");
        fs::remove_all(work() / "c");
        const pid_t pid = start(kRun);
        waitForFile(work() / "c" / "s.0003.vdb");
        ::kill(pid, signal);
        const int status = wait(pid);
        ASSERT_TRUE(WIFEXITED(status)) << "the run must stop by itself, not die of the signal";
        EXPECT_EQ(WEXITSTATUS(status), 128 + signal);
        const std::string message = err();
        EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
        EXPECT_EQ(message.rfind("windfx: error: stopped by ", 0), 0u) << message;
        EXPECT_NE(message.find("--resume"), std::string::npos) << message;
        const std::vector<std::string> names = cacheFiles(work() / "c");
        EXPECT_FALSE(anyTemporary(names));
        EXPECT_LT(names.size(), 41u) << "stopped before the end";
        expectOnlyWholeFrames();
        const int resumed = wait(start(withResume(kRun)));
        ASSERT_TRUE(WIFEXITED(resumed) && WEXITSTATUS(resumed) == 0) << err();
        expectSameAsReference();
    }
}

TEST_F(Resume, ASecondSignalStopsAtOnceAndLeavesNoTemporary)
{
    const pid_t pid = start(kRun);
    waitForFile(work() / "c" / "s.0002.vdb");
    ::kill(pid, SIGTERM);
    ::kill(pid, SIGTERM);
    const int status = wait(pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
    EXPECT_FALSE(anyTemporary(cacheFiles(work() / "c")));
    expectOnlyWholeFrames();
}

// A file-size limit stands in for a full disk: every write beyond it fails with EFBIG.
TEST_F(Resume, AFullDiskStopsWithAClearErrorKeepsTheWholeFramesAndResumes)
{
    writeReference();
    const int status = wait(start(kRun, 120 * 1024));
    ASSERT_TRUE(WIFEXITED(status)) << "killed by SIGXFSZ instead of reporting the full disk";
    EXPECT_EQ(WEXITSTATUS(status), 1);
    const std::string message = err();
    EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
    EXPECT_EQ(message.rfind("windfx: error: c/", 0), 0u) << message;
    EXPECT_NE(message.find("cannot write: File too large"), std::string::npos) << message;
    EXPECT_NE(message.find("--resume"), std::string::npos) << message;
    const std::vector<std::string> names = cacheFiles(work() / "c");
    EXPECT_FALSE(anyTemporary(names));
    EXPECT_GE(names.size(), 3u) << "the frames that fitted are kept";
    EXPECT_LT(names.size(), 41u);
    expectOnlyWholeFrames();
    const int resumed = wait(start(withResume(kRun)));
    ASSERT_TRUE(WIFEXITED(resumed) && WEXITSTATUS(resumed) == 0) << err();
    expectSameAsReference();
}

// The density and wind grids are frame files too: a killed run resumes them, and the state is only
// written once all of a frame's files are.
TEST_F(Resume, TheDensityAndWindGridsResumeWithThePoints)
{
    const std::vector<std::string> run = {"run",   "smoke",        "--particle-scale", "0.2",    "--frames", "1-12",
                                          "--out", "c/s.####.vdb", "--density",        "--wind", "--quiet"};
    fs::create_directories(mDir / "ref");
    std::string line = "cd '" + (mDir / "ref").string() + "' && '" WINDFX_BINARY "'";
    for (const std::string& a : run) line += " " + a;
    ASSERT_EQ(std::system(line.c_str()), 0);
    EXPECT_EQ(cacheFiles(mDir / "ref" / "c").size(), 37u);  // 12 frames of three files, and the state

    const pid_t pid = start(run);
    waitForFile(work() / "c" / "s_wind.0004.vdb");
    ::kill(pid, SIGKILL);
    wait(pid);
    expectOnlyWholeFrames();
    const CommandResult changed = windfx("run smoke --particle-scale 0.2 --frames 1-12 --out c/s.####.vdb --resume");
    EXPECT_EQ(changed.exitCode, 2) << "the same run without --density --wind is another command";
    const int status = wait(start(withResume(run)));
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << err();
    expectSameAsReference();
}

TEST_F(Resume, ADifferentCommandIsRefusedAndACompleteCacheIsLeftAlone)
{
    const CommandResult first = windfx("run smoke --frames 1-4 --particle-scale 0.1 --quiet");
    ASSERT_EQ(first.exitCode, 0) << first.err;
    const std::string frame4 = fileContents(work() / "cache" / "smoke.0004.vdb");

    const CommandResult otherSeed = windfx("run smoke --frames 1-4 --particle-scale 0.1 --seed 9 --resume --quiet");
    EXPECT_EQ(otherSeed.exitCode, 2);
    EXPECT_NE(otherSeed.err.find("different command"), std::string::npos) << otherSeed.err;
    const CommandResult otherScale = windfx("run smoke --frames 1-4 --particle-scale 0.2 --resume --quiet");
    EXPECT_EQ(otherScale.exitCode, 2) << otherScale.err;

    const CommandResult complete = windfx("run smoke --frames 1-4 --particle-scale 0.1 --resume");
    EXPECT_EQ(complete.exitCode, 0) << complete.err;
    EXPECT_NE(complete.err.find("nothing to resume"), std::string::npos) << complete.err;
    EXPECT_EQ(fileContents(work() / "cache" / "smoke.0004.vdb"), frame4) << "a complete cache is not rewritten";

    // Resuming with a later last frame extends the shot; the new frames are the long run's.
    const CommandResult longer = windfx("run smoke --frames 1-8 --particle-scale 0.1 --resume --quiet");
    ASSERT_EQ(longer.exitCode, 0) << longer.err;
    const CommandResult straight = windfx("run smoke --frames 1-8 --particle-scale 0.1 --out straight/s.####.vdb -q");
    ASSERT_EQ(straight.exitCode, 0) << straight.err;
    for (int f = 5; f <= 8; ++f) {
        const std::string n = std::to_string(f);
        EXPECT_TRUE(withoutUuid(fileContents(work() / "cache" / ("smoke.000" + n + ".vdb"))) ==
                    withoutUuid(fileContents(work() / "straight" / ("s.000" + n + ".vdb"))))
            << "frame " << f;
    }

    // A frame the state claims but that is gone: refused, not silently skipped.
    fs::remove(work() / "cache" / "smoke.0002.vdb");
    const CommandResult missing = windfx("run smoke --frames 1-12 --particle-scale 0.1 --resume --quiet");
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("smoke.0002.vdb: missing"), std::string::npos) << missing.err;

    // A corrupt state: refused with its name.
    std::ofstream(work() / "cache" / ".smoke.####.vdb.state", std::ios::app) << "junk";
    const CommandResult corrupt = windfx("run smoke --frames 1-12 --particle-scale 0.1 --resume --quiet");
    EXPECT_EQ(corrupt.exitCode, 2);
    EXPECT_NE(corrupt.err.find(".smoke.####.vdb.state: the resume state is corrupt"), std::string::npos) << corrupt.err;
}

// The state vouches for the frames its own run wrote and nothing else: a resume that begins
// earlier (frames another command may have left), or after a gap, is refused; one that begins
// later keeps the state's first frame.
TEST_F(Resume, OnlyTheFramesTheSavedRunWroteAreTrusted)
{
    const CommandResult first = windfx("run smoke --frames 3-5 --particle-scale 0.1 --quiet");
    ASSERT_EQ(first.exitCode, 0) << first.err;
    for (const char* name : {"smoke.0001.vdb", "smoke.0002.vdb"})  // as if left by another command
        fs::copy_file(work() / "cache" / "smoke.0003.vdb", work() / "cache" / name);

    const CommandResult earlier = windfx("run smoke --frames 1-8 --particle-scale 0.1 --resume --quiet");
    EXPECT_EQ(earlier.exitCode, 2);
    EXPECT_NE(earlier.err.find("continues frames 3-5"), std::string::npos) << earlier.err;
    const CommandResult gap = windfx("run smoke --frames 7-8 --particle-scale 0.1 --resume --quiet");
    EXPECT_EQ(gap.exitCode, 2);
    EXPECT_NE(gap.err.find("first frame in 3-6"), std::string::npos) << gap.err;
    EXPECT_FALSE(fs::exists(work() / "cache" / "smoke.0006.vdb")) << "a refused resume writes nothing";

    const CommandResult later = windfx("run smoke --frames 4-6 --particle-scale 0.1 --resume --quiet");
    ASSERT_EQ(later.exitCode, 0) << later.err;
    EXPECT_TRUE(fs::exists(work() / "cache" / "smoke.0006.vdb"));
    fs::remove(work() / "cache" / "smoke.0003.vdb");  // still the state's first frame: now missing
    const CommandResult missing = windfx("run smoke --frames 4-8 --particle-scale 0.1 --resume --quiet");
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("smoke.0003.vdb: missing"), std::string::npos) << missing.err;
}

TEST_F(Resume, WithNothingToResumeTheRunStartsAtTheBeginning)
{
    const CommandResult r = windfx("run smoke --frames 1-3 --particle-scale 0.1 --resume");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("nothing to resume"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(work() / "cache" / "smoke.0003.vdb"));
}

}  // namespace
}  // namespace windfx::test
