#include "emitters/emitter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/preset_table.h"
#include "emitters/counter_rng.h"

namespace windfx {

EmitterDef parseEmitterDef(const PresetTable& table, const std::string& presetDirectory)
{
    EmitterDef def;
    def.name = table.string("name", def.name);
    def.shape = parseEmitterShape(table, presetDirectory);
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
    def.color = table.vec3("color", def.color, Range::between(0.0, 1e3));
    def.colorSpread = table.number("color_spread", def.colorSpread, Range::between(0.0, 0.999));
    // A fixed axis [x, y, z], or "normal": the shape's own outward normal at each birth point, so
    // the same cone_angle spreads directions round whichever axis applies.
    if (table.holdsString("direction")) {
        const std::string direction = table.string("direction", "");
        if (direction != "normal")
            table.fail("direction", "expected [x, y, z] or \"normal\", got \"" + direction + "\"");
        if (!shapeHasNormal(def.shape)) {
            table.fail("direction", std::string("\"normal\" needs a shape with a surface normal (sphere, disc, "
                                                "level_set), not \"") +
                                        emitterShapeName(def.shape) + "\"");
        }
        def.alongNormal = true;
    } else {
        const Vec3d direction = table.vec3("direction", def.direction, Range::between(-1e6, 1e6));
        if (!(length(direction) > 0.0)) table.fail("direction", "expected a non-zero vector");
        def.direction = (1.0 / length(direction)) * direction;
    }
    def.speed = table.number("speed", def.speed, Range::between(0.0, 1e4));
    def.speedSpread = table.number("speed_spread", def.speedSpread, Range::between(0.0, 0.999));
    def.coneAngle = table.number("cone_angle", def.coneAngle, Range::between(0.0, 180.0));
    def.inheritWind = table.number("inherit_wind", def.inheritWind, Range::between(0.0, 1.0));
    def.motion = parseMotionTrack(table, shapeRestCentre(def.shape));
    def.inheritVelocity = table.number("inherit_velocity", def.inheritVelocity, Range::between(0.0, 1.0));
    table.finish();
    return def;
}

ParticleAppearance particleAppearance(const std::vector<const EmitterDef*>& emitters, std::uint64_t seed)
{
    std::vector<ParticleAppearance::Look> looks;
    for (const EmitterDef* def : emitters)
        looks.push_back({def->pscale, def->pscaleSpread, def->color, def->colorSpread, shapeDrawCount(def->shape)});
    return ParticleAppearance(looks, seed);
}

EmissionScheduleDef EmitterDef::schedule() const
{
    EmissionScheduleDef s;
    s.rate = rateKeys.empty() ? std::vector<RateKey>{{0.0, rate}} : rateKeys;
    s.start = start, s.stop = stop, s.bursts = bursts;
    return s;
}

Emitter::Emitter(const EmitterDef& def, std::uint32_t index, std::uint64_t seed, Shard shard)
    : mDef(def), mSchedule(def.schedule()), mIndex(index), mSeed(seed), mShard(shard)
{
}

void Emitter::emit(double t0, double t1, Births& out)
{
    const auto total = static_cast<std::uint64_t>(std::floor(mSchedule.expectedCount(t1)));
    // A still emitter never evaluates the track: its births are the shape's samples as they are.
    const bool moves = mDef.motion.moves();
    for (std::uint64_t k = nextOwnedBirth(mShard, mIndex, mState.born); k < total;
         k = nextOwnedBirth(mShard, mIndex, k + 1)) {
        CounterRng rng(mSeed, mIndex, k);
        // E reaches k + 1 at this time; the clamp only absorbs rounding.
        const double birthTime = std::clamp(mSchedule.timeOfCount(static_cast<double>(k + 1)), t0, t1);
        const ShapeSample sample = sampleShapeWithNormal(mDef.shape, rng);
        RigidState motion{};
        Vec3d p = sample.position;
        if (moves) {
            motion = mDef.motion.at(birthTime);
            p = motion.place(sample.position, mDef.motion.restCentre());
        }
        out.px.push_back(static_cast<float>(p.x));
        out.py.push_back(static_cast<float>(p.y));
        out.pz.push_back(static_cast<float>(p.z));
        out.birthTime.push_back(birthTime);
        out.life.push_back(
            static_cast<float>(mDef.lifetime * rng.uniform(1.0 - mDef.lifetimeSpread, 1.0 + mDef.lifetimeSpread)));
        // pscale and the brightness are drawn at fixed places (ParticleAppearance finds them again).
        out.pscale.push_back(ParticleAppearance::pscaleOfDraw(mDef.pscale, mDef.pscaleSpread, rng.uniform()));
        const double speed = mDef.speed * rng.uniform(1.0 - mDef.speedSpread, 1.0 + mDef.speedSpread);
        // A degenerate level-set normal (∇φ = 0 at every vertex of a triangle) falls back to `direction`.
        const Vec3d axis = mDef.alongNormal && length(sample.normal) > 0.0 ? sample.normal : mDef.direction;
        // Drawn in the rest pose and turned with the emitter, so the cone turns as a whole.
        Vec3d v = speed * directionInCone(axis, mDef.coneAngle * std::numbers::pi / 180.0, rng);
        if (moves) v = motion.turn(v) + mDef.inheritVelocity * motion.velocityAt(p);
        out.vx.push_back(static_cast<float>(v.x));
        out.vy.push_back(static_cast<float>(v.y));
        out.vz.push_back(static_cast<float>(v.z));
        const Vec3f colour = ParticleAppearance::colourOfBrightness(
            mDef.color, ParticleAppearance::brightnessOfDraw(mDef.colorSpread, rng.uniform()));
        out.cr.push_back(colour.x), out.cg.push_back(colour.y), out.cb.push_back(colour.z);
        out.id.push_back(particleId(mIndex, k));
    }
    mState.born = std::max(mState.born, total);
}

std::string Emitter::describe() const
{
    std::ostringstream os;
    if (const auto* levelSet = std::get_if<LevelSetShape>(&mDef.shape)) os << levelSet->describe() << ": ";
    os << emitterShapeName(mDef.shape) << " emitter \"" << mDef.name << "\" #" << mIndex
       << " rate=" << mSchedule.rate(mDef.start) << "/s lifetime=" << mDef.lifetime << " s ±" << mDef.lifetimeSpread
       << " pscale=" << mDef.pscale << " m ±" << mDef.pscaleSpread << " born=" << mState.born;
    if (mDef.motion.moves()) os << " moving " << mDef.motion.firstKey() << "–" << mDef.motion.lastKey() << " s";
    return os.str();
}

}  // namespace windfx
