#include "engine/scene.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "engine/builtin_presets.h"

namespace windfx {
namespace {

std::string errorOf(const std::string& toml)
{
    try {
        parseScene(toml, "t.toml", "t");
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Scene, BuiltinSmokeParsesWithItsWindAndEmitter)
{
    const SceneDef scene = loadScene("smoke");
    EXPECT_EQ(scene.name, "smoke");
    EXPECT_EQ(scene.source, "builtin:smoke");
    EXPECT_EQ(scene.scheme, FirstOrderScheme::RK2);
    EXPECT_EQ(scene.wind.terms().size(), 4u);  // a breeze, two vortices, curl noise
    ASSERT_EQ(scene.emitters.size(), 1u);
    EXPECT_GT(scene.emitters[0].sphere.rate, 0.0);
}

// The embedded presets are the files of examples/presets/, byte for byte.
TEST(Scene, EmbeddedPresetsMatchTheExampleFiles)
{
    ASSERT_FALSE(builtinPresets().empty());
    for (const BuiltinPreset& p : builtinPresets()) {
        std::ifstream in(std::string(WINDFX_PRESETS_DIR) + "/" + std::string(p.name) + ".toml", std::ios::binary);
        ASSERT_TRUE(in) << p.name;
        std::ostringstream text;
        text << in.rdbuf();
        EXPECT_EQ(text.str(), p.toml) << p.name;
        EXPECT_FALSE(p.summary.empty()) << p.name;
        // Every built-in preset parses.
        EXPECT_NO_THROW(parseScene(p.toml, std::string(p.name) + ".toml", std::string(p.name))) << p.name;
    }
}

TEST(Scene, DefaultsApplyToAnEmptyPreset)
{
    const SceneDef scene = parseScene("", "empty.toml", "empty");
    EXPECT_EQ(scene.name, "empty");
    EXPECT_EQ(scene.fps, 24.0);
    EXPECT_EQ(scene.firstFrame, 1);
    EXPECT_EQ(scene.lastFrame, 48);
    EXPECT_EQ(scene.substeps, 4);
    EXPECT_TRUE(scene.emitters.empty());
}

TEST(Scene, BadValuesNameFileLineAndKey)
{
    EXPECT_EQ(errorOf("[scene]\nfps = 0\n"), "t.toml:2:7: scene.fps: expected a number in (0, 1000], got 0");
    EXPECT_EQ(errorOf("[scene]\nframes = [10, 2]\n"),
              "t.toml:2:10: scene.frames: expected [first, last] with 1 <= first <= last <= 1000000, got [10, 2]");
    EXPECT_EQ(errorOf("[[emitter]]\nkind = \"dust\"\n"),
              "t.toml:2:8: emitter[0].kind: expected one of \"smoke\", got \"dust\"");
    EXPECT_EQ(errorOf("[[emitter]]\nradius = 0.0\n"), "t.toml:2:10: emitter[0].radius: expected a number > 0, got 0");
    EXPECT_EQ(errorOf("[[wind.curl_noise]]\noctave = 3\n"),
              "t.toml:2:1: wind.curl_noise[0].octave: unknown key (did you mean \"wind.curl_noise[0].octaves\"?)");
    EXPECT_EQ(errorOf("[scenes]\n"), "t.toml:1:2: scenes: unknown key (did you mean \"scene\"?)");
    EXPECT_EQ(errorOf("[scene]\nname = \"a b\"\n"),
              "t.toml:2:8: scene.name: expected 1-64 characters from A-Z a-z 0-9 _ -, got \"a b\"");
}

TEST(Scene, UnknownPresetNameSuggestsTheNearest)
{
    try {
        loadScene("smok");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("unknown preset \"smok\" (did you mean \"smoke\"?)"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW(loadScene("/no/such/preset.toml"), InputError);
}

}  // namespace
}  // namespace windfx
