#pragma once
// Curl noise (Bridson, Hourihan & Nordenstam, SIGGRAPH 2007): three independent channels of
// gradient noise form a vector potential ψ, summed over octaves; u = ∇×ψ is turbulent and
// exactly divergence-free. The pattern can drift with a constant velocity (ψ(x − d t)).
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
//
//   [[wind.curl_noise]]
//   amplitude = 1.2
//   feature_size = 1.5
//   octaves = 3
#include <cstdint>
#include <string>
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
};

CurlNoiseDef parseCurlNoiseDef(const PresetTable& table);

class CurlNoise {
public:
    explicit CurlNoise(const CurlNoiseDef& def);

    template <JetOrder Order, class T>
    void accumulate(const PositionBlock<T>& x, double time, PotentialJetBlock<T>& jet) const
    {
        const T ox = T(mDef.drift.x * time), oy = T(mDef.drift.y * time), oz = T(mDef.drift.z * time);
        for (const Octave& octave : mOctaves) {
            const T f = T(octave.frequency), a = T(octave.amplitude);
            const T psiScale = a / f, hessScale = a * f;
            for (std::size_t p = 0; p < x.count; ++p) {
                const T px = f * (x.x[p] - ox), py = f * (x.y[p] - oy), pz = f * (x.z[p] - oz);
                for (int c = 0; c < 3; ++c) {
                    const NoiseJet<T> n =
                        gradientNoise<T, Order == JetOrder::Second>(px, py, pz, octave.channelSeed[c]);
                    jet.psi[c][p] += psiScale * n.value;
                    for (int j = 0; j < 3; ++j) jet.grad[c][j][p] += a * n.grad[j];
                    if constexpr (Order == JetOrder::Second) {
                        for (int s = 0; s < 6; ++s) jet.hess[c][s][p] += hessScale * n.hess[s];
                    }
                }
            }
        }
    }

    const CurlNoiseDef& def() const { return mDef; }
    std::string describe() const;

private:
    struct Octave {
        double frequency;  // 1/m
        double amplitude;  // m/s
        std::uint32_t channelSeed[3];
    };
    CurlNoiseDef mDef;
    std::vector<Octave> mOctaves;
};

}  // namespace windfx
