// End-to-end tests of the windfx executable: exit codes, one-line messages, and that bad
// input writes nothing.
#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace {

namespace fs = std::filesystem;

struct Result {
    int exitCode;
    std::string out, err;
};

std::string slurp(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// A frame's bytes with OpenVDB's per-file random UUID blanked out: two files written from the
// same particles are then byte-identical.
std::string withoutUuid(std::string bytes)
{
    static const std::regex uuid("[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}");
    std::smatch match;
    if (std::regex_search(bytes, match, uuid)) bytes.replace(match.position(0), match.length(0), 36, '0');
    return bytes;
}

std::size_t lineCount(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

class Cli : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_cli_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir / "work");
    }
    void TearDown() override { fs::remove_all(mDir); }

    // Runs windfx in the work folder with stdout and stderr captured.
    Result run(const std::string& args) { return runShell("'" WINDFX_BINARY "' " + args); }
    // Runs a shell command line in the work folder with stdout and stderr captured.
    Result runShell(const std::string& commandLine)
    {
        const std::string command = "cd '" + (mDir / "work").string() + "' && " + commandLine + " > '" +
                                    (mDir / "out.txt").string() + "' 2> '" + (mDir / "err.txt").string() + "'";
        const int status = std::system(command.c_str());
        return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(mDir / "out.txt"), slurp(mDir / "err.txt")};
    }
    void writeFile(const std::string& name, const std::string& text) { std::ofstream(mDir / "work" / name) << text; }
    // Everything in the work folder except the files the test itself put there.
    std::vector<std::string> outputs(const std::vector<std::string>& inputs = {})
    {
        std::vector<std::string> found;
        for (const auto& e : fs::recursive_directory_iterator(mDir / "work")) {
            const std::string name = fs::relative(e.path(), mDir / "work").string();
            if (std::find(inputs.begin(), inputs.end(), name) == inputs.end()) found.push_back(name);
        }
        std::sort(found.begin(), found.end());
        return found;
    }
    void expectBadInput(const Result& r, const std::string& fragment, const std::vector<std::string>& inputs = {})
    {
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_EQ(lineCount(r.err), 1u) << r.err;
        EXPECT_EQ(r.err.rfind("windfx: error: ", 0), 0u) << r.err;
        EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
        EXPECT_EQ(outputs(inputs), std::vector<std::string>{}) << "bad input must write nothing";
    }

    fs::path mDir;
};

TEST_F(Cli, MissingPresetIsBadInputAndWritesNothing)
{
    expectBadInput(run("run smok"), "unknown preset \"smok\" (did you mean \"smoke\"?)");
    expectBadInput(run("run shots/missing.toml"), "shots/missing.toml: preset file not found");
}

TEST_F(Cli, MalformedTomlIsBadInputWithItsLine)
{
    writeFile("bad.toml", "[scene]\nfps = = 24\n");
    expectBadInput(run("run bad.toml"), "bad.toml:2:", {"bad.toml"});
    writeFile("typo.toml", "[scene]\nsubstep = 2\n");
    expectBadInput(run("run typo.toml"), "typo.toml:2:1: scene.substep: unknown key (did you mean \"scene.substeps\"?)",
                   {"bad.toml", "typo.toml"});
    writeFile("negative.toml", "[[emitter]]\nrate = -10\n");
    expectBadInput(run("run negative.toml"),
                   "negative.toml:2:8: emitter[0].rate: expected a number in [0, 1e+08], got -10",
                   {"bad.toml", "typo.toml", "negative.toml"});
}

TEST_F(Cli, UnknownFlagIsBadUsage)
{
    expectBadInput(run("run smoke --bogus 3"), "--bogus");
    expectBadInput(
        run("frobnicate"),
        "unknown command \"frobnicate\" (commands: run, merge, presets, inspect, verify, field, schemes, preview;");
    expectBadInput(run(""), "a command is required");
}

TEST_F(Cli, BadOptionValuesAreBadInput)
{
    expectBadInput(run("run smoke --frames 5-2"), "--frames 5-2");
    expectBadInput(run("run smoke --frames abc"), "--frames abc");
    expectBadInput(run("run smoke --out cache/smoke.vdb"), "exactly one run of '#'");
    expectBadInput(run("run smoke --seed -4"), "--seed");
    expectBadInput(run("run smoke --threads -1"), "--threads");
    expectBadInput(run("run smoke --up x"), "--up x: expected y or z");
    // /proc refuses new folders even to root: an unwritable output folder, found before any work.
    expectBadInput(run("run smoke --out /proc/windfx_cli_test/s.####.vdb"), "/proc/windfx_cli_test");
    writeFile("file", "x");
    expectBadInput(run("run smoke --out file/smoke.####.vdb"), "file", {"file"});
}

// A level-set obstacle sequence with a frame missing, or whose velocity grid has another
// transform, or whose pattern names no file: one line naming the preset's line and key and the
// file (and frame), exit 2, nothing written, from run and from field.
TEST_F(Cli, ABadLevelSetSequenceIsBadInput)
{
    openvdb::initialize();
    auto write = [&](const std::string& name, bool badVelocity) {
        auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.6f, openvdb::Vec3f(0, 0, 1), 0.1f);
        openvdb::GridCPtrVec grids{sphere};
        if (badVelocity) {
            auto v = openvdb::Vec3SGrid::create();
            v->setName("v");
            v->setTransform(openvdb::math::Transform::createLinearTransform(0.2));
            v->tree().setValue(openvdb::Coord(0, 0, 5), openvdb::Vec3s(1, 0, 0));
            grids.push_back(v);
        }
        openvdb::io::File((mDir / "work" / name).string()).write(grids);
    };
    write("gap.0001.vdb", false), write("gap.0002.vdb", false), write("gap.0004.vdb", false);
    write("vel.0001.vdb", false), write("vel.0002.vdb", true);
    const std::string obstacle = "[[wind.obstacle]]\nshape = \"level_set\"\nfile = ";
    writeFile("gap.toml", obstacle + "\"gap.####.vdb\"\n");
    writeFile("vel.toml", obstacle + "\"vel.####.vdb\"\n");
    writeFile("none.toml", obstacle + "\"none.####.vdb\"\n");
    const std::vector<std::string> inputs{"gap.0001.vdb", "gap.0002.vdb", "gap.0004.vdb", "vel.0001.vdb",
                                          "vel.0002.vdb", "gap.toml",     "vel.toml",     "none.toml"};
    for (const char* command : {"run", "field"}) {
        const std::string rest = std::string(command) == "run" ? " --out o/s.####.vdb" : " --out w.vdb";
        expectBadInput(run(std::string(command) + " gap.toml" + rest),
                       "gap.toml:3:8: wind.obstacle[0].file: gap.0003.vdb: no such file", inputs);
        expectBadInput(run(std::string(command) + " vel.toml" + rest),
                       "vel.toml:3:8: wind.obstacle[0].file: "
                       "vel.0002.vdb (frame 2): the velocity grid \"v\" has another transform",
                       inputs);
        expectBadInput(run(std::string(command) + " none.toml" + rest),
                       "none.toml:3:8: wind.obstacle[0].file: no file matches none.####.vdb", inputs);
    }
}

// Every class of bad input, for every command: one line naming what and where, exit code 2,
// nothing written. (Other tests cover unknown presets and keys, out-of-range values, option values,
// unwritable folders, corrupt .vdb files, level sets, --set, resume states and preview.)
TEST_F(Cli, EveryClassOfBadInputIsOneLineExitTwoAndWritesNothing)
{
    writeFile("type.toml", "[scene]\nfps = \"fast\"\n");
    writeFile("nan.toml", "[scene]\nfps = nan\n");
    writeFile("inf.toml", "[[wind.uniform]]\nvelocity = [inf, 0, 0]\n");
    writeFile("binary.toml", "\xff\xfe[scene]\n");
    writeFile("newline.toml", "[scene]\nname = \"a\\nb\"\n");
    writeFile("escape.toml", "[scene]\nname = \"\\u001b[2J\"\n");
    writeFile("table.toml", "smoke = 3\n");
    writeFile("array.toml", "[[scene]]\nfps = 3\n");
    fs::create_directory(mDir / "work" / "folder.toml");
    const std::vector<std::string> inputs{"type.toml",   "nan.toml",   "inf.toml",   "binary.toml", "newline.toml",
                                          "escape.toml", "table.toml", "array.toml", "folder.toml"};
    // Wrong types, non-finite values, text that is not UTF-8, a folder for a file.
    expectBadInput(run("run type.toml"), "type.toml:2:7: scene.fps: expected a number, got a string \"fast\"", inputs);
    expectBadInput(run("run nan.toml"), "nan.toml:2:7: scene.fps: expected a number in (0, 1000], got nan", inputs);
    expectBadInput(run("verify inf.toml"),
                   "inf.toml:2:12: wind.uniform[0].velocity: element 0: expected a number in [-10000, 10000], got inf",
                   inputs);
    expectBadInput(run("field binary.toml --out w.vdb"), "binary.toml:1:1: malformed TOML", inputs);
    expectBadInput(run("preview folder.toml --out a.png"), "folder.toml: preset file not found", inputs);
    expectBadInput(run("run table.toml"), "table.toml:1:9: smoke: expected a table, got the integer 3", inputs);
    expectBadInput(run("run array.toml"), "array.toml:1:1: scene: expected a table", inputs);
    // A value's control characters are shown escaped and cannot split the line or reach the terminal.
    expectBadInput(run("run newline.toml"), "scene.name: expected 1-64 characters from A-Z a-z 0-9 _ -, got \"a\\nb\"",
                   inputs);
    expectBadInput(run("run escape.toml"),
                   "escape.toml:2:8: scene.name: expected 1-64 characters from A-Z a-z 0-9 _ -, got \"\\x1b[2J\"",
                   inputs);
    expectBadInput(run("run smoke --set \"$(printf 'scene.name=\\033[2J')\""),
                   "--set scene.name=\\x1b[2J: the value holds a control character", inputs);
    // Malformed --set assignments.
    expectBadInput(run("run smoke --set"), "--set", inputs);
    expectBadInput(run("run smoke --set =3"), "--set =3: expected key.path=value", inputs);
    expectBadInput(run("run smoke --set scene.fps"), "--set scene.fps: expected key.path=value", inputs);
    expectBadInput(run("run smoke --set scene.fps=nan"), "--set scene.fps=nan: scene.fps: expected a number", inputs);
    // Missing or extra arguments, and values out of range, for the other commands.
    expectBadInput(run("run"), "preset is required", inputs);
    expectBadInput(run("field smoke --frame 1"), "--out is required", inputs);
    expectBadInput(run("field smoke --frame -1 --out w.vdb"), "--frame -1: expected a frame >= 0", inputs);
    expectBadInput(run("verify smoke --frame -1"), "--frame -1: expected a frame >= 0", inputs);
    expectBadInput(run("verify smoke --resolution 1000"), "--resolution 1000: expected N in [4, 256]", inputs);
    expectBadInput(run("inspect"), "path is required", inputs);
    expectBadInput(run("presets smoke extra"), "extra", inputs);
    expectBadInput(run("schemes --newmark-beta -1"), "--newmark-beta", inputs);
    expectBadInput(run("schemes --newmark-gamma nan"), "--newmark-gamma nan: expected a number in [0, 1]", inputs);
    expectBadInput(run("preview smoke --out /proc/windfx_cli_test/a.png"), "/proc/windfx_cli_test", inputs);
    expectBadInput(run("field smoke --out /proc/windfx_cli_test/w.vdb"), "/proc/windfx_cli_test", inputs);
}

TEST_F(Cli, UpYWritesAYUpCacheAndTheExtraGrids)
{
    const Result r = run("run smoke --frames 2-2 --up y --density --wind --quiet");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(outputs(), (std::vector<std::string>{"cache", "cache/.smoke.####.vdb.state", "cache/smoke.0002.vdb",
                                                   "cache/smoke_density.0002.vdb", "cache/smoke_wind.0002.vdb"}));
    for (const char* file : {"cache/smoke.0002.vdb", "cache/smoke_density.0002.vdb", "cache/smoke_wind.0002.vdb"}) {
        const Result text = run(std::string("inspect ") + file);
        ASSERT_EQ(text.exitCode, 0) << text.err;
        EXPECT_NE(text.out.find("up_axis          string   y"), std::string::npos) << file << "\n" << text.out;
    }
    EXPECT_NE(run("inspect cache/smoke_density.0002.vdb").out.find("grid \"density\""), std::string::npos);
    EXPECT_NE(run("inspect cache/smoke_wind.0002.vdb").out.find("grid \"vel\""), std::string::npos);
}

TEST_F(Cli, RunWritesEveryFrameAndInspectReadsThem)
{
    const Result r = run("run smoke --frames 2-4 --threads 2 --quiet");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(outputs(), (std::vector<std::string>{"cache", "cache/.smoke.####.vdb.state", "cache/smoke.0002.vdb",
                                                   "cache/smoke.0003.vdb", "cache/smoke.0004.vdb"}))
        << "frames 2-4 and the resume state only, nothing else";

    const Result text = run("inspect cache/smoke.0004.vdb");
    ASSERT_EQ(text.exitCode, 0) << text.err;
    for (const char* fragment : {"grid \"points\" (PointDataGrid)", "attribute P", "attribute v", "attribute id",
                                 "attribute age", "attribute life", "attribute pscale", "frame", "preset", "smoke"}) {
        EXPECT_NE(text.out.find(fragment), std::string::npos) << fragment << "\n" << text.out;
    }
    const Result json = run("inspect cache/smoke.0004.vdb --json");
    ASSERT_EQ(json.exitCode, 0) << json.err;
    EXPECT_EQ(json.out.rfind("{\"path\":\"cache/smoke.0004.vdb\"", 0), 0u) << json.out;
    EXPECT_NE(json.out.find("\"name\":\"points\""), std::string::npos) << json.out;
    EXPECT_NE(json.out.find("\"frame\":{\"type\":\"int64\",\"value\":\"4\"}"), std::string::npos) << json.out;
}

TEST_F(Cli, LeavesCarryOrientAndSpinAndTheParticleScaleScalesTheCount)
{
    ASSERT_EQ(run("run leaves --frames 36 --quiet --out a/l.####.vdb").exitCode, 0);
    const Result r = run("run leaves --frames 36 --quiet --particle-scale 2 --out b/l.####.vdb");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Result one = run("inspect a/l.0036.vdb"), two = run("inspect b/l.0036.vdb");
    for (const char* fragment : {"attribute orient   quats", "attribute w        vec3s", "group leaves", "group tree"})
        EXPECT_NE(one.out.find(fragment), std::string::npos) << fragment << "\n" << one.out;
    auto count = [](const std::string& text) {
        const std::size_t at = text.find(" points\n");
        const std::size_t from = text.rfind(' ', at - 1);
        return std::stod(text.substr(from + 1, at - from - 1));
    };
    // Twice the rate: twice the leaves, within the fractional carry of two rate keys' worth.
    EXPECT_NEAR(count(two.out), 2.0 * count(one.out), 3.0) << one.out << two.out;
    const std::vector<std::string> written{"a", "a/.l.####.vdb.state", "a/l.0036.vdb",
                                           "b", "b/.l.####.vdb.state", "b/l.0036.vdb"};
    expectBadInput(run("run leaves --particle-scale 0 --out c/l.####.vdb"), "--particle-scale", written);
    expectBadInput(run("run leaves --particle-scale nan --out c/l.####.vdb"), "--particle-scale", written);
}

TEST_F(Cli, TheFrameNumberCanNameAFolder)
{
    const Result r = run("run smoke --frames 1-2 --quiet --out shot/####/smoke.vdb");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(outputs(), (std::vector<std::string>{"shot", "shot/.####_smoke.vdb.state", "shot/0001",
                                                   "shot/0001/smoke.vdb", "shot/0002", "shot/0002/smoke.vdb"}));
}

TEST_F(Cli, RunReportsProgressAndASummaryUnlessQuiet)
{
    const Result r = run("run smoke --frames 1-2 --out out/s.####.vdb");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("frame 2 (2/2)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("wrote 2 frame(s) out/s.0001.vdb .. out/s.0002.vdb"), std::string::npos) << r.err;
}

// On a terminal (script(1) gives the run a pseudo-terminal) the progress is one line rewritten in
// place and closed at the end; in a log it is one plain line per frame; --quiet silences both.
TEST_F(Cli, ProgressRewritesOneLineOnATerminalAndLogsPlainLinesOtherwise)
{
    const Result terminal =
        runShell("script -qec \"'" WINDFX_BINARY "' run smoke --frames 1-3 --out t/s.####.vdb\" /dev/null");
    ASSERT_EQ(terminal.exitCode, 0) << terminal.out << terminal.err;
    for (const char* frame : {"\r\033[Kframe 1 (1/3)", "\r\033[Kframe 2 (2/3)", "\r\033[Kframe 3 (3/3)"})
        EXPECT_NE(terminal.out.find(frame), std::string::npos) << terminal.out;
    EXPECT_NE(terminal.out.find("ETA 0 s\r\n"), std::string::npos) << "the line is closed before the summary";

    const Result log = run("run smoke --frames 1-3 --out l/s.####.vdb");
    ASSERT_EQ(log.exitCode, 0) << log.err;
    EXPECT_EQ(log.err.find('\r'), std::string::npos) << log.err;
    EXPECT_EQ(log.err.find('\033'), std::string::npos) << log.err;
    std::istringstream lines(log.err);
    std::vector<std::string> frames;
    for (std::string line; std::getline(lines, line);)
        if (line.rfind("frame ", 0) == 0) frames.push_back(line.substr(0, line.find("  ")));
    EXPECT_EQ(frames, (std::vector<std::string>{"frame 1 (1/3)", "frame 2 (2/3)", "frame 3 (3/3)"})) << log.err;
    for (const char* field : {"particles", "substeps smoke:", "frames/s", "ETA"})
        EXPECT_NE(log.err.find(field), std::string::npos) << field;

    const Result quiet =
        runShell("script -qec \"'" WINDFX_BINARY "' run smoke --frames 1-3 --quiet --out q/s.####.vdb\" /dev/null");
    ASSERT_EQ(quiet.exitCode, 0);
    EXPECT_EQ(quiet.out, "");
}

TEST_F(Cli, SameSeedSameCacheAnyThreadCount)
{
    ASSERT_EQ(run("run smoke --frames 3 --threads 1 --quiet --out one/s.####.vdb").exitCode, 0);
    ASSERT_EQ(run("run smoke --frames 3 --threads 2 --quiet --out two/s.####.vdb").exitCode, 0);
    const std::string one = withoutUuid(slurp(mDir / "work/one/s.0003.vdb"));
    ASSERT_GT(one.size(), 10000u);
    // EXPECT_TRUE, not EXPECT_EQ: a mismatch must not print a binary file.
    EXPECT_TRUE(one == withoutUuid(slurp(mDir / "work/two/s.0003.vdb"))) << "1 and 2 threads wrote different frames";
    ASSERT_EQ(run("run smoke --frames 3 --seed 5 --quiet --out other/s.####.vdb").exitCode, 0);
    EXPECT_FALSE(one == withoutUuid(slurp(mDir / "work/other/s.0003.vdb"))) << "--seed must change the particles";
}

// --low-memory writes each frame from the simulation's own particles instead of a copy: the same
// frames, and a resume state that a run goes on from as before. The courtyard has two kinds and
// their groups; the density grid is written from the same particles.
TEST_F(Cli, LowMemoryWritesTheSameFrames)
{
    ASSERT_EQ(run("run courtyard --frames 1-4 --density --quiet --out copy/c.####.vdb").exitCode, 0);
    ASSERT_EQ(run("run courtyard --frames 1-2 --density --low-memory --quiet --out lent/c.####.vdb").exitCode, 0);
    ASSERT_EQ(run("run courtyard --frames 1-4 --density --resume --quiet --out lent/c.####.vdb").exitCode, 0);
    for (const char* name : {"c.0001.vdb", "c.0002.vdb", "c_density.0002.vdb", "c.0004.vdb", "c_density.0004.vdb"}) {
        const std::string copy = withoutUuid(slurp(mDir / "work/copy" / name));
        ASSERT_GT(copy.size(), 1000u) << name;
        EXPECT_TRUE(copy == withoutUuid(slurp(mDir / "work/lent" / name))) << name << " differs with --low-memory";
    }
}

// --set overrides a preset key on the command line, checked like the file's keys; a bad one is bad
// input that writes nothing, and a resume with other overrides is refused.
TEST_F(Cli, SetOverridesAPresetKeyWithTheSameChecks)
{
    expectBadInput(run("run smoke --set scene.fps=-3 --out bad/s.####.vdb"),
                   "--set scene.fps=-3: scene.fps: expected a number in (0, 1000], got -3");
    expectBadInput(run("run smoke --set smoke.integratr=rk4 --out bad/s.####.vdb"),
                   "--set smoke.integratr=rk4: smoke.integratr: unknown key (did you mean \"smoke.integrator\"?)");
    expectBadInput(run("run smoke --set 'emitter[4].rate=1' --out bad/s.####.vdb"),
                   "--set emitter[4].rate=1: emitter has 1 entry");
    expectBadInput(run("verify smoke --set wind.curl_noise[0].octaves=40"), "wind.curl_noise[0].octaves");

    ASSERT_EQ(run("run smoke --frames 2 --quiet --out plain/s.####.vdb").exitCode, 0);
    const Result set =
        run("run smoke --frames 2 --quiet --set scene.fps=48 --set 'emitter[0].rate=100' "
            "--set smoke.integrator=rk4 --out set/s.####.vdb");
    ASSERT_EQ(set.exitCode, 0) << set.err;
    const Result plain = run("inspect plain/s.0002.vdb --json"), changed = run("inspect set/s.0002.vdb --json");
    EXPECT_NE(plain.out.find("\"fps\":{\"type\":\"double\",\"value\":\"24\"}"), std::string::npos) << plain.out;
    EXPECT_NE(changed.out.find("\"fps\":{\"type\":\"double\",\"value\":\"48\"}"), std::string::npos) << changed.out;
    // 100 births per second for 2/48 s: 4 particles (the preset's rate gives well over a thousand).
    EXPECT_NE(changed.out.find("\"points\":4,"), std::string::npos) << changed.out;
    EXPECT_EQ(plain.out.find("\"points\":4,"), std::string::npos) << plain.out;
    // The overrides are part of what a resume must match.
    const Result other = run("run smoke --frames 1-3 --quiet --resume --set scene.fps=30 --out set/s.####.vdb");
    EXPECT_EQ(other.exitCode, 2) << other.err;
    EXPECT_NE(other.err.find("resume"), std::string::npos) << other.err;
}

// run --json: one JSON object on stdout at the end, with the frames, particles, steps, timings and
// the files written (and nothing else on stdout); a resume with nothing left says so.
TEST_F(Cli, RunJsonSummarisesTheRun)
{
    const Result r = run("run courtyard --frames 1-3 --density --json --quiet --out j/c.####.vdb");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(lineCount(r.out), 1u) << r.out;
    EXPECT_EQ(r.out.rfind("{\"preset\":\"courtyard\",\"frames\":{\"first\":1,\"last\":3,\"written\":3}", 0), 0u)
        << r.out;
    EXPECT_NE(r.out.find("\"files\":[\"j/c.0001.vdb\",\"j/c_density.0001.vdb\",\"j/c.0002.vdb\","), std::string::npos)
        << r.out;
    for (const char* f : {"j/c.0003.vdb", "j/c_density.0003.vdb"}) EXPECT_TRUE(fs::exists(mDir / "work" / f)) << f;
    // Live particles: the same count as the last frame holds.
    const Result inspect = run("inspect j/c.0003.vdb --json");
    const std::smatch points = [&] {
        std::smatch m;
        std::regex_search(inspect.out, m, std::regex("\"points\":([0-9]+)"));
        return m;
    }();
    ASSERT_FALSE(points.empty()) << inspect.out;
    EXPECT_NE(r.out.find("\"particles\":{\"live\":" + points[1].str() + ","), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"steps\":{\"total\":24,"), std::string::npos) << r.out;  // 3 frames × 4 × 2 kinds

    const Result again = run("run courtyard --frames 1-3 --density --json --quiet --resume --out j/c.####.vdb");
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_NE(again.out.find("\"written\":0,\"resumed_after\":3}"), std::string::npos) << again.out;
    EXPECT_NE(again.out.find("\"files\":[]"), std::string::npos) << again.out;
}

TEST_F(Cli, PresetsListsAndPrintsTheBuiltins)
{
    const Result list = run("presets");
    ASSERT_EQ(list.exitCode, 0);
    EXPECT_NE(list.out.find("\nsmoke "), std::string::npos) << list.out;
    EXPECT_EQ(list.out.rfind("courtyard ", 0), 0u) << list.out;
    const Result smoke = run("presets smoke");
    ASSERT_EQ(smoke.exitCode, 0);
    EXPECT_EQ(smoke.out, slurp(fs::path(WINDFX_PRESETS_DIR) / "smoke.toml"));
    EXPECT_NE(smoke.out.find("[scene]"), std::string::npos);
    // What `presets smoke` prints is a preset that runs.
    writeFile("mine.toml", smoke.out);
    EXPECT_EQ(run("run mine.toml --frames 1 --quiet").exitCode, 0);
    expectBadInput(run("presets smok"), "did you mean \"smoke\"",
                   {"mine.toml", "cache", "cache/.smoke.####.vdb.state", "cache/smoke.0001.vdb"});
}

TEST_F(Cli, InspectRejectsCorruptAndMissingFiles)
{
    writeFile("junk.vdb", "not a vdb");
    expectBadInput(run("inspect junk.vdb"), "junk.vdb: not a readable VDB file", {"junk.vdb"});
    expectBadInput(run("inspect nothing.vdb"), "nothing.vdb: no such file", {"junk.vdb"});
}

TEST_F(Cli, HelpExplainsEveryCommand)
{
    const Result help = run("--help");
    EXPECT_EQ(help.exitCode, 0);
    for (const char* c : {"run", "merge", "presets", "inspect", "verify", "field", "schemes", "preview"})
        EXPECT_NE(help.out.find(c), std::string::npos) << c;
    const Result runHelp = run("run --help");
    EXPECT_EQ(runHelp.exitCode, 0);
    for (const char* o : {"--out", "--frames", "--threads", "--seed", "--quiet", "Example"}) {
        EXPECT_NE(runHelp.out.find(o), std::string::npos) << o << "\n" << runHelp.out;
    }
}

// The options a command's --help lists, from its "Options:" section (--help itself left out).
std::set<std::string> helpOptions(const std::string& help)
{
    std::set<std::string> options;
    const std::size_t from = help.find("\nOptions:\n");
    static const std::regex option(R"(^  (?:-[a-z],)?(--[a-z][a-z-]*))");
    std::istringstream lines(from == std::string::npos ? "" : help.substr(from));
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (std::regex_search(line, m, option) && m[1] != "--help") options.insert(m[1]);
    }
    return options;
}

// The options a page documents: the rows of its options table, "| `--out FILE` | …".
std::set<std::string> pageOptions(const std::string& page)
{
    std::set<std::string> options;
    static const std::regex row(R"(^\| `(--[a-z][a-z-]*))");
    std::istringstream lines(page);
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (std::regex_search(line, m, row)) options.insert(m[1]);
    }
    return options;
}

// docs/commands/CMD.md documents exactly the options `windfx CMD --help` lists, and both show
// an example; so the pages cannot drift from the program.
TEST_F(Cli, EveryCommandHasAnExampleAndAPageWithEveryOption)
{
    for (const std::string command : {"run", "merge", "presets", "inspect", "verify", "field", "schemes", "preview"}) {
        const Result help = run(command + " --help");
        ASSERT_EQ(help.exitCode, 0) << command;
        EXPECT_NE(help.out.find("Example: windfx " + command), std::string::npos) << help.out;
        const std::string page = slurp(fs::path(WINDFX_DOCS_DIR) / "commands" / (command + ".md"));
        ASSERT_FALSE(page.empty()) << "docs/commands/" << command << ".md";
        EXPECT_EQ(page.rfind("# windfx " + command + "\n", 0), 0u) << command;
        EXPECT_NE(page.find("```sh\nwindfx " + command), std::string::npos) << command << ": the page's examples";
        EXPECT_EQ(pageOptions(page), helpOptions(help.out)) << "docs/commands/" << command << ".md against --help";
        EXPECT_NE(page.find("## Errors"), std::string::npos) << command;
    }
    EXPECT_EQ(helpOptions(run("run --help").out).count("--low-memory"), 1u) << "the --help reader finds options";
}

}  // namespace

namespace {

TEST_F(Cli, VerifyPassesOnEveryBuiltinPresetAndReportsJson)
{
    const Result list = run("presets");
    ASSERT_EQ(list.exitCode, 0);
    std::istringstream lines(list.out);
    std::string line;
    int checked = 0;
    while (std::getline(lines, line)) {
        const std::string name = line.substr(0, line.find(' '));
        const Result r = run("verify " + name + " --resolution 16");
        EXPECT_EQ(r.exitCode, 0) << name << "\n" << r.out << r.err;
        EXPECT_NE(r.out.find("PASS"), std::string::npos) << r.out;
        ++checked;
    }
    EXPECT_GE(checked, 2);
    const Result json = run("verify smoke --resolution 12 --json --frame 10");
    ASSERT_EQ(json.exitCode, 0) << json.err;
    EXPECT_NE(json.out.find("\"passed\":true"), std::string::npos) << json.out;
    EXPECT_NE(json.out.find("\"frame\":10"), std::string::npos) << json.out;
    expectBadInput(run("verify smoke --resolution 2"), "--resolution 2");
}

// Compressible and leaking fields cannot be written as presets (every primitive is a
// potential); the library tests feed those to verifyWind and see it fail. Here a custom preset
// with obstacles passes, surfaces checked.
TEST_F(Cli, VerifyChecksTheObstacleSurfacesOfACustomPreset)
{
    writeFile("blocked.toml",
              "[domain]\nmin = [-2, -2, 0]\nmax = [2, 2, 3]\n[[wind.uniform]]\nvelocity = [2, 0, 0]\n"
              "[[wind.obstacle]]\nshape = \"box\"\ncenter = [0, 0, 0.5]\nhalf_size = [0.5, 0.5, 0.5]\ninfluence = 0.5\n"
              "[[wind.obstacle]]\nshape = \"ground\"\n");
    const Result r = run("verify blocked.toml --resolution 16");
    EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("obstacle surfaces"), std::string::npos) << r.out;
}

TEST_F(Cli, FieldWritesAVelGrid)
{
    const Result r = run("field smoke --frame 12 --out wind/smoke.0012.vdb --voxel-size 0.5");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Result info = run("inspect wind/smoke.0012.vdb");
    ASSERT_EQ(info.exitCode, 0) << info.err;
    EXPECT_NE(info.out.find("grid \"vel\" (vec3s grid), voxel size 0.5 m"), std::string::npos) << info.out;
    expectBadInput(run("field smoke --frame 1 --out wind.txt"), "must end in .vdb", {"wind", "wind/smoke.0012.vdb"});
    expectBadInput(run("field smoke --frame 1 --out w.vdb --voxel-size -1"), "--voxel-size",
                   {"wind", "wind/smoke.0012.vdb"});
    expectBadInput(run("field smoke --frame 1 --out w.vdb --voxel-size 0.001"), "512", {"wind", "wind/smoke.0012.vdb"});
}

TEST_F(Cli, LevelSetEmitterFileErrorsAreBadInputWithThePresetLine)
{
    // Relative to the preset's folder, not the working folder.
    fs::create_directories(mDir / "work" / "shots");
    writeFile("shots/ls.toml", "[[emitter]]\nshape = \"level_set\"\nfile = \"rock.vdb\"\n");
    expectBadInput(run("run shots/ls.toml"), "shots/ls.toml:3:8: emitter[0].file: no such file: shots/rock.vdb",
                   {"shots", "shots/ls.toml"});
    // A .vdb with only a vector grid holds no level set.
    ASSERT_EQ(run("field smoke --frame 1 --out shots/rock.vdb --voxel-size 1").exitCode, 0);
    expectBadInput(run("run shots/ls.toml"),
                   "shots/ls.toml:3:8: emitter[0].file: shots/rock.vdb: no float grid in the file",
                   {"shots", "shots/ls.toml", "shots/rock.vdb"});
}

TEST_F(Cli, MovingEmitterKeyErrorsAreBadInputWithThePresetLine)
{
    writeFile("order.toml", "[[emitter]]\nshape = \"point\"\ncenter_keys = [[1, [0, 0, 0]], [0.5, [1, 0, 0]]]\n");
    writeFile("nan.toml", "[[emitter]]\nshape = \"disc\"\nrotation_keys = [[0, [0, 0, 1], nan]]\n");
    writeFile("axis.toml", "[[emitter]]\nshape = \"box\"\nrotation_keys = [[0, [0, 0, 0], 30]]\n");
    writeFile("inherit.toml", "[[emitter]]\ninherit_velocity = 2\n");
    const std::vector<std::string> inputs{"order.toml", "nan.toml", "axis.toml", "inherit.toml"};
    expectBadInput(run("run order.toml"),
                   "order.toml:3:15: emitter[0].center_keys: element 1: time 0.5 is not after element 0's time 1 "
                   "(keys must be in time order)",
                   inputs);
    expectBadInput(run("run nan.toml"), "nan.toml:3:17: emitter[0].rotation_keys: element 0: the number", inputs);
    expectBadInput(run("preview axis.toml --out a.png"),
                   "axis.toml:3:17: emitter[0].rotation_keys: element 0: the axis must not be the zero vector", inputs);
    expectBadInput(run("run inherit.toml"),
                   "inherit.toml:2:20: emitter[0].inherit_velocity: expected a number in [0, 1], got 2", inputs);
}

}  // namespace

namespace {

// The number after `"key":` in the first occurrence following `from`; NaN for null.
double numberAfter(const std::string& text, std::size_t from, const std::string& key)
{
    const std::size_t at = text.find("\"" + key + "\":", from);
    if (at == std::string::npos) return -1.0;
    const std::string rest = text.substr(at + key.size() + 3, 24);
    if (rest.rfind("null", 0) == 0) return std::nan("");
    return std::stod(rest);
}

}  // namespace

TEST_F(Cli, SchemesMeasuresEverySecondOrderSchemeAsJson)
{
    const Result r = run("schemes --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (const char* name : {"forward-euler", "symplectic-euler", "staggered-symplectic-euler", "common-explicit",
                             "rk3", "rk4", "backward-euler", "trapezoidal", "implicit-compromise",
                             "central-differencing", "staggered-implicit-explicit", "newmark"}) {
        const std::size_t at = r.out.find("{\"scheme\":\"" + std::string(name) + "\",");
        ASSERT_NE(at, std::string::npos) << name << "\n" << r.out;
        for (const char* key : {"\"constant_acceleration\":{\"order_x\":", "\"spring\":{\"stability_limit\":",
                                "\"amplitude_change_per_period\":", "\"damping\":{\"monotone_limit\":"}) {
            EXPECT_NE(r.out.find(key, at), std::string::npos) << name << " " << key;
        }
    }
    // The notes' symplectic Euler: stable for dt < 2/sqrt(K), monotone for dt < 1/D, stable for dt < 2/D.
    const std::size_t se = r.out.find("\"scheme\":\"symplectic-euler\"");
    EXPECT_NEAR(numberAfter(r.out, se, "stability_limit"), 2.0, 1e-6);
    EXPECT_NEAR(numberAfter(r.out, se, "monotone_limit"), 1.0, 1e-6);
    EXPECT_NEAR(numberAfter(r.out, r.out.find("\"damping\"", se), "stability_limit"), 2.0, 1e-6);
    // Backward Euler: unconditionally monotone (null); common explicit: never stable on springs (0).
    EXPECT_TRUE(std::isnan(numberAfter(r.out, r.out.find("\"scheme\":\"backward-euler\""), "monotone_limit")));
    EXPECT_EQ(numberAfter(r.out, r.out.find("\"scheme\":\"common-explicit\""), "stability_limit"), 0.0);
    EXPECT_EQ(r.out.find("\"scheme\":\"staggered-symplectic-euler\",\"constant_acceleration\":{\"order_x\":null,"
                         "\"order_v\":null,\"exact_x\":true"),
              r.out.find("\"scheme\":\"staggered-symplectic-euler\""));

    EXPECT_NE(r.out.find("{\"scheme\":\"newmark\",\"beta\":0.25,\"gamma\":0.5,"), std::string::npos);

    const Result text = run("schemes --newmark-beta 0.3025 --newmark-gamma 0.6");
    ASSERT_EQ(text.exitCode, 0) << text.err;
    EXPECT_NE(text.out.find("newmark uses beta = 0.3025, gamma = 0.6"), std::string::npos) << text.out;
    const Result bad = run("schemes --newmark-beta 2");
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_EQ(bad.err, "windfx: error: --newmark-beta 2.000000: expected a number in [0, 0.5]\n");
}

TEST_F(Cli, RunReportsSubstepsPerKindAndRejectsUnstableIntegrators)
{
    writeFile("d.toml",
              "[scene]\nframes = [1, 2]\n[dust]\nintegrator = \"symplectic-euler\"\ndrag = 500\n"
              "[[emitter]]\nkind = \"dust\"\nrate = 200\n[[emitter]]\nkind = \"smoke\"\nrate = 200\n");
    const Result r = run("run d.toml --out c/d.####.vdb");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // Explicit symplectic Euler needs dt < safety/D = 0.5/500 s: 42 steps per 1/24 s frame; smoke keeps 4.
    EXPECT_NE(r.err.find("substeps smoke:4 dust:42"), std::string::npos) << r.err;
    const Result inspect = run("inspect c/d.0002.vdb");
    EXPECT_NE(inspect.out.find("substeps         string   smoke:4 dust:42"), std::string::npos) << inspect.out;

    // A solve that does not converge is reported, never silent.
    writeFile("n.toml",
              "[scene]\nframes = [1, 1]\n[dust]\nintegrator = \"backward-euler\"\nnewton_iterations = 1\n"
              "newton_tolerance = 1e-12\ndrag = 1000\n[[wind.vortex]]\ncore_radius = 0.2\nspeed = 5\n"
              "[[emitter]]\nkind = \"dust\"\nrate = 500\nradius = 0.5\n");
    const Result n = run("run n.toml --out c3/n.####.vdb --quiet");
    ASSERT_EQ(n.exitCode, 0) << n.err;
    EXPECT_NE(n.err.find("windfx: warning: "), std::string::npos) << n.err;
    EXPECT_NE(n.err.find("implicit velocity solves did not converge"), std::string::npos) << n.err;

    writeFile("u.toml", "[dust]\nintegrator = \"common-explicit\"\n");
    const Result unstable = run("run u.toml --out c2/u.####.vdb");
    EXPECT_EQ(unstable.exitCode, 2);
    EXPECT_NE(unstable.err.find("u.toml:2:14: dust.integrator: \"common-explicit\" is unstable"), std::string::npos)
        << unstable.err;
    EXPECT_FALSE(fs::exists(mDir / "work" / "c2"));
}

namespace {

// Width and height from a PNG's signature and IHDR chunk; {0, 0} when it is not a PNG.
std::pair<std::uint32_t, std::uint32_t> pngSize(const std::string& bytes)
{
    static const std::string signature("\x89PNG\r\n\x1a\n", 8);
    if (bytes.size() < 33 || bytes.compare(0, 8, signature) != 0 || bytes.compare(12, 4, "IHDR") != 0) return {0, 0};
    auto be = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
        return v;
    };
    // Colour type 2 is true-colour RGB, 8 bits per channel.
    if (bytes[24] != 8 || bytes[25] != 2) return {0, 0};
    return {be(16), be(20)};
}

TEST_F(Cli, PreviewOfAPresetWritesOnlyAPngOfTheRequestedSize)
{
    const Result r = run("preview smoke --frame 3 --size 320x180 --out shots/p.png");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(outputs(), (std::vector<std::string>{"shots", "shots/p.png"})) << "no cache, no temporary";
    EXPECT_EQ(pngSize(slurp(mDir / "work/shots/p.png")), (std::pair<std::uint32_t, std::uint32_t>{320, 180}));
    EXPECT_NE(r.err.find("frame 3 (3/3)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("wrote shots/p.png (320x180, perspective view)"), std::string::npos) << r.err;

    const Result quiet = run("preview smoke --frame 2 --view side --out side.png --quiet");
    ASSERT_EQ(quiet.exitCode, 0) << quiet.err;
    EXPECT_EQ(quiet.err, "");
    EXPECT_EQ(pngSize(slurp(mDir / "work/side.png")), (std::pair<std::uint32_t, std::uint32_t>{960, 540}));
}

TEST_F(Cli, PreviewOfAFrameWrittenByRun)
{
    ASSERT_EQ(run("run smoke --frames 2 --quiet --out c/s.####.vdb").exitCode, 0);
    const Result r = run("preview c/s.0002.vdb --view top --size 200x100 --out top.png -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string png = slurp(mDir / "work/top.png");
    EXPECT_EQ(pngSize(png), (std::pair<std::uint32_t, std::uint32_t>{200, 100}));
    // The same frame previewed again gives the same bytes.
    ASSERT_EQ(run("preview c/s.0002.vdb --view top --size 200x100 --out again.png -q").exitCode, 0);
    EXPECT_TRUE(png == slurp(mDir / "work/again.png"));
    const Result help = run("preview --help");
    EXPECT_EQ(help.exitCode, 0);
    for (const char* o : {"--out", "--frame", "--view", "--size", "--quiet", "Example"})
        EXPECT_NE(help.out.find(o), std::string::npos) << o << "\n" << help.out;
}

TEST_F(Cli, PreviewRejectsBadInputWithOneLineAndWritesNothing)
{
    expectBadInput(run("preview smok --out a.png"), "unknown preset \"smok\"");
    expectBadInput(run("preview smoke"), "--out");
    expectBadInput(run("preview smoke --out a.jpg"), "--out a.jpg: the file must end in .png");
    for (const char* size : {"10x10", "abc", "960x", "x540", "960x540x2", "100000x50", "-5x20"})
        expectBadInput(run(std::string("preview smoke --out a.png --size ") + size), std::string("--size ") + size);
    expectBadInput(run("preview smoke --out a.png --view diagonal"), "--view diagonal");
    expectBadInput(run("preview smoke --out a.png --frame 0"), "--frame 0: outside the scene's frames 1-72");
    expectBadInput(run("preview smoke --out a.png --frame 73"), "--frame 73");
    expectBadInput(run("preview nothing.vdb --out a.png"), "nothing.vdb: no such file");
    writeFile("junk.vdb", "not a vdb");
    expectBadInput(run("preview junk.vdb --out a.png"), "junk.vdb: not a readable VDB file", {"junk.vdb"});
    writeFile("file", "x");
    expectBadInput(run("preview smoke --out file/a.png"), "file", {"junk.vdb", "file"});

    ASSERT_EQ(run("field smoke --frame 1 --out wind.vdb --voxel-size 0.5 --quiet").exitCode, 0);
    ASSERT_EQ(run("run smoke --frames 1 --quiet --out c/s.####.vdb").exitCode, 0);
    const std::vector<std::string> inputs{"junk.vdb", "file", "wind.vdb", "c", "c/.s.####.vdb.state", "c/s.0001.vdb"};
    expectBadInput(run("preview wind.vdb --out a.png"), "wind.vdb: no grid named \"points\"", inputs);
    expectBadInput(run("preview c/s.0001.vdb --frame 1 --out a.png"), "--frame: not used with a .vdb file", inputs);
}

}  // namespace
