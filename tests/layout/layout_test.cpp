// The folders are the architecture (docs/ARCHITECTURE.md): each room is a folder and a library,
// and the rooms are ordered in the way data flows. This test reads every #include of the
// project's sources and checks
//   - that a room includes only itself and the rooms below it (no arrow back up a room);
//   - that inside a room no two files include each other, directly or round a cycle, counting a
//     header and its source as one unit (and X_vdb.h, X's OpenVDB-typed half, with X) (no arrow back up a level: the units can be put on
//     levels with every include pointing down, and the test prints how many there are);
//   - that engine/ has no sources of its own and that every folder under it is a library.
// A failure names the file, the include and the rule it breaks.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Bottom to top. A room may include the rooms before it in this list, never those after it.
const std::vector<std::string> kRooms = {
    "core",       "fields",       "emitters",     "engine/sim/schemes", "engine/sim/particles", "engine/sim/kinds",
    "engine/sim", "engine/cache", "engine/scene", "engine/preview",     "engine/run",           "engine/cli",
};

fs::path sourceRoot() { return fs::path(WINDFX_SOURCE_DIR); }

// The room a project path ("engine/sim/kinds/dust_kind.h") is in: the longest room prefix.
int roomOf(const std::string& path)
{
    int best = -1;
    std::size_t length = 0;
    for (std::size_t r = 0; r < kRooms.size(); ++r) {
        const std::string prefix = kRooms[r] + "/";
        if (path.rfind(prefix, 0) == 0 && prefix.size() > length) best = static_cast<int>(r), length = prefix.size();
    }
    return best;
}

// A header and its source are one unit: "engine/cache/frame_writer". So is a unit's OpenVDB-typed
// half, X_vdb.h, which keeps OpenVDB's headers out of what X.h's users include.
std::string unitOf(const std::string& path)
{
    std::string unit = path.substr(0, path.rfind('.'));
    if (unit.size() > 4 && unit.ends_with("_vdb")) unit.resize(unit.size() - 4);
    return unit;
}

struct Include {
    std::string from, to;
    int line;
};

struct Sources {
    std::vector<std::string> files;  // project paths
    std::vector<Include> includes;   // of project headers only
};

Sources readSources()
{
    Sources s;
    const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
    for (const std::string& top : {"core", "fields", "emitters", "engine"}) {
        for (const auto& entry : fs::recursive_directory_iterator(sourceRoot() / top)) {
            const std::string ext = entry.path().extension().string();
            if (!entry.is_regular_file() || (ext != ".h" && ext != ".cpp")) continue;
            const std::string path = fs::relative(entry.path(), sourceRoot()).generic_string();
            s.files.push_back(path);
            std::ifstream in(entry.path());
            std::string text;
            for (int line = 1; std::getline(in, text); ++line) {
                std::smatch m;
                if (std::regex_search(text, m, include)) s.includes.push_back({path, m[1].str(), line});
            }
        }
    }
    std::sort(s.files.begin(), s.files.end());
    return s;
}

TEST(Layout, EveryIncludeGoesToItsOwnRoomOrARoomBelow)
{
    const Sources s = readSources();
    ASSERT_GT(s.files.size(), 100u) << "the sources were not found under " << sourceRoot();
    std::size_t checked = 0;
    for (const Include& inc : s.includes) {
        if (!fs::exists(sourceRoot() / inc.to)) continue;  // generated (core/version.h) or a system header
        const int from = roomOf(inc.from), to = roomOf(inc.to);
        ASSERT_GE(from, 0) << inc.from << " is in no room";
        ASSERT_GE(to, 0) << inc.from << ":" << inc.line << ": " << inc.to << " is in no room";
        EXPECT_LE(to, from) << inc.from << ":" << inc.line << ": includes " << inc.to << ", which is in "
                            << kRooms[static_cast<std::size_t>(to)] << ", a room above "
                            << kRooms[static_cast<std::size_t>(from)];
        ++checked;
    }
    EXPECT_GT(checked, 300u) << "too few includes were read to mean anything";
}

TEST(Layout, NoFilesOfARoomIncludeEachOther)
{
    const Sources s = readSources();
    std::map<std::string, std::set<std::string>> uses;  // unit → units of its room it includes
    std::set<std::string> units;
    for (const std::string& f : s.files) units.insert(unitOf(f));
    std::size_t arrows = 0;
    for (const Include& inc : s.includes) {
        if (!fs::exists(sourceRoot() / inc.to)) continue;
        const std::string a = unitOf(inc.from), b = unitOf(inc.to);
        if (a == b) continue;
        ++arrows;
        if (roomOf(inc.from) == roomOf(inc.to)) uses[a].insert(b);
    }
    // Levels by longest path down: a unit that includes nothing of its room is on level 0. A unit
    // still without a level once no more can be given one lies on a cycle.
    std::map<std::string, int> level;
    for (bool progress = true; progress;) {
        progress = false;
        for (const std::string& u : units) {
            if (level.count(u)) continue;
            int l = 0;
            bool ready = true;
            for (const std::string& v : uses[u]) {
                const auto it = level.find(v);
                if (it == level.end()) {
                    ready = false;
                    break;
                }
                l = std::max(l, it->second + 1);
            }
            if (ready) level[u] = l, progress = true;
        }
    }
    std::ostringstream cycle;
    for (const std::string& u : units) {
        if (level.count(u)) continue;
        cycle << "\n  " << u << " includes";
        for (const std::string& v : uses[u])
            if (!level.count(v)) cycle << " " << v;
    }
    EXPECT_EQ(level.size(), units.size()) << "these files include each other round a cycle:" << cycle.str();
    int levels = 0;
    for (const auto& [u, l] : level) levels = std::max(levels, l + 1);
    std::printf("layout: %zu files, %zu units in %zu rooms, %d levels inside the rooms, %zu arrows between units\n",
                s.files.size(), units.size(), kRooms.size(), levels, arrows);
}

TEST(Layout, EngineIsRoomsAndEveryRoomIsALibrary)
{
    for (const auto& entry : fs::directory_iterator(sourceRoot() / "engine")) {
        if (entry.is_regular_file()) {
            EXPECT_EQ(entry.path().filename(), "CMakeLists.txt")
                << entry.path() << ": engine/ holds rooms, not files of its own";
        }
    }
    const std::regex target(R"((add_library|add_executable)\s*\()");
    for (const std::string& room : kRooms) {
        const fs::path lists = sourceRoot() / room / "CMakeLists.txt";
        std::ifstream in(lists);
        ASSERT_TRUE(in) << room << " has no CMakeLists.txt";
        std::ostringstream text;
        text << in.rdbuf();
        EXPECT_TRUE(std::regex_search(text.str(), target)) << lists << " makes no library";
    }
    // Every folder of engine/ is one of the rooms above.
    for (const auto& entry : fs::recursive_directory_iterator(sourceRoot() / "engine")) {
        if (!entry.is_directory()) continue;
        const std::string path = fs::relative(entry.path(), sourceRoot()).generic_string();
        EXPECT_NE(std::find(kRooms.begin(), kRooms.end(), path), kRooms.end())
            << path << " is a folder of engine/ that is not a room (a library of its own)";
    }
}

}  // namespace
