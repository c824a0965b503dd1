#include "engine/scene/scene.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "engine/scene/builtin_presets.h"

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
    EXPECT_EQ(scene.simulation.smoke.scheme, FirstOrderScheme::RK2);
    EXPECT_EQ(scene.simulation.wind.terms().size(), 4u);  // a breeze, two vortices, curl noise
    ASSERT_EQ(scene.simulation.emitters.size(), 1u);
    EXPECT_GT(scene.simulation.emitters[0].def.rate, 0.0);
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
    EXPECT_EQ(scene.simulation.fps, 24.0);
    EXPECT_EQ(scene.firstFrame, 1);
    EXPECT_EQ(scene.lastFrame, 48);
    EXPECT_EQ(scene.simulation.substeps, 4);
    EXPECT_TRUE(scene.simulation.emitters.empty());
}

TEST(Scene, BadValuesNameFileLineAndKey)
{
    EXPECT_EQ(errorOf("[scene]\nfps = 0\n"), "t.toml:2:7: scene.fps: expected a number in (0, 1000], got 0");
    EXPECT_EQ(errorOf("[scene]\nframes = [10, 2]\n"),
              "t.toml:2:10: scene.frames: expected [first, last] with 1 <= first <= last <= 1000000, got [10, 2]");
    EXPECT_EQ(errorOf("[[emitter]]\nkind = \"fog\"\n"),
              "t.toml:2:8: emitter[0].kind: expected one of \"smoke\", \"dust\", \"leaves\", got \"fog\"");
    EXPECT_EQ(errorOf("[[emitter]]\nradius = 0.0\n"), "t.toml:2:10: emitter[0].radius: expected a number > 0, got 0");
    EXPECT_EQ(errorOf("[[wind.curl_noise]]\noctave = 3\n"),
              "t.toml:2:1: wind.curl_noise[0].octave: unknown key (did you mean \"wind.curl_noise[0].octaves\"?)");
    EXPECT_EQ(errorOf("[scenes]\n"), "t.toml:1:2: scenes: unknown key (did you mean \"scene\"?)");
    EXPECT_EQ(errorOf("[scene]\nname = \"a b\"\n"),
              "t.toml:2:8: scene.name: expected 1-64 characters from A-Z a-z 0-9 _ -, got \"a b\"");
}

TEST(Scene, CacheCodecsAndUpAxisHaveTheirDefaults)
{
    const CacheOptions cache = parseScene("", "empty.toml", "empty").cache;
    EXPECT_EQ(cache.upAxis, UpAxis::Z);
    EXPECT_EQ(cache.positionCodec, PositionCodec::Fixed16);
    EXPECT_EQ(cache.velocityCodec, VectorCodec::Float);
    EXPECT_EQ(cache.colorCodec, ColorCodec::Float);
    EXPECT_EQ(cache.scalarCodec, ScalarCodec::Float);
}

TEST(Scene, CacheCodecsAndUpAxisAreChosenByName)
{
    const CacheOptions cache = parseScene(
                                   "[cache]\nup_axis = \"y\"\nposition_codec = \"fixed8\"\nvelocity_codec = \"half\"\n"
                                   "color_codec = \"unit16\"\nscalar_codec = \"half\"\n",
                                   "t.toml", "t")
                                   .cache;
    EXPECT_EQ(cache.upAxis, UpAxis::Y);
    EXPECT_EQ(cache.positionCodec, PositionCodec::Fixed8);
    EXPECT_EQ(cache.velocityCodec, VectorCodec::Half);
    EXPECT_EQ(cache.colorCodec, ColorCodec::Unit16);
    EXPECT_EQ(cache.scalarCodec, ScalarCodec::Half);
    // Every name of every family parses back to the codec it names.
    for (const std::string& name : positionCodecNames()) EXPECT_EQ(codecName(*positionCodecFromName(name)), name);
    for (const std::string& name : colorCodecNames()) {
        const SceneDef scene = parseScene("[cache]\ncolor_codec = \"" + name + "\"\n", "t.toml", "t");
        EXPECT_EQ(codecName(scene.cache.colorCodec), name);
    }
    EXPECT_EQ(positionCodecNames(), (std::vector<std::string>{"fixed16", "fixed8", "float"}));
    EXPECT_EQ(vectorCodecNames(), (std::vector<std::string>{"float", "half"}));
    EXPECT_EQ(colorCodecNames(), (std::vector<std::string>{"float", "half", "unit8", "unit16"}));
    EXPECT_EQ(scalarCodecNames(), (std::vector<std::string>{"float", "half"}));
}

TEST(Scene, BadCacheCodecsAndUpAxisNameFileKeyAndTheAllowedValues)
{
    EXPECT_EQ(errorOf("[cache]\nposition_codec = \"fixed32\"\n"),
              "t.toml:2:18: cache.position_codec: expected one of \"fixed16\", \"fixed8\", \"float\", got \"fixed32\" "
              "(did you mean \"fixed16\"?)");
    EXPECT_EQ(errorOf("[cache]\nvelocity_codec = \"trnc\"\n"),
              "t.toml:2:18: cache.velocity_codec: expected one of \"float\", \"half\", got \"trnc\"");
    EXPECT_EQ(errorOf("[cache]\ncolor_codec = \"unit4\"\n"),
              "t.toml:2:15: cache.color_codec: expected one of \"float\", \"half\", \"unit8\", \"unit16\", got "
              "\"unit4\" (did you mean \"unit8\"?)");
    EXPECT_EQ(errorOf("[cache]\nscalar_codec = \"double\"\n"),
              "t.toml:2:16: cache.scalar_codec: expected one of \"float\", \"half\", got \"double\"");
    EXPECT_EQ(errorOf("[cache]\nup_axis = \"x\"\n"),
              "t.toml:2:11: cache.up_axis: expected one of \"z\", \"y\", got \"x\" (did you mean \"z\"?)");
    EXPECT_EQ(errorOf("[cache]\nup_axis = 1\n"), "t.toml:2:11: cache.up_axis: expected a string, got the integer 1");
    EXPECT_EQ(errorOf("[cache]\npositions_codec = \"fixed8\"\n"),
              "t.toml:2:1: cache.positions_codec: unknown key (did you mean \"cache.position_codec\"?)");
}

TEST(Scene, CacheReadsTheExtraOutputKeys)
{
    const SceneDef defaults = parseScene("", "empty.toml", "empty");
    EXPECT_EQ(defaults.cache.densityVoxelSize, 0.0);
    EXPECT_EQ(defaults.cache.densityScale, 1.0);
    EXPECT_EQ(defaults.cache.densityDustWeight, 1.0);
    EXPECT_EQ(defaults.cache.densityRadiusScale, 2.0);
    EXPECT_EQ(defaults.cache.windVoxelSize, 0.0);
    const SceneDef scene = parseScene(
        "[cache]\ndensity_voxel_size = 0.05\ndensity_scale = 3\ndensity_dust_weight = 0.25\n"
        "density_radius_scale = 4\nwind_voxel_size = 0.2\n",
        "t.toml", "t");
    EXPECT_EQ(scene.cache.densityVoxelSize, 0.05);
    EXPECT_EQ(scene.cache.densityScale, 3.0);
    EXPECT_EQ(scene.cache.densityDustWeight, 0.25);
    EXPECT_EQ(scene.cache.densityRadiusScale, 4.0);
    EXPECT_EQ(scene.cache.windVoxelSize, 0.2);
}

TEST(Scene, CacheRejectsBadExtraOutputValues)
{
    EXPECT_EQ(errorOf("[cache]\ndensity_scale = 0\n"),
              "t.toml:2:17: cache.density_scale: expected a number in (0, 1e+06], got 0");
    EXPECT_EQ(errorOf("[cache]\ndensity_voxel_size = -1\n"),
              "t.toml:2:22: cache.density_voxel_size: expected a number in [0, 10000], got -1");
    EXPECT_EQ(errorOf("[cache]\ndensity_radius_scale = 0.1\n"),
              "t.toml:2:24: cache.density_radius_scale: expected a number in [0.5, 100], got 0.1");
    EXPECT_EQ(errorOf("[cache]\ndensity_dust_weight = -0.5\n"),
              "t.toml:2:23: cache.density_dust_weight: expected a number in [0, 1000], got -0.5");
    // The default 20 m domain at 1 cm would be 2001³ voxels: refused at the key, before any run.
    const std::string tooFine = errorOf("[cache]\nwind_voxel_size = 0.01\n");
    EXPECT_NE(tooFine.find("t.toml:2:19: cache.wind_voxel_size:"), std::string::npos) << tooFine;
    EXPECT_NE(tooFine.find("512³"), std::string::npos) << tooFine;
    EXPECT_EQ(errorOf("[cache]\nwind_voxel_size = 0.05\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"), "(no error)");
}

TEST(Scene, EachKindChoosesItsIntegratorByName)
{
    const SceneDef scene = parseScene(
        "[smoke]\nintegrator = \"rk4\"\n[dust]\nintegrator = \"newmark\"\nnewmark_beta = 0.3\nnewmark_gamma = 0.6\n"
        "drag = 40\n[time_step]\nsafety = 0.25\nmax_step_ratio = 2\n",
        "k.toml", "k");
    EXPECT_EQ(scene.simulation.smoke.scheme, FirstOrderScheme::RK4);
    EXPECT_EQ(scene.simulation.dust.method.scheme, SecondOrderScheme::Newmark);
    EXPECT_EQ(scene.simulation.dust.method.newmark.beta, 0.3);
    EXPECT_EQ(scene.simulation.dust.method.newmark.gamma, 0.6);
    EXPECT_EQ(scene.simulation.dust.drag, 40.0);
    EXPECT_EQ(scene.simulation.timeStep.safety, 0.25);
    EXPECT_EQ(scene.simulation.timeStep.maxStepRatio, 2.0);
    // Every second-order scheme name is accepted for dust (common-explicit only when allowed).
    for (const std::string& name : secondOrderSchemeNames()) {
        const std::string extra = name == "common-explicit" ? "allow_unstable = true\n" : "";
        const SceneDef s = parseScene("[dust]\nintegrator = \"" + name + "\"\n" + extra, "n.toml", "n");
        EXPECT_EQ(secondOrderSchemeName(s.simulation.dust.method.scheme), name);
    }
}

TEST(Scene, EachKindReadsItsCollisionAndForces)
{
    const SceneDef scene = parseScene(
        "[smoke]\ncollision = \"kill\"\nbuoyancy = [0, 0, 0.3]\n[dust]\ncollision = \"stick\"\nrestitution = 0.7\n"
        "friction = 0.1\nbrownian = 0.4\n",
        "c.toml", "c");
    EXPECT_EQ(scene.simulation.smoke.collision.response, CollisionResponse::Kill);
    EXPECT_EQ(scene.simulation.smoke.buoyancy.z, 0.3);
    EXPECT_EQ(scene.simulation.dust.collision.response, CollisionResponse::Stick);
    EXPECT_EQ(scene.simulation.dust.collision.restitution, 0.7);
    EXPECT_EQ(scene.simulation.dust.collision.friction, 0.1);
    EXPECT_EQ(scene.simulation.dust.brownian, 0.4);
    const SceneDef defaults = parseScene("", "d.toml", "d");
    EXPECT_EQ(defaults.simulation.dust.collision.response, CollisionResponse::Bounce);
    EXPECT_EQ(defaults.simulation.dust.collision.restitution, 0.2);
    EXPECT_EQ(defaults.simulation.dust.collision.friction, 0.4);
}

TEST(Scene, IntegratorErrorsNameTheKey)
{
    EXPECT_EQ(errorOf("[dust]\nintegrator = \"common-explicit\"\n"),
              "t.toml:2:14: dust.integrator: \"common-explicit\" is unstable on springs for every time step (see "
              "`windfx schemes`); set allow_unstable = true to use it anyway");
    EXPECT_EQ(errorOf("[dust]\nnewmark_beta = 0.1\n"),
              "t.toml:2:16: dust.newmark_beta: only used with integrator = \"newmark\", got "
              "\"staggered-implicit-explicit\"");
    EXPECT_EQ(errorOf("[scene]\nintegrator = \"rk2\"\n"),
              "t.toml:2:14: scene.integrator: the integrator is chosen per particle kind: [smoke] integrator or "
              "[dust] integrator");
    EXPECT_EQ(errorOf("[time_step]\nsafety = 1.5\n"),
              "t.toml:2:10: time_step.safety: expected a number in (0, 1], got 1.5");
    const std::string unknown = errorOf("[dust]\nintegrator = \"leapfrog\"\n");
    EXPECT_NE(unknown.find("dust.integrator: expected one of \"forward-euler\""), std::string::npos) << unknown;
}

TEST(Scene, EmitterNamesAreUniqueWordsBecauseTheyAreGroups)
{
    const SceneDef scene = parseScene("[[emitter]]\n[[emitter]]\nname = \"b\"\n[[emitter]]\n", "n.toml", "n");
    EXPECT_EQ(scene.simulation.emitters[0].def.name, "emitter0");
    EXPECT_EQ(scene.simulation.emitters[1].def.name, "b");
    EXPECT_EQ(scene.simulation.emitters[2].def.name, "emitter2");
    EXPECT_EQ(errorOf("[[emitter]]\nname = \"a\"\n[[emitter]]\nname = \"a\"\n"),
              "t.toml:4:8: emitter[1].name: \"a\" already names emitter 0; emitter names are point groups and must "
              "differ");
    EXPECT_EQ(errorOf("[[emitter]]\nname = \"dust\"\n"),
              "t.toml:2:8: emitter[0].name: \"dust\" is the group of a particle kind; name the emitter otherwise");
    EXPECT_EQ(errorOf("[[emitter]]\nname = \"a b\"\n"),
              "t.toml:2:8: emitter[0].name: expected 1-64 characters from A-Z a-z 0-9 _, got \"a b\"");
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
