#pragma once
// One draw from an emitter shape: where the particle is born and the shape's outward normal there.
#include "core/vec3.h"

namespace windfx {

struct ShapeSample {
    Vec3d position;  // m, world
    Vec3d normal;    // unit outward normal at `position`; zero for shapes without one (point, box, line)
};

}  // namespace windfx
