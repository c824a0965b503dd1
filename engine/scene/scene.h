#pragma once
// A scene: everything a preset defines, validated. Built from TOML by parseScene().
//
// Preset table [scene]
// | key        | type     | unit | default  | range        | meaning                                  |
// |------------|----------|------|----------|--------------|------------------------------------------|
// | name       | string   | —    | file stem| [A-Za-z0-9_-]| names the cache files and metadata       |
// | fps        | number   | 1/s  | 24       | (0, 1000]    | frames per second                        |
// | frames     | [int,int]| —    | [1, 48]  | 1 ≤ a ≤ b    | first and last frame written             |
// | substeps   | integer  | —    | 4        | [1, 1000]    | integration steps per frame              |
// | seed       | integer  | —    | 1        | [0, 2⁶³)     | emission randomness (--seed overrides)   |
// | max_particles | integer | —   | 100000000 | [1, 2⁴⁰]    | live particles at most; births beyond are dropped and reported |
// | particle_scale | number | —    | 1        | (0, 1000]    | the particle-count knob: multiplies every emitter's rate, rate keys and bursts |
//
// `substeps` is the user's cap on the step, Δt ≤ 1/(fps · substeps); each kind takes smaller
// steps when its own limits need them (engine/sim/schemes/step_controller.h), so a frame has at least `substeps`.
//
// Preset table [smoke]: engine/sim/kinds/smoke_kind.h; [dust]: dust_kind.h; [leaves]: leaf_kind.h.
//
// Preset table [time_step]: how every kind chooses its steps (engine/sim/schemes/step_controller.h)
// | key                 | type    | unit | default | range       | meaning                                   |
// |---------------------|---------|------|---------|-------------|-------------------------------------------|
// | safety              | number  | —    | 0.5     | (0, 1]      | fraction of the drag and CFL limits       |
// | spring_safety       | number  | —    | 0.25    | (0, 1]      | fraction of the spring limit 2/√K         |
// | landing             | string  | —    | "even"  | even, notes | how a frame's last steps land on it       |
// | cfl                 | number  | —    | 1       | (0, 100]    | smallest wind features crossed per step   |
// | max_step_ratio      | number  | —    | 1.5     | [1, 10]     | largest growth from one step to the next  |
// | max_steps_per_frame | integer | —    | 100000  | [1, 1e7]    | a frame needing more is a runtime error   |
// | cohorts             | integer | —    | 64      | [1, 4096]   | independent shares of the births, each with its own steps (cohort.h); the most shards a run splits into |
//
// Preset table [domain]: the region the effect lives in (verification and wind grids sample it)
// | key          | type | unit | default       | meaning                                    |
// |--------------|------|------|---------------|--------------------------------------------|
// | min          | vec3 | m    | [-10, -10, 0] | lower corner                               |
// | max          | vec3 | m    | [10, 10, 10]  | upper corner                               |
// | kill_outside | bool | —    | true          | particles that leave the domain die        |
//
// Preset table [cache]
// | key              | type   | unit | default   | range                      | meaning                          |
// |------------------|--------|------|-----------|----------------------------|----------------------------------|
// | voxel_size       | number | m    | 0         | ≥ 0                        | point-grid voxel size; 0 = automatic |
// | points_per_voxel | number | —    | 8         | > 0                        | target density for the automatic size |
// | up_axis          | string | —    | "z"       | z, y                       | frame written; y: (x,y,z) → (x,z,−y) |
// | position_codec   | string | —    | "fixed16" | fixed16, fixed8, float     | how P is stored                  |
// | velocity_codec   | string | —    | "float"   | float, half                | how v, w, hitnml, hitv are stored |
// | color_codec      | string | —    | "float"   | float, half, unit8, unit16 | how Cd is stored; unit* clamp to [0, 1] |
// | scalar_codec     | string | —    | "float"   | float, half                | how age, life, pscale are stored |
// | density_voxel_size | number | m  | 0       | [0, 10⁴] | density grid voxel size; 0 = automatic (density_grid.h) |
// | density_scale    | number | —    | 1       | (0, 10⁶] | fog density of one particle's sphere    |
// | density_dust_weight | number | — | 1       | [0, 10³] | dust's density relative to smoke's; 0 = none |
// | density_radius_scale | number | — | 2      | [0.5, 100] | splat radius in pscales (≥ 2 voxels)  |
// | wind_voxel_size  | number | m    | 0       | [0, 10⁴] | wind grid voxel size; 0 = longest [domain] side / 64; ≤ 512³ voxels |
// | hit_attributes   | bool   | —    | false   |          | frames carry hitpos, hitnml, hitv, hittime (−1: no hit) |
// The codecs and their errors: engine/cache/cache_codecs.h and docs/CACHE.md.
//
// [[attractor]] and [[spring]] are described in engine/sim/particles/forces.h.
//
// [wind] is described in fields/wind_field.h, [[emitter]] in emitters/ (shape) and below (kind):
// | key   | type   | default  | meaning                                  |
// |-------|--------|----------|------------------------------------------|
// | shape | string | "sphere" | emitter shape: sphere                    |
// | kind  | string | "smoke"  | particle kind: smoke, dust or leaves     |
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/cache/cache_options.h"
#include "engine/cache/wind_grid.h"
#include "engine/sim/simulation_def.h"

namespace windfx {

struct SceneDef {
    std::string name;                // preset name, used in file names and metadata
    std::string source;              // where it came from: "builtin:smoke" or a file path
    std::uint64_t presetDigest = 0;  // of the preset text: a resumed run must be given the same preset
    std::int64_t firstFrame = 1;     // the frames written
    std::int64_t lastFrame = 48;
    double particleScale = 1.0;  // applied to the emitters by scaleParticleCount()
    SimulationDef simulation;    // what is simulated
    CacheOptions cache;          // how its frames are written

    std::string describe() const;
};

/// The grid of the scene's per-frame wind files at `time` (s): its [domain], [cache]
/// wind_voxel_size and up axis.
WindGridOptions windFrameOptions(const SceneDef& scene, double time);

/// Multiplies every emitter's rate, rate keys and bursts (rounded) by `scale` and records it in
/// scene.particleScale: the one knob for how many particles an effect has.
void scaleParticleCount(SceneDef& scene, double scale);

/// Parses and validates preset text. `file` names it in messages; `defaultName` is used
/// when the preset sets no [scene] name; relative file paths in it (level sets) are resolved
/// against `presetDirectory`. `overrides` are `--set key.path=value` assignments applied to the
/// text first (PresetDocument) and validated with it; they are part of presetDigest.
SceneDef parseScene(std::string_view toml, const std::string& file, const std::string& defaultName,
                    const std::string& presetDirectory = "", const std::vector<std::string>& overrides = {});

/// A built-in preset by name, or a .toml file by path, with `--set` overrides. Throws InputError
/// when neither exists.
SceneDef loadScene(const std::string& presetOrPath, const std::vector<std::string>& overrides = {});

}  // namespace windfx
