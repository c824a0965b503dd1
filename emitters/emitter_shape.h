#pragma once
// Where an emitter's particles are born: a point, a ball (its volume or its surface), a box, a
// disc or a line segment, each sampled uniformly (by volume, area or length) from a particle's own
// counter-based random numbers.
//
// Preset keys, in the [[emitter]] table, by `shape`:
// | shape    | key       | type   | unit | default     | range   | meaning                               |
// |----------|-----------|--------|------|-------------|---------|---------------------------------------|
// | all      | center    | vec3   | m    | [0, 0, 0]   |         | centre (not for line)                 |
// | "sphere" | radius    | number | m    | 0.5         | > 0     | radius                                |
// | "sphere" | surface   | bool   | —    | false       |         | born on the sphere instead of inside  |
// | "box"    | half_size | vec3   | m    | [0.5, 0.5, 0.5] | ≥ 0 | half the box's extent along x, y, z   |
// | "disc"   | radius    | number | m    | 0.5         | > 0     | radius                                |
// | "disc"   | normal    | vec3   | —    | [0, 0, 1]   | ≠ 0     | the disc's axis                       |
// | "line"   | start     | vec3   | m    | [0, 0, 0]   |         | one end of the segment                |
// | "line"   | end       | vec3   | m    | [1, 0, 0]   |         | the other end                         |
#include <string>
#include <variant>
#include <vector>

#include "core/vec3.h"
#include "emitters/counter_rng.h"

namespace windfx {

class PresetTable;

struct PointShape {
    Vec3d center{0.0, 0.0, 0.0};
};
struct SphereShape {
    Vec3d center{0.0, 0.0, 0.0};
    double radius = 0.5;
    bool surface = false;
};
struct BoxShape {
    Vec3d center{0.0, 0.0, 0.0};
    Vec3d halfSize{0.5, 0.5, 0.5};
};
struct DiscShape {
    Vec3d center{0.0, 0.0, 0.0};
    Vec3d normal{0.0, 0.0, 1.0};  // unit
    double radius = 0.5;
};
struct LineShape {
    Vec3d start{0.0, 0.0, 0.0};
    Vec3d end{1.0, 0.0, 0.0};
};

using EmitterShape = std::variant<PointShape, SphereShape, BoxShape, DiscShape, LineShape>;

/// The names `shape` takes, in the variant's order.
const std::vector<std::string>& emitterShapeNames();
std::string emitterShapeName(const EmitterShape& shape);

/// Reads `shape` and the keys of that shape.
EmitterShape parseEmitterShape(const PresetTable& table);

/// A point of the shape, uniform in its volume, area or length.
Vec3d sampleShape(const EmitterShape& shape, CounterRng& rng);

/// A unit vector uniform on the sphere.
Vec3d uniformDirection(CounterRng& rng);

/// A unit vector uniform (by solid angle) within `halfAngle` radians of the unit `axis`.
Vec3d directionInCone(Vec3d axis, double halfAngle, CounterRng& rng);

}  // namespace windfx
