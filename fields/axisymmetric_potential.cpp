#include "fields/axisymmetric_potential.h"

#include "core/preset_table.h"

namespace windfx {

Axis parseAxis(const PresetTable& table)
{
    Axis axis;
    axis.center = table.vec3("center", axis.center, Range::between(-1e6, 1e6));
    const Vec3d direction = table.vec3("axis", axis.direction, Range::between(-1e6, 1e6));
    const double norm = length(direction);
    if (!(norm > 1e-12)) table.fail("axis", "the axis must not be the zero vector");
    axis.direction = (1.0 / norm) * direction;
    return axis;
}

Axis mirroredAxis(const Axis& axis, double height)
{
    return {{axis.center.x, axis.center.y, 2.0 * height - axis.center.z},
            {axis.direction.x, axis.direction.y, -axis.direction.z}};
}

AxialCut groundCut(const Axis& axis, double height, double width, double sign)
{
    return {true, sign * (axis.center.z - height) / width, sign * axis.direction.z / width};
}

}  // namespace windfx
