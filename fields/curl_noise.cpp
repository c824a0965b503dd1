#include "fields/curl_noise.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/errors.h"
#include "core/preset_table.h"
#include "fields/smooth_step.h"

namespace windfx {

CurlNoiseDef parseCurlNoiseDef(const PresetTable& table)
{
    CurlNoiseDef def;
    def.amplitude = table.number("amplitude", def.amplitude, Range::between(0.0, 1e4));
    def.featureSize = table.number("feature_size", def.featureSize, Range::above(0.0));
    def.octaves = static_cast<int>(table.integer("octaves", def.octaves, 1, 12));
    def.lacunarity = table.number("lacunarity", def.lacunarity, Range::between(1.0, 8.0));
    def.gain = table.number("gain", def.gain, Range::between(0.0, 1.0));
    def.drift = table.vec3("drift", def.drift, Range::between(-1e4, 1e4));
    def.seed = static_cast<std::uint32_t>(table.integer("seed", def.seed, 0, 0xffffffffLL));
    def.scale = table.vec3("scale", def.scale, Range{0.0, 1e4, true});
    def.evolution = table.number("evolution", def.evolution, Range::between(0.0, 1e6));
    def.advectWithWind = table.boolean("advect_with_wind", def.advectWithWind);
    table.finish();
    return def;
}

CurlNoise::CurlNoise(const CurlNoiseDef& def) : mDef(def)
{
    if (def.octaves < 1 || def.octaves > kMaxOctaves)
        throw InputError("curl noise: octaves = " + std::to_string(def.octaves) + ": expected 1 to 12");
    for (int o = 0; o < def.octaves; ++o) {
        Octave octave{};
        octave.frequency = std::pow(def.lacunarity, o) / def.featureSize;
        octave.amplitude = def.amplitude * std::pow(def.gain, o);
        // A distinct, decorrelated lattice per (seed, octave).
        octave.seed =
            detail::hash32(def.seed * 0x9e3779b9U + static_cast<std::uint32_t>(o) * 0x85ebca6bU + 0x2545f491U);
        mOctaves.push_back(octave);
    }
}

int CurlNoise::layersAt(double time, Layer layers[2]) const
{
    if (mDef.evolution <= 0.0) {
        layers[0] = {0, 1.0};
        return 1;
    }
    const double phase = time / mDef.evolution;
    const double slot = std::floor(phase);
    const double theta = 0.5 * std::numbers::pi * smootherstep(phase - slot).f;
    // Offset slot numbers so that no evolving layer reuses the frozen pattern's seeds (slot 0).
    const auto k = static_cast<std::int64_t>(slot) + (std::int64_t(1) << 40);
    layers[0] = {k, std::cos(theta)};
    layers[1] = {k + 1, std::sin(theta)};
    return 2;
}

std::string CurlNoise::describe() const
{
    std::ostringstream os;
    os << "curl noise amplitude=" << mDef.amplitude << " m/s feature_size=" << mDef.featureSize
       << " m octaves=" << mDef.octaves << " lacunarity=" << mDef.lacunarity << " gain=" << mDef.gain
       << " drift=" << mDef.drift << " m/s seed=" << mDef.seed << " scale=" << mDef.scale
       << " evolution=" << mDef.evolution << " s" << (mDef.advectWithWind ? " advected with the wind" : "");
    return os.str();
}

}  // namespace windfx
