#pragma once
// An emitter shape on a level set's isosurface φ = offset, read from a .vdb file (an OpenVDB
// FloatGrid of class level set). The surface is meshed once at load (OpenVDB's volumeToMesh,
// quads split into triangles along their shorter diagonal) and births are uniform by area: a
// triangle is drawn from the area-weighted cumulative table, then a point uniform in it. The
// outward normal at a birth is ∇φ at the mesh vertices, interpolated barycentrically.
//
// Randomness: three draws from the particle's own counter-based generator (counter_rng.h), and
// the mesh is a pure function of the file, so births do not depend on threads or steps.
//
// OpenVDB stays out of this header: the mesh lives behind an opaque, shared, read-only handle,
// and only level_set_shape.cpp includes OpenVDB.
//
// Preset keys, in the [[emitter]] table, with shape = "level_set":
// | key    | type   | unit | default          | range               | meaning                              |
// |--------|--------|------|------------------|---------------------|--------------------------------------|
// | file   | string | —    | required         | an existing .vdb    | the level set; relative to the preset's folder |
// | grid   | string | —    | first float grid | a grid in the file  | which grid (a FloatGrid of class level set) |
// | offset | number | m    | 0                | [−1e6, 1e6]         | born on φ = offset: > 0 just outside the surface |
//
//   [[emitter]]
//   shape = "level_set"
//   file = "rock.vdb"
//   offset = 0.02
//   direction = "normal"
//   speed = 0.5
#include <cstddef>
#include <memory>
#include <string>

#include "core/errors.h"
#include "core/vec3.h"
#include "emitters/counter_rng.h"
#include "emitters/shape_sample.h"

namespace windfx {

class LevelSetShape {
public:
    /// Bad input found while loading: the message names the .vdb file, `key()` the preset key
    /// it belongs to ("file", "grid" or "offset"), so the preset reader can locate it.
    class Error : public InputError {
    public:
        Error(std::string key, const std::string& message) : InputError(message), mKey(std::move(key)) {}
        const std::string& key() const { return mKey; }

    private:
        std::string mKey;
    };

    /// Loads `grid` (or the first float grid) from `file` and meshes φ = offset; throws Error.
    LevelSetShape(const std::string& file, const std::string& grid, double offset);
    ~LevelSetShape();
    LevelSetShape(const LevelSetShape&);
    LevelSetShape& operator=(const LevelSetShape&);

    /// A point uniform by area on the surface, and the outward normal there.
    ShapeSample sample(CounterRng& rng) const;

    const std::string& file() const { return mFile; }
    const std::string& gridName() const;
    double offset() const { return mOffset; }
    double voxelSize() const;           // m
    std::size_t triangleCount() const;  // after splitting quads
    double area() const;                // m², of the mesh
    /// The centre of the mesh's bounding box (m): the point its center_keys move and its
    /// rotation_keys turn about.
    Vec3d boundsCentre() const;
    std::string describe() const;

    struct Mesh;  // the triangles, their normals and the cumulative area table

private:
    std::string mFile;
    double mOffset = 0.0;
    std::shared_ptr<const Mesh> mMesh;
};

}  // namespace windfx
