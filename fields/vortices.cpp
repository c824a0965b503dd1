// Preset parsing and descriptions of the vortex family: line vortex, vortex ring, dust devil.
#include <sstream>

#include "core/preset_table.h"
#include "fields/dust_devil.h"
#include "fields/line_vortex.h"
#include "fields/vortex_ring.h"

namespace windfx {

namespace {
constexpr Range kSpeed = Range::between(-1e4, 1e4);
}

LineVortexDef parseLineVortexDef(const PresetTable& table)
{
    LineVortexDef def;
    def.axis = parseAxis(table);
    def.speed = table.number("speed", def.speed, kSpeed);
    def.coreRadius = table.number("core_radius", def.coreRadius, Range::above(0.0));
    def.length = table.number("length", def.length, Range::between(0.0, 1e6));
    table.finish();
    return def;
}

VortexRingDef parseVortexRingDef(const PresetTable& table)
{
    VortexRingDef def;
    def.axis = parseAxis(table);
    def.radius = table.number("radius", def.radius, Range::above(0.0));
    def.coreRadius = table.number("core_radius", def.coreRadius, Range::above(0.0));
    def.speed = table.number("speed", def.speed, kSpeed);
    table.finish();
    return def;
}

DustDevilDef parseDustDevilDef(const PresetTable& table)
{
    DustDevilDef def;
    def.axis = parseAxis(table);
    def.height = table.number("height", def.height, Range::above(0.0));
    def.coreRadius = table.number("core_radius", def.coreRadius, Range::above(0.0));
    def.swirlSpeed = table.number("swirl_speed", def.swirlSpeed, kSpeed);
    def.updraftSpeed = table.number("updraft_speed", def.updraftSpeed, kSpeed);
    table.finish();
    return def;
}

std::string LineVortex::describe() const
{
    std::ostringstream os;
    os << "vortex center=" << mDef.axis.center << " axis=" << mDef.axis.direction << " speed=" << mDef.speed
       << " m/s core_radius=" << mDef.coreRadius << " m length=" << mDef.length << " m";
    return os.str();
}

std::string VortexRing::describe() const
{
    std::ostringstream os;
    os << "vortex ring center=" << mDef.axis.center << " axis=" << mDef.axis.direction << " radius=" << mDef.radius
       << " m core_radius=" << mDef.coreRadius << " m speed=" << mDef.speed << " m/s";
    return os.str();
}

std::string DustDevil::describe() const
{
    std::ostringstream os;
    os << "dust devil base=" << mDef.axis.center << " axis=" << mDef.axis.direction << " height=" << mDef.height
       << " m core_radius=" << mDef.coreRadius << " m swirl=" << mDef.swirlSpeed << " m/s updraft=" << mDef.updraftSpeed
       << " m/s";
    return os.str();
}

}  // namespace windfx
