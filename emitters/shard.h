#pragma once
// Which of an emitter's births a share of a run owns. A run's particles are dealt into a fixed
// number of cohorts (engine/sim/cohort.h), and cohorts into the shards of a run split over processes
// (issue 9). Particles never interact except partner pairs, so a share can be simulated alone;
// ids and every random number are counter-based on (seed, emitter, birth index), so an owned
// birth is the same particle, bit for bit, whoever else is simulated beside it.
#include <cstdint>

namespace windfx {

/// Share `rank` of `count` equal shares.
struct Shard {
    std::uint32_t rank = 0;   // in [0, count)
    std::uint32_t count = 1;  // 1 = the whole
};

/// Births go round the shares in pairs, so partners (births 2j and 2j + 1, forces.h) stay
/// together; the emitter's index offsets the round, so emitters with a few particles each spread
/// over the shares too. Every share gets within one pair per emitter of an equal share.
constexpr bool ownsBirth(Shard shard, std::uint32_t emitter, std::uint64_t birthIndex)
{
    return shard.count <= 1 || (birthIndex / 2 + emitter) % shard.count == shard.rank;
}

/// The first birth index ≥ k that the share owns: a jump over the other shares' pairs, so a share
/// of N costs nothing per birth it skips.
constexpr std::uint64_t nextOwnedBirth(Shard shard, std::uint32_t emitter, std::uint64_t k)
{
    if (shard.count <= 1 || ownsBirth(shard, emitter, k)) return k;
    const std::uint64_t n = shard.count, pair = k / 2;
    const std::uint64_t ahead = (shard.rank + n - (pair + emitter) % n) % n;  // pairs to the next owned one
    return 2 * (pair + ahead);
}

/// How many of the births 0, 1, …, born − 1 of `emitter` the share owns.
constexpr std::uint64_t ownedBirths(Shard shard, std::uint32_t emitter, std::uint64_t born)
{
    if (shard.count <= 1) return born;
    const std::uint64_t pairs = born / 2, n = shard.count;
    const std::uint64_t first = (shard.rank + n - emitter % n) % n;  // the first owned pair
    const std::uint64_t ownedPairs = pairs > first ? (pairs - first - 1) / n + 1 : 0;
    return 2 * ownedPairs + (born % 2 == 1 && ownsBirth(shard, emitter, born - 1) ? 1 : 0);
}

}  // namespace windfx
