// A render-farm node must never hang, swap or crash on a damaged cache. Real files written by the
// product — point frames (with leaves' orient and w), density and wind grids, a shard's part
// files, a level set — are damaged by a seeded sweep of mutations (bit flips, most of them in the
// headers and trees where sizes and counts live; cuts; runs of one byte written over), and every
// command that reads a .vdb is run on each: inspect, inspect --check, preview, merge, and runs of
// presets whose obstacle and emitter are the damaged level set. Each must end by itself within 2 s
// and 256 MB beyond the file's size, with exit 0 (the damage changed only values), 2 and one line
// naming the file (1 and the problem for --check), and write nothing when it refuses. The time and
// the peak memory of each process are measured by the kernel (wait4).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

struct Measured {
    int exitCode = -1;  // -1: killed by a signal
    int signal = 0;
    double seconds = 0.0;
    long peakKilobytes = 0;
    std::string err;
};

// Runs the binary with `args` in `folder`, stdout and stderr to files, and measures it.
Measured measure(const fs::path& folder, const std::vector<std::string>& args)
{
    const fs::path out = folder / "stdout.txt", err = folder / "stderr.txt";
    std::vector<std::string> all{WINDFX_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const auto start = std::chrono::steady_clock::now();
    const pid_t child = ::fork();
    if (child == 0) {
        if (::chdir(folder.c_str()) != 0) ::_exit(127);
        if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) ::_exit(127);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    Measured m;
    int status = 0;
    rusage usage{};
    ::wait4(child, &status, 0, &usage);
    m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    m.peakKilobytes = usage.ru_maxrss;
    if (WIFEXITED(status)) m.exitCode = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) m.signal = WTERMSIG(status);
    m.err = test::fileContents(err);
    return m;
}

std::string readBytes(const fs::path& p) { return test::fileContents(p); }

void writeBytes(const fs::path& p, const std::string& bytes)
{
    std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
}

// The damage: most flips land in the first 16 KB (header, metadata, tree topology, descriptors);
// the rest anywhere, as do cuts and overwritten runs.
std::string damaged(const std::string& bytes, std::mt19937_64& rng, std::string& how)
{
    std::string b = bytes;
    auto at = [&](std::size_t limit) { return std::uniform_int_distribution<std::size_t>(0, limit - 1)(rng); };
    switch (at(8)) {
        case 0: {
            const std::size_t cut = at(b.size());
            b.resize(cut);
            how = "cut at byte " + std::to_string(cut);
            break;
        }
        case 1: {
            const std::size_t i = at(b.size()), n = 1 + at(64);
            const char v = static_cast<char>(at(256));
            for (std::size_t k = i; k < std::min(b.size(), i + n); ++k) b[k] = v;
            how = std::to_string(n) + " bytes of " + std::to_string(int(static_cast<unsigned char>(v))) +
                  " written at byte " + std::to_string(i);
            break;
        }
        default: {
            const std::size_t flips = 1 + at(4);
            how = "bits flipped at";
            for (std::size_t f = 0; f < flips; ++f) {
                const std::size_t i = at(4) == 0 ? at(b.size()) : at(std::min<std::size_t>(b.size(), 16384));
                const int bit = static_cast<int>(at(8));
                b[i] = static_cast<char>(b[i] ^ (1 << bit));
                how += " " + std::to_string(i) + ":" + std::to_string(bit);
            }
        }
    }
    return b;
}

class DamagedFiles : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        sDir = fs::temp_directory_path() / ("windfx_damaged_files_" + std::to_string(::getpid()));
        fs::remove_all(sDir);
        fs::create_directories(sDir / "made");
        const fs::path made = sDir / "made";
        // Real frames, through the product.
        ASSERT_EQ(measure(made, {"run", "leaves", "--frames", "1-3", "--out", "leaves.####.vdb", "--wind", "--density",
                                 "--quiet"})
                      .exitCode,
                  0);
        ASSERT_EQ(measure(made, {"run", "storm", "--frames", "1-4", "--out", "storm.####.vdb", "--quiet"}).exitCode, 0);
        for (const char* shard : {"0/2", "1/2"})
            ASSERT_EQ(measure(made, {"run", "smoke", "--frames", "1-2", "--shard", shard, "--out", "parts.####.vdb",
                                     "--quiet"})
                          .exitCode,
                      0);
        // A level set, as another tool writes one.
        openvdb::initialize();
        auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.6f, openvdb::Vec3f(0, 0, 1), 0.05f);
        sphere->setName("rock");
        openvdb::io::File((made / "rock.vdb").string()).write({sphere});
    }
    static void TearDownTestSuite() { fs::remove_all(sDir); }

    // A fresh case folder holding `files` from the made ones.
    static fs::path caseFolder(const std::string& name)
    {
        const fs::path folder = sDir / name;
        fs::remove_all(folder);
        fs::create_directories(folder);
        return folder;
    }

    struct Worst {
        double seconds = 0.0;
        long kilobytesBeyondFile = 0;
        int cases = 0, refused = 0;
    };

    // Checks one run on a damaged file of `bytes` bytes: bounded, exit as allowed, one line.
    static void expectBounded(const Measured& m, std::uintmax_t bytes, std::initializer_list<int> allowed,
                              const std::string& what, Worst& worst)
    {
        const long beyond = m.peakKilobytes - static_cast<long>(bytes / 1024);
        worst.seconds = std::max(worst.seconds, m.seconds);
        worst.kilobytesBeyondFile = std::max(worst.kilobytesBeyondFile, beyond);
        ++worst.cases;
        EXPECT_EQ(m.signal, 0) << what << ": killed by signal " << m.signal << "\n" << m.err;
        EXPECT_NE(std::find(allowed.begin(), allowed.end(), m.exitCode), allowed.end())
            << what << ": exit " << m.exitCode << "\n"
            << m.err;
        EXPECT_LE(m.seconds, 2.0) << what << ": " << m.seconds << " s";
        EXPECT_LE(beyond, 256L * 1024) << what << ": " << m.peakKilobytes / 1024 << " MB at peak";
        if (m.exitCode == 2) {
            ++worst.refused;
            EXPECT_EQ(std::count(m.err.begin(), m.err.end(), '\n'), 1) << what << ": not one line:\n" << m.err;
            EXPECT_EQ(m.err.rfind("windfx: error: ", 0), 0u) << what << ":\n" << m.err;
        }
    }

    static void report(const char* sweep, const Worst& w)
    {
        std::printf(
            "%s: %d runs on damaged files, %d refused with exit 2; the slowest %.3f s, the most memory "
            "%ld KB beyond the file\n",
            sweep, w.cases, w.refused, w.seconds, w.kilobytesBeyondFile);
    }

    static fs::path sDir;
};

fs::path DamagedFiles::sDir;

// inspect, inspect --check and preview on damaged point frames, density and wind grids.
TEST_F(DamagedFiles, FramesAndGridsAreRefusedInBoundedTimeAndMemory)
{
    const std::vector<std::string> sources{"leaves.0003.vdb", "storm.0004.vdb", "leaves_density.0002.vdb",
                                           "leaves_wind.0001.vdb"};
    std::mt19937_64 rng(2112);
    Worst worst;
    for (int k = 0; k < 48; ++k) {
        const std::string source = sources[std::size_t(k) % sources.size()];
        const std::string original = readBytes(sDir / "made" / source);
        std::string how;
        const std::string bytes = damaged(original, rng, how);
        const fs::path folder = caseFolder("frame" + std::to_string(k));
        // The damaged frame keeps its name, so --check reads it as the sequence's one frame.
        writeBytes(folder / source, bytes);
        const std::string what = source + " with " + how;
        expectBounded(measure(folder, {"inspect", source}), bytes.size(), {0, 2}, "inspect " + what, worst);
        expectBounded(measure(folder, {"inspect", ".", "--check"}), bytes.size(), {0, 1}, "--check " + what, worst);
        if (source.find('_') == std::string::npos) {
            const Measured m = measure(folder, {"preview", source, "--out", "p.png", "--size", "64x64", "--quiet"});
            expectBounded(m, bytes.size(), {0, 2}, "preview " + what, worst);
            if (m.exitCode != 0) {
                EXPECT_FALSE(fs::exists(folder / "p.png")) << "preview " << what << " wrote a picture";
            }
        }
    }
    report("frames", worst);
    EXPECT_GT(worst.refused, 20) << "the sweep must mostly hit what a reader has to refuse";
}

// merge on a damaged part: refused, and no merged frame written.
TEST_F(DamagedFiles, APartIsRefusedByTheMergeAndNoFrameIsWritten)
{
    std::mt19937_64 rng(77);
    Worst worst;
    for (int k = 0; k < 24; ++k) {
        const fs::path folder = caseFolder("merge" + std::to_string(k));
        const std::string damagedPart = k % 2 ? "parts.0002.part-1-of-2.vdb" : "parts.0002.part-0-of-2.vdb";
        for (const char* part : {"parts.0002.part-0-of-2.vdb", "parts.0002.part-1-of-2.vdb"})
            fs::copy_file(sDir / "made" / part, folder / part);
        std::string how;
        const std::string bytes = damaged(readBytes(sDir / "made" / damagedPart), rng, how);
        writeBytes(folder / damagedPart, bytes);
        const Measured m = measure(folder, {"merge", "parts.####.vdb", "--frames", "2", "--quiet"});
        expectBounded(m, bytes.size(), {0, 2}, "merge of " + damagedPart + " with " + how, worst);
        if (m.exitCode == 2) {
            EXPECT_FALSE(fs::exists(folder / "parts.0002.vdb")) << how;
        }
    }
    report("parts", worst);
}

// A damaged level set named by a preset's obstacle or emitter: refused at the key that named it.
TEST_F(DamagedFiles, ALevelSetObstacleOrEmitterIsRefusedAtItsKey)
{
    std::mt19937_64 rng(5);
    Worst worst;
    const std::string original = readBytes(sDir / "made" / "rock.vdb");
    for (int k = 0; k < 24; ++k) {
        const fs::path folder = caseFolder("level_set" + std::to_string(k));
        std::string how;
        const std::string bytes = damaged(original, rng, how);
        writeBytes(folder / "rock.vdb", bytes);
        const bool obstacle = k % 2 == 0;
        std::ofstream(folder / "scene.toml")
            << "[scene]\nframes = [1, 1]\n"
            << (obstacle ? "[[wind.obstacle]]\nshape = \"level_set\"\nfile = \"rock.vdb\"\n"
                         : "[[emitter]]\nshape = \"level_set\"\nfile = \"rock.vdb\"\nrate = 10\n");
        const Measured m = measure(folder, {"run", "scene.toml", "--out", "out/s.####.vdb", "--quiet"});
        expectBounded(m, bytes.size(), {0, 2}, (obstacle ? "obstacle " : "emitter ") + how, worst);
        if (m.exitCode == 2) {
            EXPECT_NE(m.err.find("rock.vdb"), std::string::npos) << m.err;
            EXPECT_FALSE(fs::exists(folder / "out" / "s.0001.vdb")) << how;
        }
    }
    report("level sets", worst);
}

// The undamaged files pass every command: the sweep's refusals are the damage's.
TEST_F(DamagedFiles, TheUndamagedFilesAreAccepted)
{
    const fs::path folder = caseFolder("whole");
    for (const auto& entry : fs::directory_iterator(sDir / "made"))
        if (entry.path().extension() == ".vdb") fs::copy_file(entry.path(), folder / entry.path().filename());
    for (const char* file : {"leaves.0003.vdb", "storm.0004.vdb", "leaves_density.0002.vdb", "rock.vdb"})
        EXPECT_EQ(measure(folder, {"inspect", file}).exitCode, 0) << file;
    EXPECT_EQ(measure(folder, {"preview", "storm.0004.vdb", "--out", "p.png", "--quiet"}).exitCode, 0);
    const Measured merged = measure(folder, {"merge", "parts.####.vdb", "--frames", "2", "--quiet"});
    EXPECT_EQ(merged.exitCode, 0) << merged.err;
    std::ofstream(folder / "scene.toml") << "[scene]\nframes = [1, 1]\n[[wind.obstacle]]\nshape = \"level_set\"\n"
                                            "file = \"rock.vdb\"\n[[emitter]]\nshape = \"level_set\"\n"
                                            "file = \"rock.vdb\"\nrate = 10\n";
    const Measured run = measure(folder, {"run", "scene.toml", "--out", "out/s.####.vdb", "--quiet"});
    EXPECT_EQ(run.exitCode, 0) << run.err;
}

}  // namespace
}  // namespace windfx
