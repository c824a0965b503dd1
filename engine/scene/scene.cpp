#include "engine/scene/scene.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <tuple>

#include "core/digest.h"
#include "core/errors.h"
#include "core/preset_table.h"
#include "engine/cache/wind_grid.h"
#include "engine/scene/builtin_presets.h"
#include "engine/scene/force_tables.h"
#include "engine/scene/kind_tables.h"

namespace windfx {

namespace {

bool isValidName(const std::string& name)
{
    if (name.empty() || name.size() > 64) return false;
    for (char c : name) {
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
    }
    return true;
}

EmitterEntry parseEmitter(const PresetTable& table, std::size_t index, const std::string& presetDirectory)
{
    EmitterEntry entry;
    const std::string kind = table.choice("kind", "smoke", {"smoke", "dust", "leaves"});
    entry.kind = kind == "dust" ? ParticleKind::Dust : kind == "leaves" ? ParticleKind::Leaves : ParticleKind::Smoke;
    entry.def = parseEmitterDef(table, presetDirectory);
    // The name is a point group in the cache: a word, and unique (checked by the caller).
    if (!table.has("name")) entry.def.name = "emitter" + std::to_string(index);
    bool word = !entry.def.name.empty() && entry.def.name.size() <= 64;
    for (char c : entry.def.name) word = word && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!word) table.fail("name", "expected 1-64 characters from A-Z a-z 0-9 _, got \"" + entry.def.name + "\"");
    if (entry.def.name == "smoke" || entry.def.name == "dust" || entry.def.name == "leaves") {
        table.fail("name", "\"" + entry.def.name + "\" is the group of a particle kind; name the emitter otherwise");
    }
    return entry;
}

}  // namespace

SceneDef parseScene(std::string_view toml, const std::string& file, const std::string& defaultName,
                    const std::string& presetDirectory, const std::vector<std::string>& overrides)
{
    PresetDocument document(toml, file, overrides);
    const PresetTable root = document.root();
    SceneDef scene;
    scene.name = defaultName;
    Digest digest;
    digest.add(toml);
    for (const std::string& o : overrides) digest.add("\n--set ").add(o);
    scene.presetDigest = digest.value();

    if (auto t = root.table("scene")) {
        scene.name = t->string("name", scene.name);
        if (!isValidName(scene.name))
            t->fail("name", "expected 1-64 characters from A-Z a-z 0-9 _ -, got \"" + scene.name + "\"");
        scene.simulation.fps = t->number("fps", scene.simulation.fps, Range{0.0, 1000.0, true});
        std::tie(scene.firstFrame, scene.lastFrame) =
            t->integerPair("frames", {scene.firstFrame, scene.lastFrame}, 1, 1000000);
        scene.simulation.substeps = static_cast<int>(t->integer("substeps", scene.simulation.substeps, 1, 1000));
        scene.simulation.maxParticles = static_cast<std::uint64_t>(t->integer(
            "max_particles", static_cast<std::int64_t>(scene.simulation.maxParticles), 1, std::int64_t(1) << 40));
        const double particleScale = t->number("particle_scale", 1.0, Range{0.0, 1000.0, true});
        scene.particleScale = particleScale;
        scene.simulation.seed = static_cast<std::uint64_t>(t->integer(
            "seed", static_cast<std::int64_t>(scene.simulation.seed), 0, std::numeric_limits<std::int64_t>::max()));
        if (t->has("integrator")) {
            t->fail("integrator",
                    "the integrator is chosen per particle kind: [smoke] integrator or [dust] integrator");
        }
        t->finish();
    }
    if (!isValidName(scene.name)) {
        throw InputError(file + ": scene.name: \"" + scene.name +
                         "\" is not a valid name (1-64 characters from A-Z a-z 0-9 _ -); set [scene] name");
    }
    const std::optional<PresetTable> cacheTable = root.table("cache");
    if (cacheTable) {
        const PresetTable& t = *cacheTable;
        CacheOptions& c = scene.cache;
        c.voxelSize = t.number("voxel_size", c.voxelSize, Range::between(0.0, 1e4));
        c.pointsPerVoxel = t.number("points_per_voxel", c.pointsPerVoxel, Range{0.0, 1e6, true});
        c.upAxis = t.choice("up_axis", std::string(upAxisName(c.upAxis)), {"z", "y"}) == "y" ? UpAxis::Y : UpAxis::Z;
        c.positionCodec = *positionCodecFromName(
            t.choice("position_codec", std::string(codecName(c.positionCodec)), positionCodecNames()));
        c.velocityCodec = *vectorCodecFromName(
            t.choice("velocity_codec", std::string(codecName(c.velocityCodec)), vectorCodecNames()));
        c.colorCodec =
            *colorCodecFromName(t.choice("color_codec", std::string(codecName(c.colorCodec)), colorCodecNames()));
        c.scalarCodec =
            *scalarCodecFromName(t.choice("scalar_codec", std::string(codecName(c.scalarCodec)), scalarCodecNames()));
        c.densityVoxelSize = t.number("density_voxel_size", c.densityVoxelSize, Range::between(0.0, 1e4));
        c.densityScale = t.number("density_scale", c.densityScale, Range{0.0, 1e6, true});
        c.densityDustWeight = t.number("density_dust_weight", c.densityDustWeight, Range::between(0.0, 1e3));
        c.densityRadiusScale = t.number("density_radius_scale", c.densityRadiusScale, Range::between(0.5, 100.0));
        c.windVoxelSize = t.number("wind_voxel_size", c.windVoxelSize, Range::between(0.0, 1e4));
        c.hitAttributes = t.boolean("hit_attributes", c.hitAttributes);
        scene.simulation.recordHits = c.hitAttributes;
        t.finish();
    }
    if (auto t = root.table("domain")) {
        scene.simulation.domainMin = t->vec3("min", scene.simulation.domainMin, Range::between(-1e6, 1e6));
        scene.simulation.domainMax = t->vec3("max", scene.simulation.domainMax, Range::between(-1e6, 1e6));
        scene.simulation.killOutsideDomain = t->boolean("kill_outside", scene.simulation.killOutsideDomain);
        for (int a = 0; a < 3; ++a) {
            if (!(scene.simulation.domainMax[a] > scene.simulation.domainMin[a]))
                t->fail("max", "every component of max must exceed min");
        }
        t->finish();
    }
    if (cacheTable) {
        // Checked here, where the [domain] the wind grid covers is known.
        const WindGridOptions wind = windFrameOptions(scene, 0.0);
        if (windGridVoxelCount(wind) > kMaxWindGridVoxels) {
            cacheTable->fail("wind_voxel_size", std::to_string(scene.cache.windVoxelSize) +
                                                    " m would need more than 512³ voxels over the [domain]");
        }
    }
    if (auto t = root.table("smoke")) scene.simulation.smoke = parseSmokeDef(*t);
    if (auto t = root.table("dust")) scene.simulation.dust = parseDustDef(*t);
    if (auto t = root.table("leaves")) scene.simulation.leaves = parseLeafDef(*t);
    if (auto t = root.table("time_step")) scene.simulation.timeStep = parseTimeStepSettings(*t);
    if (auto t = root.table("wind")) scene.simulation.wind = parseWindField(*t, presetDirectory, scene.simulation.fps);
    for (const PresetTable& t : root.tableArray("emitter")) {
        scene.simulation.emitters.push_back(parseEmitter(t, scene.simulation.emitters.size(), presetDirectory));
        for (std::size_t e = 0; e + 1 < scene.simulation.emitters.size(); ++e) {
            if (scene.simulation.emitters[e].def.name == scene.simulation.emitters.back().def.name) {
                t.fail("name", "\"" + scene.simulation.emitters.back().def.name + "\" already names emitter " +
                                   std::to_string(e) + "; emitter names are point groups and must differ");
            }
        }
    }
    if (scene.simulation.emitters.size() > 0xffff) root.fail("emitter", "at most 65535 emitters");
    std::vector<ForceEmitter> forceEmitters;
    for (const EmitterEntry& e : scene.simulation.emitters)
        forceEmitters.push_back({e.def.name, e.kind != ParticleKind::Smoke});
    scene.simulation.forces = parseForces(root, forceEmitters);
    root.finish();
    const double particleScale = scene.particleScale;
    scene.particleScale = 1.0;
    scaleParticleCount(scene, particleScale);
    return scene;
}

SceneDef loadScene(const std::string& presetOrPath, const std::vector<std::string>& overrides)
{
    if (const BuiltinPreset* builtin = findBuiltinPreset(presetOrPath)) {
        SceneDef scene =
            parseScene(builtin->toml, std::string(builtin->name) + ".toml", std::string(builtin->name), "", overrides);
        scene.source = "builtin:" + std::string(builtin->name);
        return scene;
    }
    const std::filesystem::path path(presetOrPath);
    const bool looksLikePath = path.has_extension() || presetOrPath.find('/') != std::string::npos;
    if (!looksLikePath) {
        std::vector<std::string> names;
        for (const BuiltinPreset& p : builtinPresets()) names.emplace_back(p.name);
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        const std::string hint = closestMatch(presetOrPath, names);
        throw InputError("unknown preset \"" + presetOrPath + "\"" +
                         (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)") + "; built-in presets: " + list +
                         "; or give a path to a .toml file");
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw InputError(presetOrPath + ": preset file not found");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(presetOrPath + ": cannot read preset file");
    std::ostringstream text;
    text << in.rdbuf();
    SceneDef scene = parseScene(text.str(), presetOrPath, path.stem().string(), path.parent_path().string(), overrides);
    scene.source = presetOrPath;
    return scene;
}

WindGridOptions windFrameOptions(const SceneDef& scene, double time)
{
    return windFrameOptions(scene.simulation.domainMin, scene.simulation.domainMax, scene.cache, time);
}

void scaleParticleCount(SceneDef& scene, double scale)
{
    for (EmitterEntry& e : scene.simulation.emitters) {
        e.def.rate *= scale;
        for (RateKey& key : e.def.rateKeys) key.rate *= scale;
        for (Burst& burst : e.def.bursts)
            burst.count = static_cast<std::uint64_t>(std::llround(double(burst.count) * scale));
    }
    scene.particleScale *= scale;
}

std::string SceneDef::describe() const
{
    std::ostringstream os;
    os << "scene \"" << name << "\" from " << source << ": frames=" << firstFrame << "-" << lastFrame << " "
       << simulation.describe();
    return os.str();
}

}  // namespace windfx
