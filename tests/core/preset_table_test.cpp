#include "core/preset_table.h"

#include <gtest/gtest.h>

#include "core/errors.h"

namespace windfx {
namespace {

std::string errorOf(const std::function<void()>& f)
{
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(PresetTable, ReadsTypedValuesAndDefaults)
{
    PresetDocument doc("a = 1\nb = 2.5\nc = \"x\"\nd = true\ne = [1, 2.0, -3]\nf = [2, 5]\n", "t.toml");
    const PresetTable t = doc.root();
    EXPECT_EQ(t.number("a", 0, {}), 1.0);  // integers are accepted as numbers
    EXPECT_EQ(t.number("b", 0, {}), 2.5);
    EXPECT_EQ(t.string("c", ""), "x");
    EXPECT_EQ(t.boolean("d", false), true);
    EXPECT_EQ(t.vec3("e", {}), (Vec3d{1.0, 2.0, -3.0}));
    EXPECT_EQ(t.integerPair("f", {0, 0}, 1, 10), (std::pair<std::int64_t, std::int64_t>{2, 5}));
    EXPECT_EQ(t.number("missing", 7.5, {}), 7.5);
    EXPECT_NO_THROW(t.finish());
}

TEST(PresetTable, UnknownKeyNamesFileLineColumnAndSuggests)
{
    PresetDocument doc("[scene]\nfps = 24\n  substepz = 3\n", "shot.toml");
    const auto scene = doc.root().table("scene");
    ASSERT_TRUE(scene.has_value());
    scene->number("fps", 24, Range::above(0));
    scene->integer("substeps", 4, 1, 100);
    EXPECT_EQ(errorOf([&] { scene->finish(); }),
              "shot.toml:3:3: scene.substepz: unknown key (did you mean \"scene.substeps\"?)");
}

TEST(PresetTable, OutOfRangeAndWrongTypeAreLocated)
{
    PresetDocument doc("rate = -5\nname = 3\noctaves = 40\n", "p.toml");
    const PresetTable t = doc.root();
    EXPECT_EQ(errorOf([&] { t.number("rate", 1, Range::atLeast(0)); }),
              "p.toml:1:8: rate: expected a number >= 0, got -5");
    EXPECT_EQ(errorOf([&] { t.string("name", ""); }), "p.toml:2:8: name: expected a string, got the integer 3");
    EXPECT_EQ(errorOf([&] { t.integer("octaves", 3, 1, 12); }),
              "p.toml:3:11: octaves: expected an integer in [1, 12], got 40");
}

TEST(PresetTable, NonFiniteNumbersAreRejected)
{
    PresetDocument doc("a = nan\nb = inf\nc = [0, -inf, 1]\n", "p.toml");
    const PresetTable t = doc.root();
    EXPECT_NE(errorOf([&] { t.number("a", 0, {}); }).find("p.toml:1:5: a: expected a finite number, got nan"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { t.number("b", 0, Range::atLeast(0)); }).find("got inf"), std::string::npos);
    EXPECT_NE(errorOf([&] { t.vec3("c", {}); }).find("element 1"), std::string::npos);
}

TEST(PresetTable, ChoiceSuggestsTheNearest)
{
    PresetDocument doc("integrator = \"rk22\"\n", "p.toml");
    EXPECT_EQ(errorOf([&] {
                  doc.root().choice("integrator", "rk2", {"euler", "rk2"});
              }),
              "p.toml:1:14: integrator: expected one of \"euler\", \"rk2\", got \"rk22\" (did you mean \"rk2\"?)");
}

TEST(PresetTable, MalformedTomlNamesItsPosition)
{
    const std::string e = errorOf([] { PresetDocument("[scene]\nfps = = 3\n", "bad.toml"); });
    EXPECT_EQ(e.rfind("bad.toml:2:", 0), 0u) << e;
    EXPECT_NE(e.find("malformed TOML"), std::string::npos) << e;
}

TEST(PresetTable, ArraysOfTablesCarryTheirIndexInThePath)
{
    PresetDocument doc("[[emitter]]\nrate = 1\n[[emitter]]\nrat = 2\n", "p.toml");
    const auto emitters = doc.root().tableArray("emitter");
    ASSERT_EQ(emitters.size(), 2u);
    emitters[1].number("rate", 0, {});
    EXPECT_EQ(errorOf([&] { emitters[1].finish(); }),
              "p.toml:4:1: emitter[1].rat: unknown key (did you mean \"emitter[1].rate\"?)");
}

TEST(PresetTable, StringArraysAndKeysThatTakeAStringOrANumber)
{
    PresetDocument doc("names = [\"a\", \"b\"]\nmixed = [\"a\", 2]\nd = \"critical\"\ne = 3.0\n", "s.toml");
    const PresetTable t = doc.root();
    EXPECT_EQ(t.strings("names"), (std::vector<std::string>{"a", "b"}));
    EXPECT_TRUE(t.strings("missing").empty());
    EXPECT_EQ(errorOf([&] { t.strings("mixed"); }),
              "s.toml:2:9: mixed: expected an array of strings, element 1 is the integer 2");
    EXPECT_EQ(errorOf([&] { t.strings("e"); }), "s.toml:4:5: e: expected an array of strings, got the number 3");
    EXPECT_TRUE(t.holdsString("d"));
    EXPECT_FALSE(t.holdsString("e"));
    EXPECT_FALSE(t.holdsString("missing"));
}

// --set key.path=value: replaces a value, creates missing tables, indexes and appends to arrays of
// tables, reads a non-TOML value as a string, and locates errors by the option's own text.
TEST(PresetOverrides, ReplaceCreateIndexAndAppend)
{
    const std::string text = "[scene]\nfps = 24\n[[emitter]]\nrate = 10\n[[emitter]]\nrate = 20\n";
    PresetDocument doc(text, "shot.toml",
                       {"scene.fps=30", "emitter[1].rate=5e3", "emitter[2].rate=7", "smoke.integrator=rk4",
                        "wind.uniform[0].velocity=[2, 0, -1]", "scene.name=\"quoted\""});
    const PresetTable root = doc.root();
    EXPECT_EQ(root.table("scene")->number("fps", 0, {}), 30.0);
    EXPECT_EQ(root.table("scene")->string("name", ""), "quoted");
    const std::vector<PresetTable> emitters = root.tableArray("emitter");
    ASSERT_EQ(emitters.size(), 3u) << "[2] one past the end adds an entry";
    EXPECT_EQ(emitters[0].number("rate", 0, {}), 10.0);
    EXPECT_EQ(emitters[1].number("rate", 0, {}), 5000.0);
    EXPECT_EQ(emitters[2].number("rate", 0, {}), 7.0);
    EXPECT_EQ(root.table("smoke")->string("integrator", ""), "rk4") << "a value that is not TOML is a string";
    const auto wind = root.table("wind");
    ASSERT_TRUE(wind);
    EXPECT_EQ(wind->tableArray("uniform").at(0).vec3("velocity", {}), (Vec3d{2, 0, -1}));
    // Later assignments win.
    PresetDocument twice(text, "shot.toml", {"scene.fps=30", "scene.fps=60"});
    EXPECT_EQ(twice.root().table("scene")->number("fps", 0, {}), 60.0);
}

TEST(PresetOverrides, ErrorsNameTheOption)
{
    const std::string text = "[scene]\nfps = 24\n[[emitter]]\nrate = 10\n";
    auto parse = [&](const std::string& assignment) {
        return errorOf([&] {
            PresetDocument doc(text, "shot.toml", {assignment});
            const PresetTable root = doc.root();
            const auto scene = root.table("scene");
            scene->number("fps", 24, Range{0.0, 1000.0, true});
            scene->finish();
            root.tableArray("emitter");
            root.table("smoke");
            root.finish();
        });
    };
    EXPECT_EQ(parse("scene.fps=-3"), "--set scene.fps=-3: scene.fps: expected a number in (0, 1000], got -3");
    EXPECT_EQ(parse("scene.fpz=3"), "--set scene.fpz=3: scene.fpz: unknown key (did you mean \"scene.fps\"?)");
    EXPECT_EQ(parse("scene.fps=nan"), "--set scene.fps=nan: scene.fps: expected a number in (0, 1000], got nan");
    EXPECT_EQ(parse("fps"), "--set fps: expected key.path=value");
    EXPECT_EQ(parse("a..b=1"), "--set a..b=1: expected key.path=value with keys of A-Z a-z 0-9 _ -, got \"a..b\"");
    EXPECT_EQ(
        parse("emitter[x].rate=1"),
        "--set emitter[x].rate=1: expected key.path=value, with [n] after an array's name, got \"emitter[x].rate\"");
    EXPECT_EQ(parse("emitter[3].rate=1"),
              "--set emitter[3].rate=1: emitter has 1 entry: give an index up to [1] (which adds one)");
    EXPECT_EQ(parse("emitter.rate=1"),
              "--set emitter.rate=1: emitter is an array of tables: name an entry, e.g. emitter[0]");
    EXPECT_EQ(parse("scene.fps.x=1"), "--set scene.fps.x=1: scene.fps is not a table");
    EXPECT_EQ(parse("emitter[0]=1"), "--set emitter[0]=1: emitter[0] is a table: set one of its keys");
    EXPECT_EQ(parse("scene.fps=\x01"), "--set scene.fps=\\x01: the value holds a control character");
    // A table --set creates is located by the value inside it.
    EXPECT_EQ(parse("scene.resolution=1"), "--set scene.resolution=1: scene.resolution: unknown key");
    EXPECT_EQ(parse("fog.density=1"), "--set fog.density=1: fog: unknown key");
}

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions)
{
    EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
    EXPECT_EQ(editDistance("", "abc"), 3u);
    EXPECT_EQ(editDistance("same", "same"), 0u);
    EXPECT_EQ(closestMatch("radus", {"rate", "radius", "center"}), "radius");
    EXPECT_EQ(closestMatch("zzzzzzzz", {"rate", "radius"}), "");
}

TEST(PresetTable, HoldsStringTellsAStringFromOtherTypesWithoutMarkingTheKeyKnown)
{
    PresetDocument doc("a = \"normal\"\nb = [0, 0, 1]\n", "s.toml");
    const PresetTable t = doc.root();
    EXPECT_TRUE(t.holdsString("a"));
    EXPECT_FALSE(t.holdsString("b"));
    EXPECT_FALSE(t.holdsString("missing"));
    EXPECT_EQ(errorOf([&] { t.finish(); }), "s.toml:1:1: a: unknown key");
}

}  // namespace
}  // namespace windfx
