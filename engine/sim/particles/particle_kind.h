#pragma once
// The three kinds of particle (DESIGN.md): smoke follows the wind (first order), dust and leaves
// are carried by drag (second order), leaves also turn. Each kind names its point group in a frame.
#include <string_view>

namespace windfx {

enum class ParticleKind { Smoke, Dust, Leaves };

/// "smoke", "dust" or "leaves": the preset's word and the frame's point group.
constexpr std::string_view particleKindName(ParticleKind kind)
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

}  // namespace windfx
