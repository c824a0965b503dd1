#pragma once
// Which births a shard of a run owns (issue 9: one run split by particle over N processes).
// Particles never interact except partner pairs, so a shard can simulate its own births alone;
// ids and every random number are counter-based on (seed, emitter, birth index), so an owned
// birth is the same particle, bit for bit, whatever N is.
#include <cstdint>

namespace windfx {

struct Shard {
    std::uint32_t rank = 0;   // this shard, in [0, count)
    std::uint32_t count = 1;  // shards in the run; 1 = the whole run
};

/// Births go round the shards in pairs, so partners (births 2j and 2j + 1, forces.h) stay
/// together; the emitter's index offsets the round, so emitters with a few particles each spread
/// over the shards too. Every shard gets within one pair per emitter of an equal share.
constexpr bool ownsBirth(Shard shard, std::uint32_t emitter, std::uint64_t birthIndex)
{
    return shard.count <= 1 || (birthIndex / 2 + emitter) % shard.count == shard.rank;
}

}  // namespace windfx
