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
    def.lifetime = table.number("lifetime", def.lifetime, Range::above(0.0));
    def.lifetimeSpread = table.number("lifetime_spread", def.lifetimeSpread, Range::between(0.0, 0.999));
    def.pscale = table.number("pscale", def.pscale, Range::above(0.0));
    def.pscaleSpread = table.number("pscale_spread", def.pscaleSpread, Range::between(0.0, 0.999));
    table.finish();
    return def;
}

SphereEmitter::SphereEmitter(const SphereEmitterDef& def, std::uint32_t index, std::uint64_t seed)
    : mDef(def), mIndex(index), mSeed(seed)
{
}

void SphereEmitter::emit(double t0, double t1, Births& out)
{
    const double expectedBefore = mState.expected;
    mState.expected += mDef.rate * (t1 - t0);
    const auto total = static_cast<std::uint64_t>(std::floor(mState.expected));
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
        // E crosses k + 1 at this time (E is linear in t within the step).
        const double crossing = t0 + (static_cast<double>(k + 1) - expectedBefore) / mDef.rate;
        out.birthTime.push_back(std::clamp(crossing, t0, t1));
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
       << " m radius=" << mDef.radius << " m rate=" << mDef.rate << "/s lifetime=" << mDef.lifetime << " s ±"
       << mDef.lifetimeSpread << " pscale=" << mDef.pscale << " m ±" << mDef.pscaleSpread << " born=" << mState.born;
    return os.str();
}

}  // namespace windfx
