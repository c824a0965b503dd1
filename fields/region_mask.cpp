#include "fields/region_mask.h"

#include <sstream>

#include "core/preset_table.h"

namespace windfx {

RegionMask parseRegionMask(const PresetTable& table)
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
    MotionTrack motion = parseMotionTrack(table, def.center);
    table.finish();
    return RegionMask(def, std::move(motion));
}

RegionMaskDef parseRegionMaskDef(const PresetTable& table) { return parseRegionMask(table).def(); }

std::string RegionMask::describe() const
{
    std::ostringstream os;
    if (mDef.shape == RegionMaskDef::Shape::Sphere) {
        os << "bounded by sphere center=" << mDef.center << " radius=" << mDef.radius;
    } else {
        os << "bounded by box center=" << mDef.center << " half_size=" << mDef.halfSize;
    }
    os << " falloff=" << mDef.falloff << " m";
    if (moves()) os << ", moving";
    return os.str();
}

}  // namespace windfx
