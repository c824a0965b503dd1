#include "emitters/particle_appearance.h"

#include <algorithm>

#include "emitters/appearance_kernels.h"

namespace windfx {

ParticleAppearance::ParticleAppearance(const std::vector<Look>& emitters, std::uint64_t seed)
{
    for (std::size_t i = 0; i < emitters.size(); ++i) {
        const Look& look = emitters[i];
        mEmitters.push_back({CounterRng::emitterKey(seed, static_cast<std::uint32_t>(i)), look.pscale,
                             spreadLow(look.pscaleSpread), spreadWidth(look.pscaleSpread), look.color,
                             spreadLow(look.colorSpread), spreadWidth(look.colorSpread), look.shapeDraws + kPscaleDraw,
                             look.shapeDraws + kBrightnessDraw});
    }
}

namespace {

constexpr std::size_t kBlock = 64;
constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;  // CounterRng's step between draws

}  // namespace

template <class Value>
void ParticleAppearance::forEachDraw(const std::int64_t* ids, std::size_t n, std::uint64_t Emitter::*draw,
                                     Value value) const
{
    const AppearanceKernels& kernels = appearanceKernels();
    std::uint64_t keys[kBlock], steps[kBlock], bits[kBlock];
    for (std::size_t first = 0; first < n; first += kBlock) {
        const std::size_t m = std::min(kBlock, n - first);
        for (std::size_t t = 0; t < m; ++t) {
            const Emitter& e = emitterOf(ids[first + t]);
            keys[t] = e.key + indexOf(ids[first + t]), steps[t] = kGolden * (e.*draw);
        }
        kernels.drawBits(keys, steps, m, bits);
        for (std::size_t t = 0; t < m; ++t)
            value(first + t, emitterOf(ids[first + t]), static_cast<double>(bits[t]) * 0x1.0p-53);
    }
}

void ParticleAppearance::pscales(const std::int64_t* ids, std::size_t n, float* out) const
{
    forEachDraw(ids, n, &Emitter::pscaleDraw, [out](std::size_t i, const Emitter& e, double u) {
        out[i] = static_cast<float>(e.pscale * (e.pscaleLow + e.pscaleWidth * u));
    });
}

void ParticleAppearance::colours(const std::int64_t* ids, std::size_t n, Vec3f* out) const
{
    forEachDraw(ids, n, &Emitter::brightnessDraw, [out](std::size_t i, const Emitter& e, double u) {
        out[i] = colourOfBrightness(e.color, e.brightnessLow + e.brightnessWidth * u);
    });
}

}  // namespace windfx
