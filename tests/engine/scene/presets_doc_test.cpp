// docs/PRESETS.md against the code: every key the preset parsers read is documented in the table of
// its section, with the type it is read as and the default and range the parser uses, and every
// documented key is one the parsers read. The code's keys are logged (PresetKeyLog) while every
// built-in preset and a preset that uses every table, wind primitive, obstacle, bounds shape, force
// and emitter shape is parsed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "core/preset_table.h"
#include "engine/cache/frame_writer.h"
#include "engine/scene/builtin_presets.h"
#include "engine/scene/scene.h"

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
[[wind.obstacle]]
shape = "level_set"
file = "ball.####.vdb"
source_fps = 30
frame_offset = 1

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
center_keys = [[0, [0, 0, 1]], [1, [2, 0, 1]]]
rotation_keys = [[0, [1, 0, 0], 0], [1, [1, 0, 0], 90]]
inherit_velocity = 0.5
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

// Every read the parsers make of every key, while every built-in preset and kEverything are parsed.
std::vector<PresetKeyLog::Read> codeReads(const fs::path& dir)
{
    openvdb::initialize();
    const auto ball = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), 0.1f);
    openvdb::io::File((dir / "ball.vdb").string()).write({ball});
    for (const char* frame : {"ball.0001.vdb", "ball.0002.vdb"})
        openvdb::io::File((dir / frame).string()).write({ball});
    PresetKeyLog log;
    for (const BuiltinPreset& preset : builtinPresets()) loadScene(std::string(preset.name));
    parseScene(kEverything, "everything.toml", "everything", dir.string());
    return log.reads();
}

// What the code reads: each key path (array indices as []) and the types it is read as.
std::map<std::string, std::set<std::string>> codeKeys(const fs::path& dir)
{
    std::map<std::string, std::set<std::string>> keys;
    for (const PresetKeyLog::Read& r : codeReads(dir)) keys[normalised(r.path)].insert(r.type);
    return keys;
}

struct DocKey {
    std::string type;  // the table's type cell
    int line = 0;
    std::string defaultCell, rangeCell;  // empty when the table has no such column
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
std::map<std::string, std::vector<DocKey>> docKeys()
{
    std::ifstream in(fs::path(WINDFX_DOCS_DIR) / "PRESETS.md");
    EXPECT_TRUE(in) << "cannot read docs/PRESETS.md";
    std::map<std::string, std::vector<DocKey>> keys;  // a key of two rows (a line's `start`, an emitter's) has both
    std::string section, line;
    std::vector<std::string> windPrimitives;
    std::map<std::string, std::vector<DocKey>> everyPrimitive;
    bool inEveryPrimitive = false, boundsNext = false;
    int keyColumn = -1, defaultColumn = -1, rangeColumn = -1, number = 0;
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
        if (keyColumn < 0) {  // a header row: which columns name the keys, defaults and ranges
            if (!row.empty() && row[0] == "key") keyColumn = 0;
            if (row.size() > 1 && row[0] == "shape" && row[1] == "key") keyColumn = 1;
            defaultColumn = rangeColumn = -1;
            for (std::size_t c = 0; c < row.size(); ++c) {
                if (row[c] == "default") defaultColumn = static_cast<int>(c);
                if (row[c] == "range") rangeColumn = static_cast<int>(c);
            }
            continue;
        }
        if (static_cast<int>(row.size()) <= keyColumn + 1 || row[keyColumn].rfind("---", 0) == 0) continue;
        const std::string prefix = inEveryPrimitive ? (boundsNext ? "bounds." : "") : section + ".";
        if (!inEveryPrimitive && section.empty()) continue;
        const std::regex key("`([a-z_]+)`");
        const std::string& names = row[keyColumn];
        for (auto k = std::sregex_iterator(names.begin(), names.end(), key); k != std::sregex_iterator(); ++k) {
            auto cell = [&row](int c) { return c >= 0 && c < static_cast<int>(row.size()) ? row[c] : std::string(); };
            const DocKey doc{row[keyColumn + 1], number, cell(defaultColumn), cell(rangeColumn)};
            (inEveryPrimitive ? everyPrimitive : keys)[prefix + (*k)[1].str()].push_back(doc);
        }
    }
    for (const std::string& primitive : windPrimitives)
        for (const auto& [key, rows] : everyPrimitive) keys.emplace(primitive + "." + key, rows);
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
        // Keyframes: the document writes each key's shape.
        if (t == "array of [time, vec3] keys" && docType.find("array of [t, [x, y, z]]") != std::string::npos)
            return true;
        if (t == "array of [time, vec3, number] keys" &&
            docType.find("array of [t, [ax, ay, az], ") != std::string::npos)
            return true;
        if (docType.find(t) != std::string::npos) return true;
    }
    return false;
}

// A number as the document writes it: "24", "0.999", "−9.81", "10⁶", "10⁻⁴", "2⁶³−1", "−∞".
std::optional<double> docNumber(std::string text)
{
    static const std::vector<std::pair<std::string, std::string>> glyphs{
        {"−", "-"},  {"⁻", "^-"}, {"⁰", "^0"}, {"¹", "^1"}, {"²", "^2"}, {"³", "^3"}, {"⁴", "^4"},
        {"⁵", "^5"}, {"⁶", "^6"}, {"⁷", "^7"}, {"⁸", "^8"}, {"⁹", "^9"}, {"∞", "inf"}};
    for (const auto& [glyph, ascii] : glyphs)
        for (std::size_t at; (at = text.find(glyph)) != std::string::npos;) text.replace(at, glyph.size(), ascii);
    // Each superscript glyph became "^d": join a run of them into one exponent ("^6^3" is "^63").
    const std::regex split(R"(\^(-?\d*)\^)");
    for (std::string joined; (joined = std::regex_replace(text, split, "^$1")) != text;) text = joined;
    std::smatch m;
    if (std::regex_match(text, m, std::regex(R"(([-+]?)inf)"))) return m[1] == "-" ? -INFINITY : INFINITY;
    if (!std::regex_match(text, m, std::regex(R"((-?)(\d+(?:\.\d+)?(?:e-?\d+)?)(?:\^(-?\d+))?(-1)?)")))
        return std::nullopt;
    double v = std::stod(m[2]);
    if (m[3].matched) v = std::pow(v, std::stod(m[3]));
    if (m[4].matched) v -= 1.0;
    return m[1] == "-" ? -v : v;
}

// "[0, 0, −9.81]" or "[1, 48]" or "1.5": the numbers of a default cell; nothing when it is words.
std::optional<std::vector<double>> docNumbers(const std::string& cell)
{
    std::string inner = cell;
    if (cell.size() > 2 && cell.front() == '[' && cell.back() == ']') inner = cell.substr(1, cell.size() - 2);
    std::vector<double> values;
    std::stringstream in(inner);
    for (std::string part; std::getline(in, part, ',');) {
        const auto b = part.find_first_not_of(' '), e = part.find_last_not_of(' ');
        const std::optional<double> v = b == std::string::npos ? std::nullopt : docNumber(part.substr(b, e - b + 1));
        if (!v) return std::nullopt;
        values.push_back(*v);
    }
    return values;
}

// A range cell: "[0, 1]", "(0, 10⁶]", "each in [−10³, 10³]", "> 0", "≥ 0", "1 ≤ first ≤ last ≤ 10⁶";
// an interval may be followed by a further condition in words ("[−10⁹, 10⁹], ≥ `start`").
std::optional<Range> docRange(const std::string& cell)
{
    std::smatch m;
    const std::string number = R"(([^,\s]+))";
    if (std::regex_match(cell, m,
                         std::regex(R"((?:each in )?([\[(]))" + number + ", " + number + R"(\](?:[,;] .*)?)"))) {
        const auto lo = docNumber(m[2]), hi = docNumber(m[3]);
        if (lo && hi) return Range{*lo, *hi, m[1] == "("};
    }
    if (std::regex_match(cell, m, std::regex("(?:each )?(>|≥) " + number))) {
        if (const auto lo = docNumber(m[2])) return m[1] == ">" ? Range::above(*lo) : Range::atLeast(*lo);
    }
    if (std::regex_match(cell, m, std::regex(number + " ≤ first ≤ last ≤ " + number))) {
        const auto lo = docNumber(m[1]), hi = docNumber(m[2]);
        if (lo && hi) return Range::between(*lo, *hi);
    }
    return std::nullopt;
}

// The backquoted strings of a cell: `"rk2"` gives rk2, and a choice's range cell its choices.
std::vector<std::string> docStrings(const std::string& cell)
{
    std::vector<std::string> out;
    const std::regex quoted(R"re(`"([^"`]*)"`)re");
    for (auto q = std::sregex_iterator(cell.begin(), cell.end(), quoted); q != std::sregex_iterator(); ++q)
        out.push_back((*q)[1]);
    return out;
}

bool sameNumber(double a, double b)
{
    if (std::isinf(a) || std::isinf(b)) return a == b;
    return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a));
}

std::string describe(const Range& r)
{
    std::ostringstream os;
    os << (r.minExclusive ? "(" : "[") << r.min << ", " << r.max << "]";
    return os.str();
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
        std::string list, documented;
        for (const std::string& t : types) list += (list.empty() ? "" : ", ") + t;
        for (const DocKey& row : it->second) documented += (documented.empty() ? "" : " and ") + row.type;
        EXPECT_TRUE(typeMatches(documented, types))
            << "docs/PRESETS.md:" << it->second.front().line << ": " << path << " is documented as \"" << documented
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
    for (const auto& [path, rows] : doc) {
        EXPECT_TRUE(code.count(path)) << "docs/PRESETS.md:" << rows.front().line << ": " << path
                                      << " is read by no parser";
    }
}

// The default and range cells say what the parsers fall back to and accept: every cell written
// as numbers, an interval or quoted strings is compared with what the code passed for that key
// (PresetKeyFacts). Cells in words ("the file stem", "required", "as `[dust]`") are not compared.
TEST_F(PresetsDoc, DocumentedDefaultsAndRangesAreTheCodes)
{
    const std::vector<PresetKeyLog::Read> reads = codeReads(mDir);
    const std::map<std::string, std::vector<DocKey>> doc = docKeys();
    std::set<std::string> defaults, ranges, choices, problems;  // key paths checked; what disagrees, once each
    for (const PresetKeyLog::Read& read : reads) {
        const std::string path = normalised(read.path);
        const auto it = doc.find(path);
        if (it == doc.end()) continue;  // the other tests report it
        // The row of the key's type: an emitter's `start` (a time) or its line's (a point).
        const auto row = std::find_if(it->second.begin(), it->second.end(),
                                      [&](const DocKey& d) { return typeMatches(d.type, {read.type}); });
        if (row == it->second.end()) continue;
        const DocKey& d = *row;
        const PresetKeyFacts& facts = read.facts;
        const std::string where = "docs/PRESETS.md:" + std::to_string(d.line) + ": " + path;
        std::ostringstream code;
        for (double v : facts.fallback) code << v << ' ';
        const std::vector<std::string> quoted = docStrings(d.defaultCell);
        if (!facts.fallback.empty()) {
            if (const auto values = docNumbers(d.defaultCell)) {
                defaults.insert(path);
                bool same = values->size() == facts.fallback.size();
                for (std::size_t i = 0; same && i < values->size(); ++i)
                    same = sameNumber((*values)[i], facts.fallback[i]);
                if (!same)
                    problems.insert(where + ": the default is documented as " + d.defaultCell + ", the code's is " +
                                    code.str());
            }
        } else if (read.type == "string" || read.type == "boolean") {
            std::string documented;
            if (quoted.size() == 1 && d.defaultCell == "`\"" + quoted[0] + "\"`") documented = quoted[0];
            if (d.defaultCell == "true" || d.defaultCell == "false") documented = d.defaultCell;
            if (!documented.empty()) {
                defaults.insert(path);
                if (documented != facts.fallbackText)
                    problems.insert(where + ": the default is documented as " + d.defaultCell + ", the code's is \"" +
                                    facts.fallbackText + "\"");
            }
        }
        if (facts.range) {
            if (const auto range = docRange(d.rangeCell)) {
                ranges.insert(path);
                if (!(sameNumber(range->min, facts.range->min) && sameNumber(range->max, facts.range->max) &&
                      range->minExclusive == facts.range->minExclusive))
                    problems.insert(where + ": the range is documented as " + d.rangeCell + " (" + describe(*range) +
                                    "), the code's is " + describe(*facts.range));
            }
        }
        if (!facts.choices.empty()) {
            const std::vector<std::string> documented = docStrings(d.rangeCell);
            if (!documented.empty()) {
                choices.insert(path);
                if (std::set<std::string>(documented.begin(), documented.end()) !=
                    std::set<std::string>(facts.choices.begin(), facts.choices.end()))
                    problems.insert(where + ": the choices are documented as " + d.rangeCell);
            }
        }
    }
    for (const std::string& p : problems) ADD_FAILURE() << p;
    // Enough keys compared that a reading of the cells gone wrong everywhere cannot pass unnoticed.
    EXPECT_GT(defaults.size(), 150u) << "keys whose default was compared";
    EXPECT_GT(ranges.size(), 130u) << "keys whose range was compared";
    EXPECT_GT(choices.size(), 15u) << "keys whose choices were compared";
}

TEST(PresetsDocCells, NumbersRangesAndStringsAreReadAsWritten)
{
    EXPECT_EQ(docNumber("10⁶"), 1e6);
    EXPECT_DOUBLE_EQ(docNumber("10⁻⁴").value_or(0.0), 1e-4);
    EXPECT_EQ(docNumber("2⁶³−1"), std::pow(2.0, 63.0) - 1.0);
    EXPECT_EQ(docNumber("2⁴⁰"), std::pow(2.0, 40.0));
    EXPECT_EQ(docNumber("−9.81"), -9.81);
    EXPECT_EQ(docNumber("−∞"), -INFINITY);
    EXPECT_EQ(docNumber("the file stem"), std::nullopt);
    EXPECT_EQ(docNumbers("[0, 0, −9.81]"), (std::vector<double>{0.0, 0.0, -9.81}));
    const auto open = docRange("(0, 10³]");
    ASSERT_TRUE(open);
    EXPECT_TRUE(open->minExclusive);
    EXPECT_EQ(open->max, 1e3);
    const auto each = docRange("each in [−10⁴, 10⁴]");
    ASSERT_TRUE(each);
    EXPECT_EQ(each->min, -1e4);
    EXPECT_FALSE(each->minExclusive);
    EXPECT_TRUE(docRange("> 0")->minExclusive);
    EXPECT_FALSE(docRange("≥ 0")->minExclusive);
    EXPECT_EQ(docRange("1 ≤ first ≤ last ≤ 10⁶")->max, 1e6);
    EXPECT_EQ(docRange("not zero"), std::nullopt);
    EXPECT_EQ(docRange("[−10⁹, 10⁹], ≥ `start`")->min, -1e9);
    EXPECT_EQ(docNumber("+∞"), INFINITY);
    EXPECT_EQ(docStrings("`\"none\"`, `\"kill\"`"), (std::vector<std::string>{"none", "kill"}));
}

}  // namespace
}  // namespace windfx
