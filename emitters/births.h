#pragma once
// Particles born during one step, as structure-of-arrays, before the engine adopts them.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace windfx {

struct Births {
    std::vector<float> px, py, pz;  // m, world position at birth
    std::vector<float> vx, vy, vz;  // m/s, initial velocity (without the inherited wind)
    std::vector<double> birthTime;  // s, inside the step (t0, t1]
    std::vector<float> life;        // s
    std::vector<float> pscale;      // m
    std::vector<float> cr, cg, cb;  // colour Cd
    std::vector<std::int64_t> id;   // unique and stable, naming the emitter: see particleId()

    std::size_t size() const { return id.size(); }
    void clear()
    {
        px.clear(), py.clear(), pz.clear(), vx.clear(), vy.clear(), vz.clear();
        birthTime.clear(), life.clear(), pscale.clear(), cr.clear(), cg.clear(), cb.clear();
        id.clear();
    }
};

/// Ids are (emitter, birth index) packed: unique across emitters, the same in every run and
/// every shard of a run. 2⁴⁰ births per emitter.
constexpr std::int64_t particleId(std::uint32_t emitter, std::uint64_t index)
{
    return static_cast<std::int64_t>((static_cast<std::uint64_t>(emitter) << 40) | index);
}

/// The emitter named by an id: particles keep no emitter column of their own.
constexpr std::uint32_t emitterOfId(std::int64_t id)
{
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(id) >> 40);
}

}  // namespace windfx
