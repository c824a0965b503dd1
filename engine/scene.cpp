#include "engine/scene.h"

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
#include "engine/builtin_presets.h"
#include "engine/second_order_keys.h"
#include "engine/wind_grid.h"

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

SmokeDef parseSmoke(const PresetTable& t)
{
    SmokeDef smoke;
    const std::string integrator =
        t.choice("integrator", std::string(firstOrderSchemeName(smoke.scheme)), firstOrderSchemeNames());
    smoke.scheme = *firstOrderSchemeFromName(integrator);
    smoke.buoyancy = t.vec3("buoyancy", smoke.buoyancy, Range::between(-1e3, 1e3));
    smoke.collision = parseCollisionDef(t, smoke.collision);
    t.finish();
    return smoke;
}

DustDef parseDust(const PresetTable& t)
{
    DustDef dust;
    const SecondOrderKeys keys = parseSecondOrderKeys(t, {dust.method, dust.allowUnstable, dust.newton});
    dust.method = keys.method, dust.allowUnstable = keys.allowUnstable, dust.newton = keys.newton;
    dust.drag = t.number("drag", dust.drag, Range::between(0.0, 1e6));
    dust.quadraticDrag = t.number("quadratic_drag", dust.quadraticDrag, Range::between(0.0, 1e4));
    dust.gravity = t.vec3("gravity", dust.gravity, Range::between(-1e4, 1e4));
    dust.collision = parseCollisionDef(t, dust.collision);
    dust.brownian = t.number("brownian", dust.brownian, Range::between(0.0, 1e3));
    t.finish();
    return dust;
}

TimeStepSettings parseTimeStep(const PresetTable& t)
{
    TimeStepSettings s;
    s.safety = t.number("safety", s.safety, Range{0.0, 1.0, true});
    s.springSafety = t.number("spring_safety", s.springSafety, Range{0.0, 1.0, true});
    s.landing = t.choice("landing", "even", {"even", "notes"}) == "notes" ? StepLanding::Notes : StepLanding::Even;
    s.cfl = t.number("cfl", s.cfl, Range{0.0, 100.0, true});
    s.maxStepRatio = t.number("max_step_ratio", s.maxStepRatio, Range::between(1.0, 10.0));
    s.maxStepsPerFrame = static_cast<int>(t.integer("max_steps_per_frame", s.maxStepsPerFrame, 1, 10000000));
    s.cohorts = static_cast<std::uint32_t>(t.integer("cohorts", s.cohorts, 1, 4096));
    t.finish();
    return s;
}

}  // namespace

std::string_view particleKindName(ParticleKind kind)
{
    switch (kind) {
        case ParticleKind::Smoke:
            return "smoke";
        case ParticleKind::Dust:
            return "dust";
        case ParticleKind::Leaves:
            return "leaves";
    }
    return "smoke";
}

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
        scene.fps = t->number("fps", scene.fps, Range{0.0, 1000.0, true});
        std::tie(scene.firstFrame, scene.lastFrame) =
            t->integerPair("frames", {scene.firstFrame, scene.lastFrame}, 1, 1000000);
        scene.substeps = static_cast<int>(t->integer("substeps", scene.substeps, 1, 1000));
        scene.maxParticles = static_cast<std::uint64_t>(
            t->integer("max_particles", static_cast<std::int64_t>(scene.maxParticles), 1, std::int64_t(1) << 40));
        const double particleScale = t->number("particle_scale", 1.0, Range{0.0, 1000.0, true});
        scene.particleScale = particleScale;
        scene.seed = static_cast<std::uint64_t>(
            t->integer("seed", static_cast<std::int64_t>(scene.seed), 0, std::numeric_limits<std::int64_t>::max()));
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
        t.finish();
    }
    if (auto t = root.table("domain")) {
        scene.domainMin = t->vec3("min", scene.domainMin, Range::between(-1e6, 1e6));
        scene.domainMax = t->vec3("max", scene.domainMax, Range::between(-1e6, 1e6));
        scene.killOutsideDomain = t->boolean("kill_outside", scene.killOutsideDomain);
        for (int a = 0; a < 3; ++a) {
            if (!(scene.domainMax[a] > scene.domainMin[a])) t->fail("max", "every component of max must exceed min");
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
    if (auto t = root.table("smoke")) scene.smoke = parseSmoke(*t);
    if (auto t = root.table("dust")) scene.dust = parseDust(*t);
    if (auto t = root.table("leaves")) scene.leaves = parseLeafDef(*t);
    if (auto t = root.table("time_step")) scene.timeStep = parseTimeStep(*t);
    if (auto t = root.table("wind")) scene.wind = parseWindField(*t, presetDirectory);
    for (const PresetTable& t : root.tableArray("emitter")) {
        scene.emitters.push_back(parseEmitter(t, scene.emitters.size(), presetDirectory));
        for (std::size_t e = 0; e + 1 < scene.emitters.size(); ++e) {
            if (scene.emitters[e].def.name == scene.emitters.back().def.name) {
                t.fail("name", "\"" + scene.emitters.back().def.name + "\" already names emitter " + std::to_string(e) +
                                   "; emitter names are point groups and must differ");
            }
        }
    }
    if (scene.emitters.size() > 0xffff) root.fail("emitter", "at most 65535 emitters");
    std::vector<ForceEmitter> forceEmitters;
    for (const EmitterEntry& e : scene.emitters) forceEmitters.push_back({e.def.name, e.kind != ParticleKind::Smoke});
    scene.forces = parseForces(root, forceEmitters);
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

void scaleParticleCount(SceneDef& scene, double scale)
{
    for (EmitterEntry& e : scene.emitters) {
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
    os << "scene \"" << name << "\" from " << source << ": fps=" << fps << " frames=" << firstFrame << "-" << lastFrame
       << " substeps=" << substeps << " seed=" << seed << " smoke integrator=" << firstOrderSchemeName(smoke.scheme)
       << " dust integrator=" << secondOrderSchemeName(dust.method.scheme)
       << " leaves integrator=" << secondOrderSchemeName(leaves.method.scheme) << "\n"
       << wind.describe();
    if (!forces.empty()) os << "\n" << forces.describe();
    for (const EmitterEntry& e : emitters)
        os << "\n  emitter \"" << e.def.name << "\" (" << emitterShapeName(e.def.shape) << ", "
           << particleKindName(e.kind) << ")";
    return os.str();
}

}  // namespace windfx
