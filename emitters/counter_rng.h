#pragma once
// Counter-based randomness: every random number is a pure function of
// (seed, emitter, particle index, draw number), never of a generator's history. Particle k of
// emitter e therefore gets the same position, lifetime and size whichever thread creates it,
// in whatever order, under whatever substep schedule.
#include <cstdint>

namespace windfx {

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

class CounterRng {
public:
    constexpr CounterRng(std::uint64_t seed, std::uint32_t emitter, std::uint64_t index)
        : CounterRng(emitterKey(seed, emitter), index)
    {
    }
    /// The same sequence from emitterKey(seed, emitter), for code that draws for many particles
    /// of one emitter.
    constexpr CounterRng(std::uint64_t emitterKey, std::uint64_t index) : mKey(mix64(emitterKey + index)) {}

    static constexpr std::uint64_t emitterKey(std::uint64_t seed, std::uint32_t emitter)
    {
        return mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ emitter);
    }

    /// The next 64 random bits of this particle's sequence.
    constexpr std::uint64_t nextBits() { return mix64(mKey + 0x9e3779b97f4a7c15ULL * ++mCounter); }

    /// Uniform in [0, 1), 53 random bits.
    constexpr double uniform() { return static_cast<double>(nextBits() >> 11) * 0x1.0p-53; }

    /// Uniform in [lo, hi).
    constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

    /// Draw number `draw` (1 for the first) of this particle's sequence as uniform() gives it,
    /// wherever the sequence is: a value drawn at a known place can be found again without the
    /// draws before it.
    constexpr double uniformAt(std::uint64_t draw) const
    {
        return static_cast<double>(mix64(mKey + 0x9e3779b97f4a7c15ULL * draw) >> 11) * 0x1.0p-53;
    }
    /// How many numbers have been drawn.
    constexpr std::uint64_t draws() const { return mCounter; }

private:
    std::uint64_t mKey;
    std::uint64_t mCounter = 0;
};

}  // namespace windfx
