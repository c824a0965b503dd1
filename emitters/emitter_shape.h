#pragma once
// Where an emitter's particles are born: a point, a ball (its volume or its surface), a box, a
// disc, a line segment or a level set's isosurface (level_set_shape.h), each sampled uniformly (by
// volume, area or length) from a particle's own counter-based random numbers. Shapes with a surface
// normal (sphere: radial; disc: its axis; level_set: ∇φ) also give it, for `direction = "normal"`.
// The shape as written is the rest pose of a moving emitter (emitter.h): its rest centre is
// `center`, a line's midpoint, or the centre of a level set's surface bounding box.
//
// Preset keys, in the [[emitter]] table, by `shape`:
// | shape    | key       | type   | unit | default     | range   | meaning                               |
// |----------|-----------|--------|------|-------------|---------|---------------------------------------|
// | all      | center    | vec3   | m    | [0, 0, 0]   |         | centre (not for line or level_set)    |
// | "sphere" | radius    | number | m    | 0.5         | > 0     | radius                                |
// | "sphere" | surface   | bool   | —    | false       |         | born on the sphere instead of inside  |
// | "box"    | half_size | vec3   | m    | [0.5, 0.5, 0.5] | ≥ 0 | half the box's extent along x, y, z   |
// | "disc"   | radius    | number | m    | 0.5         | > 0     | radius                                |
// | "disc"   | normal    | vec3   | —    | [0, 0, 1]   | ≠ 0     | the disc's axis                       |
// | "line"   | start     | vec3   | m    | [0, 0, 0]   |         | one end of the segment                |
// | "line"   | end       | vec3   | m    | [1, 0, 0]   |         | the other end                         |
// | "level_set" | file   | string | —    | required    | a .vdb  | level set file, relative to the preset's folder |
// | "level_set" | grid   | string | —    | first float grid |    | which grid of the file (class level set) |
// | "level_set" | offset | number | m    | 0           | [−1e6, 1e6] | born on φ = offset (> 0: outside) |
#include <string>
#include <variant>
#include <vector>

#include "core/vec3.h"
#include "emitters/counter_rng.h"
#include "emitters/level_set_shape.h"
#include "emitters/shape_sample.h"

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

using EmitterShape = std::variant<PointShape, SphereShape, BoxShape, DiscShape, LineShape, LevelSetShape>;

/// The names `shape` takes, in the variant's order.
const std::vector<std::string>& emitterShapeNames();
std::string emitterShapeName(const EmitterShape& shape);

/// Reads `shape` and the keys of that shape; a relative level-set `file` is resolved against
/// `presetDirectory` (the preset file's folder; "" = the working directory).
EmitterShape parseEmitterShape(const PresetTable& table, const std::string& presetDirectory = "");

/// The point of the shape that `center_keys` move and `rotation_keys` turn about: `center`, the
/// midpoint of a line, the centre of a level set's surface bounding box.
Vec3d shapeRestCentre(const EmitterShape& shape);

/// True for the shapes whose samples carry an outward normal: sphere, disc, level_set.
bool shapeHasNormal(const EmitterShape& shape);

/// A point of the shape, uniform in its volume, area or length, with the outward normal there
/// (zero for shapes without one).
ShapeSample sampleShapeWithNormal(const EmitterShape& shape, CounterRng& rng);

/// How many numbers sampleShapeWithNormal draws for the shape: always the same for a shape, so
/// the draws after it are at known places (particle_appearance.h).
std::uint64_t shapeDrawCount(const EmitterShape& shape);

/// The point alone: the same draws as sampleShapeWithNormal.
inline Vec3d sampleShape(const EmitterShape& shape, CounterRng& rng)
{
    return sampleShapeWithNormal(shape, rng).position;
}

/// A unit vector uniform on the sphere.
Vec3d uniformDirection(CounterRng& rng);

/// A unit vector uniform (by solid angle) within `halfAngle` radians of the unit `axis`.
Vec3d directionInCone(Vec3d axis, double halfAngle, CounterRng& rng);

}  // namespace windfx
