#pragma once
// A particle's size (pscale) and colour (Cd) as functions of its id. Its emitter draws them at
// fixed places of the particle's random sequence (after the shape's draws: lifetime, pscale,
// speed, the cone's two, brightness; Emitter::emit), so they can be found again from the id
// wherever they are needed (a frame's writer, a preview) and a simulation keeps no columns of
// them: 16 bytes per particle less, and as many less in the copy of a frame being written.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/vec3.h"
#include "emitters/counter_rng.h"

namespace windfx {

class ParticleAppearance {
public:
    /// What an emitter's particles look like (EmitterDef's keys) and how many numbers its shape
    /// draws before them (shapeDrawCount).
    struct Look {
        double pscale = 0.05, pscaleSpread = 0.0;
        Vec3d color{1.0, 1.0, 1.0};
        double colorSpread = 0.0;
        std::uint64_t shapeDraws = 0;
    };
    /// The emitters in their index order (a particle's id names its emitter: particleId) and
    /// the run's seed. particleAppearance (emitter.h) makes one from the emitters' definitions.
    ParticleAppearance(const std::vector<Look>& emitters, std::uint64_t seed);

    /// The pscale (m) and colour the particle with this id was born with.
    float pscale(std::int64_t id) const
    {
        const Emitter& e = emitterOf(id);
        const double u = CounterRng(e.key, indexOf(id)).uniformAt(e.pscaleDraw);
        return static_cast<float>(e.pscale * (e.pscaleLow + e.pscaleWidth * u));
    }
    Vec3f colour(std::int64_t id) const
    {
        const Emitter& e = emitterOf(id);
        const double u = CounterRng(e.key, indexOf(id)).uniformAt(e.brightnessDraw);
        return colourOfBrightness(e.color, e.brightnessLow + e.brightnessWidth * u);
    }
    /// The same for n ids at once (a frame's pages): the hashes of a block in SIMD
    /// (appearance_kernels.h), the same values as one at a time.
    void pscales(const std::int64_t* ids, std::size_t n, float* out) const;
    void colours(const std::int64_t* ids, std::size_t n, Vec3f* out) const;
    std::size_t emitterCount() const { return mEmitters.size(); }

    // Where the emitter draws them, after the shape's draws.
    static constexpr std::uint64_t kPscaleDraw = 2, kBrightnessDraw = 6;

    // What a draw u ∈ [0, 1) gives, as CounterRng::uniform(1 − spread, 1 + spread) makes it: the
    // one formula of Emitter::emit and of the lookups above (which keep the low end and the width).
    static double spreadLow(double spread) { return 1.0 - spread; }
    static double spreadWidth(double spread) { return (1.0 + spread) - (1.0 - spread); }
    static float pscaleOfDraw(double pscale, double spread, double u)
    {
        return static_cast<float>(pscale * (spreadLow(spread) + spreadWidth(spread) * u));
    }
    static double brightnessOfDraw(double spread, double u) { return spreadLow(spread) + spreadWidth(spread) * u; }
    static Vec3f colourOfBrightness(const Vec3d& color, double brightness)
    {
        return {static_cast<float>(color.x * brightness), static_cast<float>(color.y * brightness),
                static_cast<float>(color.z * brightness)};
    }

private:
    struct Emitter {
        std::uint64_t key = 0;  // CounterRng::emitterKey
        double pscale = 0.0, pscaleLow = 1.0, pscaleWidth = 0.0;
        Vec3d color;
        double brightnessLow = 1.0, brightnessWidth = 0.0;
        std::uint64_t pscaleDraw = 0, brightnessDraw = 0;  // the shape's draws plus kPscaleDraw, kBrightnessDraw
    };
    static constexpr std::uint64_t kIndexMask = (std::uint64_t(1) << 40) - 1;
    const Emitter& emitterOf(std::int64_t id) const { return mEmitters[static_cast<std::uint64_t>(id) >> 40]; }
    static std::uint64_t indexOf(std::int64_t id) { return static_cast<std::uint64_t>(id) & kIndexMask; }

    /// value(i, emitter, u) for each ids[i], u its draw number `draw` as uniformAt gives it: the
    /// hashes a block at a time (appearance_kernels.h).
    template <class Value>
    void forEachDraw(const std::int64_t* ids, std::size_t n, std::uint64_t Emitter::*draw, Value value) const;

    std::vector<Emitter> mEmitters;
};

}  // namespace windfx
