#include "fields/uniform_flow.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/preset_table.h"
#include "fields/noise1d.h"

namespace windfx {

UniformFlowDef parseUniformFlowDef(const PresetTable& table)
{
    UniformFlowDef def;
    def.velocity = table.vec3("velocity", def.velocity, Range::between(-1e4, 1e4));
    def.gustStrength = table.number("gust_strength", def.gustStrength, Range::between(0.0, 1.0));
    def.gustAngle = table.number("gust_angle", def.gustAngle, Range::between(0.0, 180.0));
    def.gustPeriod = table.number("gust_period", def.gustPeriod, Range{0.0, 1e6, true});
    def.gustSeed = static_cast<std::uint32_t>(table.integer("gust_seed", def.gustSeed, 0, 0xffffffffLL));
    table.finish();
    return def;
}

Vec3d UniformFlow::velocityAt(double time) const
{
    if (mDef.gustStrength == 0.0 && mDef.gustAngle == 0.0) return mDef.velocity;
    const double phase = time / mDef.gustPeriod;
    const double speed = 1.0 + mDef.gustStrength * gradientNoise1d(phase, mDef.gustSeed * 2u + 1u);
    const double angle = mDef.gustAngle * (std::numbers::pi / 180.0) * gradientNoise1d(phase, mDef.gustSeed * 2u + 2u);
    const double c = std::cos(angle), s = std::sin(angle);
    const Vec3d& u = mDef.velocity;
    return {speed * (c * u.x - s * u.y), speed * (s * u.x + c * u.y), speed * u.z};
}

std::string UniformFlow::describe() const
{
    std::ostringstream os;
    os << "uniform flow U=" << mDef.velocity << " m/s";
    if (mDef.gustStrength > 0 || mDef.gustAngle > 0) {
        os << " gusts ±" << mDef.gustStrength << " speed ±" << mDef.gustAngle << " deg period " << mDef.gustPeriod
           << " s seed " << mDef.gustSeed;
    }
    return os.str();
}

}  // namespace windfx
