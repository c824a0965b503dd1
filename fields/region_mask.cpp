#include "fields/region_mask.h"

#include <sstream>

#include "core/preset_table.h"

namespace windfx {

RegionMaskDef parseRegionMaskDef(const PresetTable& table)
{
    RegionMaskDef def;
    const std::string shape = table.choice("shape", "sphere", {"sphere", "box"});
    def.shape = shape == "box" ? RegionMaskDef::Shape::Box : RegionMaskDef::Shape::Sphere;
    def.center = table.vec3("center", def.center, Range::between(-1e6, 1e6));
    if (def.shape == RegionMaskDef::Shape::Sphere) {
        def.radius = table.number("radius", def.radius, Range::between(0.0, 1e6));
    } else {
        def.halfSize = table.vec3("half_size", def.halfSize, Range::between(0.0, 1e6));
    }
    def.falloff = table.number("falloff", def.falloff, Range{0.0, 1e6, true});
    table.finish();
    return def;
}

std::string RegionMask::describe() const
{
    std::ostringstream os;
    if (mDef.shape == RegionMaskDef::Shape::Sphere) {
        os << "bounded by sphere center=" << mDef.center << " radius=" << mDef.radius;
    } else {
        os << "bounded by box center=" << mDef.center << " half_size=" << mDef.halfSize;
    }
    os << " falloff=" << mDef.falloff << " m";
    return os.str();
}

}  // namespace windfx
