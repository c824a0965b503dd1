#include "emitters/particle_appearance.h"

namespace windfx {

ParticleAppearance::ParticleAppearance(const std::vector<Look>& emitters, std::uint64_t seed)
{
    for (std::size_t i = 0; i < emitters.size(); ++i) {
        const Look& look = emitters[i];
        mEmitters.push_back({CounterRng::emitterKey(seed, static_cast<std::uint32_t>(i)), look.pscale,
                             look.pscaleSpread, look.color, look.colorSpread, look.shapeDraws + kPscaleDraw,
                             look.shapeDraws + kBrightnessDraw});
    }
}

}  // namespace windfx
