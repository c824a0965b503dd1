// What the built-in presets write, byte for byte: every point frame of every preset, the first
// twelve frames' density and wind grids, the resume states, a y-up run, a `field` grid and the
// previews of each preset's last frame, against tests/golden/builtin_outputs.sha256.
//
// The table was written by the engine before issue 21 moved it into rooms (the commands are
// those of runPreset below, under WINDFX_SIMD=portable, whose float results do not depend on the
// CPU's instruction sets), so a refactoring that changes any output byte fails here. A change
// that means to change outputs (new physics, a new codec) regenerates the table with
// `WINDFX_GOLDEN_WRITE=1 ctest -R GoldenOutputs` and says why in its commit.
//
// Each file's OpenVDB UUID (36 random characters at byte 21 of every .vdb) is blanked before
// hashing; sha256sum is coreutils'.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;

const fs::path kTable = fs::path(WINDFX_GOLDEN_DIR) / "builtin_outputs.sha256";

// path → sha256, as sha256sum prints them ("hash  path").
std::map<std::string, std::string> readTable(std::istream& in)
{
    std::map<std::string, std::string> table;
    std::string hash, path;
    while (in >> hash >> path) table[path] = hash;
    return table;
}

class GoldenOutputs : public test::WorkFolderTest {
protected:
    CommandResult run(const std::string& args)
    {
        return runProgram("WINDFX_SIMD=portable '" WINDFX_BINARY "' " + args + " --quiet");
    }

    // Every file under the work folder, its UUID blanked, hashed.
    std::map<std::string, std::string> hashes()
    {
        std::string list;
        for (const auto& entry : fs::recursive_directory_iterator(work())) {
            if (!entry.is_regular_file()) continue;
            const std::string path = fs::relative(entry.path(), work()).generic_string();
            if (entry.path().extension() == ".vdb") blankUuid(entry.path());
            list += " '" + path + "'";
        }
        const CommandResult r = runProgram("sha256sum" + list);
        EXPECT_EQ(r.exitCode, 0) << r.err;
        std::istringstream out(r.out);
        return readTable(out);
    }

    static void blankUuid(const fs::path& file)
    {
        std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
        std::string uuid(36, '\0');
        f.seekg(21);
        f.read(uuid.data(), 36);
        static const std::regex form("[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}");
        ASSERT_TRUE(std::regex_match(uuid, form)) << file << ": no UUID at byte 21";
        f.seekp(21);
        f.write(std::string(36, '0').data(), 36);
    }

    // Compares what the commands wrote with the table's rows of the same files: every file must
    // have a row and match it, and at least `expected` files must have been written.
    void compare(std::size_t expected)
    {
        const std::map<std::string, std::string> got = hashes();
        EXPECT_GE(got.size(), expected);
        if (std::getenv("WINDFX_GOLDEN_WRITE")) {
            std::ifstream in(kTable);
            std::map<std::string, std::string> table = readTable(in);
            for (const auto& [path, hash] : got) table[path] = hash;
            std::ofstream out(kTable);
            for (const auto& [path, hash] : table) out << hash << "  " << path << "\n";
            return;
        }
        std::ifstream in(kTable);
        ASSERT_TRUE(in) << kTable;
        const std::map<std::string, std::string> table = readTable(in);
        std::size_t differ = 0;
        for (const auto& [path, hash] : got) {
            const auto it = table.find(path);
            if (it == table.end()) {
                ADD_FAILURE() << path << ": written, but not in " << kTable;
            } else if (it->second != hash) {
                if (++differ <= 10)
                    ADD_FAILURE() << path << ": its bytes changed (sha256 " << hash << ", was " << it->second << ")";
            }
        }
        EXPECT_EQ(differ, 0u) << "files whose bytes changed";
    }

    // A preset's whole run (points and resume state), its first twelve frames with density and
    // wind, and two previews of its last frame.
    void runPreset(const std::string& name, int lastFrame)
    {
        CommandResult r = run("run " + name + " --out " + name + "/" + name + ".####.vdb");
        ASSERT_EQ(r.exitCode, 0) << r.err;
        r = run("run " + name + " --out " + name + "12/" + name + ".####.vdb --frames 1-12 --density --wind");
        ASSERT_EQ(r.exitCode, 0) << r.err;
        char last[16];
        std::snprintf(last, sizeof last, "%04d", lastFrame);
        for (const std::string view : {"perspective", "top"}) {
            r = run("preview " + name + "/" + name + "." + last + ".vdb --out preview-" + name + "-" + view +
                    ".png --view " + view);
            ASSERT_EQ(r.exitCode, 0) << r.err;
        }
        // points + state, 12 × (points, density, wind) + state, 2 previews
        compare(std::size_t(lastFrame) + 1 + 37 + 2);
    }
};

TEST_F(GoldenOutputs, Smoke) { runPreset("smoke", 72); }
TEST_F(GoldenOutputs, Courtyard) { runPreset("courtyard", 96); }
TEST_F(GoldenOutputs, Dust) { runPreset("dust", 96); }
TEST_F(GoldenOutputs, Leaves) { runPreset("leaves", 120); }
TEST_F(GoldenOutputs, Storm) { runPreset("storm", 96); }

TEST_F(GoldenOutputs, SmokeYUpAndAWindField)
{
    CommandResult r = run("run smoke --out yup/smokey.####.vdb --frames 1-24 --up y --density --wind");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = run("field courtyard --frame 24 --out field-courtyard-24.vdb");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    compare(24 * 3 + 1 + 1);
}

// The table itself: one row per file the tests above write, so none can be dropped unnoticed.
TEST(GoldenTable, HoldsEveryOutputOfEveryPreset)
{
    std::ifstream in(kTable);
    const std::map<std::string, std::string> table = readTable(in);
    EXPECT_EQ(table.size(), 754u);
    for (const auto& [name, frames] : std::vector<std::pair<std::string, int>>{
             {"smoke", 72}, {"courtyard", 96}, {"dust", 96}, {"leaves", 120}, {"storm", 96}}) {
        char last[16];
        std::snprintf(last, sizeof last, "%04d", frames);
        EXPECT_TRUE(table.count(name + "/" + name + "." + last + ".vdb")) << name;
        EXPECT_TRUE(table.count(name + "12/" + name + "_density.0012.vdb")) << name;
    }
}

}  // namespace
}  // namespace windfx
