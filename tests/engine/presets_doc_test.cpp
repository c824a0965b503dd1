// docs/PRESETS.md against the code: every key the preset parsers read is documented in the table of
// its section, with the type it is read as, and every documented key is one the parsers read. The
// code's keys are logged (PresetKeyLog) while every built-in preset and a preset that uses every
// table, wind primitive, obstacle, bounds shape, force and emitter shape is parsed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "core/preset_table.h"
#include "engine/builtin_presets.h"
#include "engine/scene.h"
#include "engine/vdb_cache.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

// Every table and every variant a parser branches on (each shape of emitter, obstacle and
// bounds, "partner" centres and anchors, "critical" damping), so each branch reads its keys.
constexpr const char* kEverything = R"(
[scene]
name = "everything"
frames = [1, 2]
[smoke]
integrator = "rk2"
[dust]
integrator = "newmark"
[leaves]
mass = 0.002
[time_step]
safety = 0.5
[domain]
min = [-10, -10, 0]
[cache]
voxel_size = 0.1

[[wind.uniform]]
velocity = [1, 0, 0]
bounds = { shape = "sphere", radius = 3.0 }
[[wind.uniform]]
bounds = { shape = "box", half_size = [2, 2, 2] }
[[wind.curl_noise]]
amplitude = 0.5
bounds = { shape = "sphere" }
[[wind.curl_noise]]
bounds = { shape = "box" }
[[wind.vortex]]
bounds = { shape = "sphere" }
[[wind.vortex]]
bounds = { shape = "box" }
[[wind.vortex_ring]]
bounds = { shape = "sphere" }
[[wind.vortex_ring]]
bounds = { shape = "box" }
[[wind.dust_devil]]
bounds = { shape = "sphere" }
[[wind.dust_devil]]
bounds = { shape = "box" }
[[wind.obstacle]]
shape = "sphere"
center = [5, 5, 1]
[[wind.obstacle]]
shape = "box"
center = [-5, 5, 1]
[[wind.obstacle]]
shape = "ground"
[[wind.obstacle]]
shape = "level_set"
file = "ball.vdb"

[[emitter]]
name = "points"
shape = "point"
kind = "dust"
[[emitter]]
name = "ball"
shape = "sphere"
direction = "normal"
[[emitter]]
name = "crate"
shape = "box"
kind = "leaves"
rate_keys = [[0, 10], [1, 20]]
[[emitter]]
name = "plate"
shape = "disc"
[[emitter]]
name = "wire"
shape = "line"
kind = "dust"
[[emitter]]
name = "rock"
shape = "level_set"
file = "ball.vdb"
kind = "dust"

[[attractor]]
center = [0, 0, 2]
strength = 0.5
emitters = ["points"]
[[attractor]]
center = "partner"
strength = 0.5
emitters = ["wire"]
[[spring]]
anchor = [0, 0, 1]
stiffness = 10
emitters = ["points"]
[[spring]]
anchor = "partner"
stiffness = 10
damping = "critical"
emitters = ["rock"]
)";

std::string normalised(const std::string& path) { return std::regex_replace(path, std::regex(R"(\[\d+\])"), "[]"); }

// What the code reads: each key path (array indices as []) and the types it is read as.
std::map<std::string, std::set<std::string>> codeKeys(const fs::path& dir)
{
    openvdb::initialize();
    const auto ball = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), 0.1f);
    openvdb::io::File((dir / "ball.vdb").string()).write({ball});
    PresetKeyLog log;
    for (const BuiltinPreset& preset : builtinPresets()) loadScene(std::string(preset.name));
    parseScene(kEverything, "everything.toml", "everything", dir.string());
    std::map<std::string, std::set<std::string>> keys;
    for (const PresetKeyLog::Read& r : log.reads()) keys[normalised(r.path)].insert(r.type);
    return keys;
}

struct DocKey {
    std::string type;  // the table's type cell
    int line = 0;
};

std::vector<std::string> cells(const std::string& row)
{
    std::vector<std::string> out;
    std::stringstream in(row.substr(1));
    for (std::string cell; std::getline(in, cell, '|');) {
        const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
        out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    return out;
}

// What PRESETS.md documents: the key tables under each `[table]` or `[[table]]` heading. "Keys
// every primitive takes" (and its bounds table) hold for every [[wind.*]] section; the emitter's
// shape table names the key in its second column.
std::map<std::string, DocKey> docKeys()
{
    std::ifstream in(fs::path(WINDFX_DOCS_DIR) / "PRESETS.md");
    EXPECT_TRUE(in) << "cannot read docs/PRESETS.md";
    std::map<std::string, DocKey> keys;
    std::string section, line;
    std::vector<std::string> windPrimitives;
    std::map<std::string, DocKey> everyPrimitive;
    bool inEveryPrimitive = false, boundsNext = false;
    int keyColumn = -1, number = 0;
    const std::regex heading(R"(^#+ .*`(\[\[?)([a-z_.]+)\]\]?`)");
    while (std::getline(in, line)) {
        ++number;
        std::smatch m;
        if (line.rfind("#", 0) == 0) {
            inEveryPrimitive = line.find("Keys every primitive takes") != std::string::npos;
            section = "";
            if (std::regex_search(line, m, heading)) {
                section = m[2].str() + (m[1].str() == "[[" ? "[]" : "");
                // Obstacles bend the primitives' sum; they are not primitives themselves.
                if (section.rfind("wind.", 0) == 0 && section != "wind.obstacle[]") windPrimitives.push_back(section);
            }
            keyColumn = -1;
            continue;
        }
        if (line.rfind("`bounds = {", 0) == 0) boundsNext = true;
        if (line.rfind("|", 0) != 0) {
            keyColumn = line.empty() ? keyColumn : -1;
            continue;
        }
        const std::vector<std::string> row = cells(line);
        if (keyColumn < 0) {  // a header row: which column names the keys, if any
            if (!row.empty() && row[0] == "key") keyColumn = 0;
            if (row.size() > 1 && row[0] == "shape" && row[1] == "key") keyColumn = 1;
            continue;
        }
        if (static_cast<int>(row.size()) <= keyColumn + 1 || row[keyColumn].rfind("---", 0) == 0) continue;
        const std::string prefix = inEveryPrimitive ? (boundsNext ? "bounds." : "") : section + ".";
        if (!inEveryPrimitive && section.empty()) continue;
        const std::regex key("`([a-z_]+)`");
        const std::string& names = row[keyColumn];
        for (auto k = std::sregex_iterator(names.begin(), names.end(), key); k != std::sregex_iterator(); ++k) {
            const DocKey doc{row[keyColumn + 1], number};
            if (inEveryPrimitive) {
                everyPrimitive[prefix + (*k)[1].str()] = doc;
            } else {
                keys[prefix + (*k)[1].str()] = doc;
            }
        }
    }
    for (const std::string& primitive : windPrimitives)
        for (const auto& [key, doc] : everyPrimitive) keys.emplace(primitive + "." + key, doc);
    return keys;
}

// Tables are sections, not keys: a path that is the parent of another is dropped from both sides.
template <class Map>
void dropTables(Map& keys)
{
    std::set<std::string> parents;
    for (const auto& [path, _] : keys) {
        for (std::size_t at = path.find_first_of(".["); at != std::string::npos; at = path.find_first_of(".[", at + 1))
            parents.insert(path.substr(0, at));
    }
    for (const std::string& p : parents) keys.erase(p);
}

// The doc's type cell names what the code reads the key as (a key read two ways, such as
// `center = "partner"` or a vec3, needs one of them).
bool typeMatches(const std::string& docType, const std::set<std::string>& codeTypes)
{
    for (std::string t : codeTypes) {
        if (t == "table" || t == "array of tables") return true;
        if (t == "boolean" && docType.find("bool") != std::string::npos) return true;
        if (t == "array of pairs" && docType.find("array of [") != std::string::npos) return true;
        if (docType.find(t) != std::string::npos) return true;
    }
    return false;
}

class PresetsDoc : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_presets_doc_test_" + std::to_string(::getpid()));
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    fs::path mDir;
};

TEST_F(PresetsDoc, EveryKeyTheCodeReadsIsDocumentedWithItsType)
{
    auto code = codeKeys(mDir);
    auto doc = docKeys();
    dropTables(code);
    dropTables(doc);
    ASSERT_GT(code.size(), 150u) << "the key log caught too little";
    for (const auto& [path, types] : code) {
        const auto it = doc.find(path);
        if (it == doc.end()) {
            ADD_FAILURE() << path << " (read as " << *types.begin() << ") is not in docs/PRESETS.md";
            continue;
        }
        std::string list;
        for (const std::string& t : types) list += (list.empty() ? "" : ", ") + t;
        EXPECT_TRUE(typeMatches(it->second.type, types))
            << "docs/PRESETS.md:" << it->second.line << ": " << path << " is documented as \"" << it->second.type
            << "\" but read as " << list;
    }
}

TEST_F(PresetsDoc, EveryDocumentedKeyIsOneTheCodeReads)
{
    auto code = codeKeys(mDir);
    auto doc = docKeys();
    dropTables(code);
    dropTables(doc);
    ASSERT_GT(doc.size(), 150u) << "the document's tables were not found";
    for (const auto& [path, d] : doc) {
        EXPECT_TRUE(code.count(path)) << "docs/PRESETS.md:" << d.line << ": " << path << " is read by no parser";
    }
}

}  // namespace
}  // namespace windfx
