// Third-party readers of our caches: OpenVDB's own vdb_print and vdb_tool (Debian's
// libopenvdb-tools, which scripts/install-deps.sh installs) must read a frame written by
// `windfx run`. A missing tool fails these tests rather than skipping them: a machine set up by
// install-deps has both, and a pipeline that loads our files needs them to work.
#include <regex>

#include "tests/cli/cli_runner.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

class VdbTools : public test::WorkFolderTest {
protected:
    // Writes frame `frame` of a preset to work/c/<preset>.####.vdb; returns its path relative to
    // work/ and sets `points` to its point count as `windfx inspect --json` reports it.
    std::string writeFrame(const std::string& preset, int frame, std::uint64_t& points)
    {
        const std::string f = std::to_string(frame);
        const test::CommandResult r =
            windfx("run " + preset + " --frames " + f + " --quiet --out c/" + preset + ".####.vdb");
        EXPECT_EQ(r.exitCode, 0) << r.err;
        const std::string path = "c/" + preset + "." + std::string(4 - f.size(), '0') + f + ".vdb";
        const test::CommandResult info = windfx("inspect " + path + " --json");
        EXPECT_EQ(info.exitCode, 0) << info.err;
        std::smatch m;
        static const std::regex count(
            "\"name\":\"points\",\"type\":\"PointDataGrid\",\"voxel_size\":[^,]*,\"points\":([0-9]+)");
        EXPECT_TRUE(std::regex_search(info.out, m, count)) << info.out;
        points = m.empty() ? 0 : std::stoull(m[1].str());
        return path;
    }
};

// Why a tool cannot run, or "" when it can.
std::string missingTool(const std::string& path, const std::string& name)
{
    if (fs::exists(path)) return "";
    return name + " was not found (CMake: " + path +
           "); install Debian's libopenvdb-tools: bash scripts/install-deps.sh";
}

TEST_F(VdbTools, VdbPrintListsThePointsGridAndOurGridMetadata)
{
    ASSERT_EQ(missingTool(WINDFX_VDB_PRINT, "vdb_print"), "");
    for (const auto& [preset, frame] : std::vector<std::pair<std::string, int>>{{"smoke", 3}, {"leaves", 12}}) {
        std::uint64_t points = 0;
        const std::string path = writeFrame(preset, frame, points);
        ASSERT_GT(points, 0u) << preset;
        const test::CommandResult r = runProgram("'" WINDFX_VDB_PRINT "' -l -m " + path);
        ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
        EXPECT_NE(r.out.find("Name: points"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("point_attributes: P:vec3s v:vec3s id:int64 age:float life:float pscale:float Cd:vec3s"),
                  std::string::npos)
            << r.out;
        EXPECT_NE(r.out.find("point_count: " + std::to_string(points) + "\n"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("preset: " + preset + "\n"), std::string::npos) << r.out;  // file metadata (-m)
        EXPECT_NE(r.out.find("frame: " + std::to_string(frame) + "\n"), std::string::npos) << r.out;
        if (preset == "leaves") {
            EXPECT_NE(r.out.find("orient:quats w:vec3s"), std::string::npos) << r.out;
        }
    }
}

TEST_F(VdbTools, VdbToolExtractsEveryPointIntoAPly)
{
    ASSERT_EQ(missingTool(WINDFX_VDB_TOOL, "vdb_tool"), "");
    for (const auto& [preset, frame] : std::vector<std::pair<std::string, int>>{{"smoke", 3}, {"leaves", 12}}) {
        std::uint64_t points = 0;
        const std::string path = writeFrame(preset, frame, points);
        ASSERT_GT(points, 0u) << preset;
        const std::string ply = preset + ".ply";
        const test::CommandResult r = runProgram("'" WINDFX_VDB_TOOL "' -read " + path + " -vdb2points -write " + ply);
        ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
        // The header is text even in a binary PLY: "element vertex N" up to "end_header".
        const std::string bytes = test::fileContents(work() / ply);
        const std::string header = bytes.substr(0, bytes.find("end_header"));
        ASSERT_EQ(header.rfind("ply\n", 0), 0u) << header;
        EXPECT_NE(header.find("element vertex " + std::to_string(points) + "\n"), std::string::npos)
            << preset << ": " << points << " points\n"
            << header;
    }
}

}  // namespace
}  // namespace windfx
