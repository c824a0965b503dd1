#include "emitters/sphere_emitter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/preset_table.h"
#include "emitters/counter_rng.h"

namespace windfx {

SphereEmitterDef parseSphereEmitterDef(const PresetTable& table)
{
    SphereEmitterDef def;
    def.name = table.string("name", def.name);
    def.center = table.vec3("center", def.center, Range::between(-1e6, 1e6));
    def.radius = table.number("radius", def.radius, Range::above(0.0));
    def.rate = table.number("rate", def.rate, Range::between(0.0, 1e8));
    for (const auto& [t, r] : table.numberPairs("rate_keys", Range::between(0.0, 1e9), Range::between(0.0, 1e8))) {
        if (!def.rateKeys.empty() && !(t > def.rateKeys.back().time)) {
            table.fail("rate_keys", "key times must increase, got " + std::to_string(t) + " after " +
                                        std::to_string(def.rateKeys.back().time));
        }
        def.rateKeys.push_back({t, r});
    }
    if (table.has("rate") && table.has("rate_keys")) table.fail("rate_keys", "give either rate or rate_keys, not both");
    def.start = table.number("start", def.start, Range::between(0.0, 1e9));
    def.stop = table.number("stop", def.stop, Range{def.start, std::numeric_limits<double>::infinity(), true});
    for (const auto& [t, n] : table.numberPairs("bursts", Range::between(0.0, 1e9), Range::between(0.0, 1e8))) {
        if (n != std::floor(n))
            table.fail("bursts", "a burst's count must be a whole number, got " + std::to_string(n));
        def.bursts.push_back({t, static_cast<std::uint64_t>(n)});
    }
    std::stable_sort(def.bursts.begin(), def.bursts.end(),
                     [](const Burst& a, const Burst& b) { return a.time < b.time; });
    def.lifetime = table.number("lifetime", def.lifetime, Range::above(0.0));
    def.lifetimeSpread = table.number("lifetime_spread", def.lifetimeSpread, Range::between(0.0, 0.999));
    def.pscale = table.number("pscale", def.pscale, Range::above(0.0));
    def.pscaleSpread = table.number("pscale_spread", def.pscaleSpread, Range::between(0.0, 0.999));
    table.finish();
    return def;
}

EmissionScheduleDef SphereEmitterDef::schedule() const
{
    EmissionScheduleDef s;
    s.rate = rateKeys.empty() ? std::vector<RateKey>{{0.0, rate}} : rateKeys;
    s.start = start, s.stop = stop, s.bursts = bursts;
    return s;
}

SphereEmitter::SphereEmitter(const SphereEmitterDef& def, std::uint32_t index, std::uint64_t seed)
    : mDef(def), mSchedule(def.schedule()), mIndex(index), mSeed(seed)
{
}

void SphereEmitter::emit(double t0, double t1, Births& out)
{
    const auto total = static_cast<std::uint64_t>(std::floor(mSchedule.expectedCount(t1)));
    for (std::uint64_t k = mState.born; k < total; ++k) {
        CounterRng rng(mSeed, mIndex, k);
        // Uniform in the ball: radius ∝ cube root (volume grows as r³), direction uniform on S².
        const double r = mDef.radius * std::cbrt(rng.uniform());
        const double cosTheta = rng.uniform(-1.0, 1.0);
        const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
        const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
        out.px.push_back(static_cast<float>(mDef.center.x + r * sinTheta * std::cos(phi)));
        out.py.push_back(static_cast<float>(mDef.center.y + r * sinTheta * std::sin(phi)));
        out.pz.push_back(static_cast<float>(mDef.center.z + r * cosTheta));
        // E reaches k + 1 at this time; the clamp only absorbs rounding.
        out.birthTime.push_back(std::clamp(mSchedule.timeOfCount(static_cast<double>(k + 1)), t0, t1));
        out.life.push_back(
            static_cast<float>(mDef.lifetime * rng.uniform(1.0 - mDef.lifetimeSpread, 1.0 + mDef.lifetimeSpread)));
        out.pscale.push_back(
            static_cast<float>(mDef.pscale * rng.uniform(1.0 - mDef.pscaleSpread, 1.0 + mDef.pscaleSpread)));
        out.id.push_back(particleId(mIndex, k));
        out.emitter.push_back(static_cast<std::uint16_t>(mIndex));
    }
    mState.born = std::max(mState.born, total);
}

std::string SphereEmitter::describe() const
{
    std::ostringstream os;
    os << "sphere emitter \"" << mDef.name << "\" #" << mIndex << " center=" << mDef.center
       << " m radius=" << mDef.radius << " m rate=" << mSchedule.rate(mDef.start) << "/s lifetime=" << mDef.lifetime
       << " s ±" << mDef.lifetimeSpread << " pscale=" << mDef.pscale << " m ±" << mDef.pscaleSpread
       << " born=" << mState.born;
    return os.str();
}

}  // namespace windfx
