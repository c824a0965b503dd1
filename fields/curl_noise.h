#pragma once
// Curl noise (Bridson, Hourihan & Nordenstam, SIGGRAPH 2007): three independent channels of
// gradient noise form a vector potential ψ, summed over octaves; u = ∇×ψ is turbulent and
// exactly divergence-free.
//
// In time the pattern drifts, ψ(x − d t) — with `advect_with_wind` d also includes the mean of
// the uniform flows, so the eddies ride the breeze — and, with `evolution` T > 0, it changes
// shape: time is cut into slots of length T and each slot k has its own independent pattern
// ψ_k; within a slot the wind is cos θ ψ_k + sin θ ψ_{k+1}, θ = π/2 · smootherstep(t/T − k).
// The weights keep the variance constant (cos² + sin² = 1) and are C² in t, and a linear
// combination of potentials is a potential: still exactly divergence-free.
//
// `scale` stretches the pattern per axis (anisotropy): n is evaluated at f (x − d t) / scale,
// so scale = [1, 1, 0.3] gives flat, pancake-like eddies.
//
// Octave o has spatial frequency f_o = lacunarity^o / feature_size and velocity scale
// A_o = amplitude · gain^o. Scaling ψ_o by A_o / f_o makes ∇×ψ_o of order A_o whatever the
// frequency, so `amplitude` is a speed:
//   ψ_o(x) = (A_o / f_o) n(f_o x),   ∂ψ_o = A_o ∂n,   ∂²ψ_o = A_o f_o ∂²n.
//
// Preset table [[wind.curl_noise]]
// | key          | type    | unit | default   | range     | meaning                                  |
// |--------------|---------|------|-----------|-----------|------------------------------------------|
// | amplitude    | number  | m/s  | 1.0       | [0, 1e4]  | speed scale of the first octave          |
// | feature_size | number  | m    | 2.0       | > 0       | wavelength of the first octave           |
// | octaves      | integer | —    | 3         | [1, 12]   | number of octaves summed                 |
// | lacunarity   | number  | —    | 2.0       | [1, 8]    | frequency ratio between octaves          |
// | gain         | number  | —    | 0.5       | [0, 1]    | amplitude ratio between octaves          |
// | drift        | vec3    | m/s  | [0, 0, 0] |           | velocity the pattern is carried with     |
// | seed         | integer | —    | 0         | [0, 2³²)  | picks the pattern (independent of --seed)|
// | scale        | vec3    | —    | [1, 1, 1] | > 0       | per-axis stretch of the pattern          |
// | evolution    | number  | s    | 0         | ≥ 0       | time for the pattern to renew; 0 = frozen|
// | advect_with_wind | bool | —   | false     |           | add the mean uniform wind to the drift   |
//
//   [[wind.curl_noise]]
//   amplitude = 1.2
//   feature_size = 1.5
//   octaves = 3
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "core/vec3.h"
#include "fields/gradient_noise.h"
#include "fields/potential_jet.h"

namespace windfx {

class PresetTable;

struct CurlNoiseDef {
    double amplitude = 1.0;    // m/s
    double featureSize = 2.0;  // m
    int octaves = 3;
    double lacunarity = 2.0;
    double gain = 0.5;
    Vec3d drift{0.0, 0.0, 0.0};  // m/s
    std::uint32_t seed = 0;
    Vec3d scale{1.0, 1.0, 1.0};
    double evolution = 0.0;  // s; 0 = frozen pattern
    bool advectWithWind = false;
};

CurlNoiseDef parseCurlNoiseDef(const PresetTable& table);

class CurlNoise {
public:
    explicit CurlNoise(const CurlNoiseDef& def);

    /// The mean wind added to the drift when advect_with_wind is set (WindField sets it).
    void setMeanWind(const Vec3d& wind) { mMeanWind = wind; }

    /// As accumulate<JetOrder::First, float>, but sets ψ and ∇ψ of the block's points rather than
    /// adding to them: the first term of a jet needs no zeroed jet.
    void setFirst(const PositionBlock<float>& x, double time, PotentialJetBlock<float>& jet) const
    {
        jet.count = x.count;
        accumulate<JetOrder::First>(x, time, jet, true);
    }

    template <JetOrder Order, class T>
    void accumulate(const PositionBlock<T>& x, double time, PotentialJetBlock<T>& jet, bool overwrite = false) const
    {
        const Vec3d drift = mDef.advectWithWind ? mDef.drift + mMeanWind : mDef.drift;
        const T offset[3] = {T(drift.x * time), T(drift.y * time), T(drift.z * time)};
        const T inv[3] = {T(1.0 / mDef.scale.x), T(1.0 / mDef.scale.y), T(1.0 / mDef.scale.z)};
        Layer layers[2];
        const int layerCount = layersAt(time, layers);
        if constexpr (Order == JetOrder::First && std::is_same_v<T, float>) {
            // Advection's case: the SIMD kernel, same function in float (simd_kernels.h).
            NoiseOctaveKernel octaves[2 * kMaxOctaves];
            int count = 0;
            for (int l = 0; l < layerCount; ++l) {
                for (const Octave& octave : mOctaves) {
                    const T f = T(octave.frequency), a = T(octave.amplitude * layers[l].weight);
                    octaves[count++] = {{f * inv[0], f * inv[1], f * inv[2]},
                                        a / f,
                                        {a * inv[0], a * inv[1], a * inv[2]},
                                        layerSeed(octave.seed, layers[l].slot)};
                }
            }
            FirstJetBlockRef block = firstJetBlock(x, jet);
            block.overwrite = overwrite;
            simdKernels().curlNoiseFirst(octaves, count, offset, block);
            return;
        }
        if (overwrite) jet.clear(x.count, Order);  // not the kernel's case: zero, then add
        for (int l = 0; l < layerCount; ++l) {
            for (const Octave& octave : mOctaves) {
                const std::uint32_t seed = layerSeed(octave.seed, layers[l].slot);
                const T f = T(octave.frequency), a = T(octave.amplitude * layers[l].weight);
                const T psiScale = a / f, hessScale = a * f;
                const T fx = f * inv[0], fy = f * inv[1], fz = f * inv[2];
                for (std::size_t p = 0; p < x.count; ++p) {
                    NoiseJet<T> n[3];
                    gradientNoise3<T, Order == JetOrder::Second>(fx * (x.x[p] - offset[0]), fy * (x.y[p] - offset[1]),
                                                                 fz * (x.z[p] - offset[2]), seed, n);
                    for (int c = 0; c < 3; ++c) {
                        jet.psi[c][p] += psiScale * n[c].value;
                        for (int j = 0; j < 3; ++j) jet.grad[c][j][p] += a * inv[j] * n[c].grad[j];
                        if constexpr (Order == JetOrder::Second) {
                            for (int j = 0; j < 3; ++j)
                                for (int k = j; k < 3; ++k) {
                                    const int h = hessianIndex(j, k);
                                    jet.hess[c][h][p] += hessScale * n[c].hess[h] * inv[j] * inv[k];
                                }
                        }
                    }
                }
            }
        }
    }

    const CurlNoiseDef& def() const { return mDef; }
    std::string describe() const;

private:
    static constexpr int kMaxOctaves = 12;
    struct Octave {
        double frequency;    // 1/m
        double amplitude;    // m/s
        std::uint32_t seed;  // of its lattice; the three channels use three fields of its hash
    };
    struct Layer {
        std::int64_t slot;  // which time slot's pattern; 0 when the pattern is frozen
        double weight;
    };
    /// The one or two patterns active at `time` and their weights.
    int layersAt(double time, Layer layers[2]) const;
    static std::uint32_t layerSeed(std::uint32_t octaveSeed, std::int64_t slot)
    {
        if (slot == 0) return octaveSeed;
        return detail::hash32(octaveSeed ^
                              detail::hash32(static_cast<std::uint32_t>(slot) * 0x9e3779b9U + 0x632be5abU));
    }

    CurlNoiseDef mDef;
    std::vector<Octave> mOctaves;
    Vec3d mMeanWind{0.0, 0.0, 0.0};
};

}  // namespace windfx
