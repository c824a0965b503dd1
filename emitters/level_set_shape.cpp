// Loading and meshing a level set for the level-set emitter shape: the one file of emitters/ that
// includes OpenVDB.
#include "emitters/level_set_shape.h"

#include "core/vdb_file_check.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <vector>

namespace windfx {

struct LevelSetShape::Mesh {
    std::string gridName;
    double voxelSize = 1.0;
    std::vector<Vec3d> vertices;  // m, world
    std::vector<Vec3d> normals;   // unit ∇φ at each vertex
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<double> cumulativeArea;  // m², triangles 0…i
    Vec3d boundsCentre;                  // m, of the vertices' bounding box
};

namespace {

Vec3d toVec3d(const openvdb::Vec3s& v) { return {double(v.x()), double(v.y()), double(v.z())}; }

openvdb::FloatGrid::Ptr readLevelSet(const std::string& file, const std::string& gridName)
{
    // Checked before OpenVDB reads it: a damaged file is refused in bounded time and memory.
    if (const auto why = vdbFileProblem(file, gridName.empty() ? std::vector<std::string>{} : std::vector{gridName}))
        throw LevelSetShape::Error("file", file + ": cannot read the level set: " + *why);
    openvdb::GridBase::Ptr base;
    try {
        openvdb::io::File in(file);
        in.open(false);
        if (gridName.empty()) {
            for (auto it = in.beginName(); it != in.endName() && !base; ++it) {
                openvdb::GridBase::Ptr candidate = in.readGrid(it.gridName());
                if (candidate->isType<openvdb::FloatGrid>()) base = candidate;
            }
        } else if (in.hasGrid(gridName)) {
            base = in.readGrid(gridName);
        }
        in.close();
    } catch (const openvdb::Exception& e) {
        throw LevelSetShape::Error("file", file + ": cannot read the level set: " + e.what());
    }
    const std::string key = gridName.empty() ? "file" : "grid";
    if (!base) {
        throw LevelSetShape::Error(
            key, file + ": no " + (gridName.empty() ? std::string("float grid") : "grid \"" + gridName + "\"") +
                     " in the file");
    }
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid) {
        throw LevelSetShape::Error(key, file + ": grid \"" + base->getName() + "\" is a " + base->valueType() +
                                            " grid, not a float level set");
    }
    if (grid->getGridClass() != openvdb::GRID_LEVEL_SET) {
        throw LevelSetShape::Error(key, file + ": grid \"" + grid->getName() + "\" is not a level set (its class is " +
                                            openvdb::GridBase::gridClassToString(grid->getGridClass()) +
                                            "); the emitter needs a signed distance");
    }
    if (!grid->transform().isLinear() || !grid->hasUniformVoxels()) {
        throw LevelSetShape::Error(key, file + ": the level set needs a linear transform with cubic voxels");
    }
    return grid;
}

// ∇φ by central differences of the trilinear interpolant, half a voxel either side.
Vec3d outwardNormal(const openvdb::FloatGrid& grid, const openvdb::Vec3d& world)
{
    const openvdb::Vec3d x = grid.transform().worldToIndex(world);
    openvdb::FloatGrid::ConstAccessor accessor = grid.getConstAccessor();
    double g[3];
    for (int a = 0; a < 3; ++a) {
        openvdb::Vec3d lo = x, hi = x;
        lo[a] -= 0.5, hi[a] += 0.5;
        g[a] = double(openvdb::tools::BoxSampler::sample(accessor, hi)) -
               double(openvdb::tools::BoxSampler::sample(accessor, lo));
    }
    const Vec3d n{g[0], g[1], g[2]};
    const double len = length(n);
    return len > 0.0 ? (1.0 / len) * n : Vec3d{0.0, 0.0, 0.0};
}

double triangleArea(const Vec3d& a, const Vec3d& b, const Vec3d& c) { return 0.5 * length(cross(b - a, c - a)); }

}  // namespace

LevelSetShape::LevelSetShape(const std::string& file, const std::string& gridName, double offset)
    : mFile(file), mOffset(offset)
{
    openvdb::initialize();
    openvdb::FloatGrid::Ptr grid = readLevelSet(file, gridName);
    const double voxel = grid->voxelSize()[0];
    const std::string name = grid->getName();
    // The isosurface φ = offset and the normal stencil half a voxel round it must lie inside the
    // narrow band (past it φ is the clamped background): widen the band when it is too thin.
    const float halfWidth = static_cast<float>(std::abs(offset) / voxel + 3.0);
    if (!(grid->background() >= halfWidth * voxel)) {
        grid = openvdb::tools::levelSetRebuild(*grid, 0.0f, halfWidth, halfWidth);
    }

    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*grid, points, triangles, quads, offset, 0.0);

    auto mesh = std::make_shared<Mesh>();
    mesh->gridName = name;
    mesh->voxelSize = voxel;
    mesh->vertices.reserve(points.size());
    mesh->normals.reserve(points.size());
    for (const openvdb::Vec3s& p : points) {
        mesh->vertices.push_back(toVec3d(p));
        mesh->normals.push_back(outwardNormal(*grid, openvdb::Vec3d(p.x(), p.y(), p.z())));
    }
    mesh->triangles.reserve(triangles.size() + 2 * quads.size());
    for (const openvdb::Vec3I& t : triangles) mesh->triangles.push_back({t[0], t[1], t[2]});
    for (const openvdb::Vec4I& q : quads) {
        // Split along the shorter diagonal: the two triangles then hug a curved surface closer.
        const auto& v = mesh->vertices;
        if (length(v[q[2]] - v[q[0]]) <= length(v[q[3]] - v[q[1]])) {
            mesh->triangles.push_back({q[0], q[1], q[2]});
            mesh->triangles.push_back({q[0], q[2], q[3]});
        } else {
            mesh->triangles.push_back({q[0], q[1], q[3]});
            mesh->triangles.push_back({q[1], q[2], q[3]});
        }
    }
    // Serial on purpose: the table's rounding is then the same on every run.
    double total = 0.0;
    mesh->cumulativeArea.reserve(mesh->triangles.size());
    for (const auto& t : mesh->triangles) {
        total += triangleArea(mesh->vertices[t[0]], mesh->vertices[t[1]], mesh->vertices[t[2]]);
        mesh->cumulativeArea.push_back(total);
    }
    if (!(total > 0.0)) {
        throw Error(
            offset != 0.0      ? "offset"
            : gridName.empty() ? "file"
                               : "grid",
            file + ": the isosurface phi = " + std::to_string(offset) + " of grid \"" + mesh->gridName + "\" is empty");
    }
    Vec3d lo = mesh->vertices.front(), hi = lo;
    for (const Vec3d& v : mesh->vertices) {
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
    }
    mesh->boundsCentre = 0.5 * (lo + hi);
    mMesh = std::move(mesh);
}

LevelSetShape::~LevelSetShape() = default;
LevelSetShape::LevelSetShape(const LevelSetShape&) = default;
LevelSetShape& LevelSetShape::operator=(const LevelSetShape&) = default;

ShapeSample LevelSetShape::sample(CounterRng& rng) const
{
    const Mesh& m = *mMesh;
    // The triangle: the first whose cumulative area exceeds a uniform fraction of the total, so
    // each is drawn with probability area / total (a zero-area triangle never is).
    const double u = rng.uniform() * m.cumulativeArea.back();
    const auto it = std::upper_bound(m.cumulativeArea.begin(), m.cumulativeArea.end(), u);
    const std::size_t i = std::min<std::size_t>(it - m.cumulativeArea.begin(), m.triangles.size() - 1);
    // A point uniform in it: with s = √ξ₁ the barycentric weights (1 − s, s(1 − ξ₂), s ξ₂) have
    // the triangle's uniform density (the √ undoes the linear growth of the slices towards the base).
    const double s = std::sqrt(rng.uniform()), v = rng.uniform();
    const double w0 = 1.0 - s, w1 = s * (1.0 - v), w2 = s * v;
    const auto& t = m.triangles[i];
    const Vec3d p = w0 * m.vertices[t[0]] + w1 * m.vertices[t[1]] + w2 * m.vertices[t[2]];
    Vec3d n = w0 * m.normals[t[0]] + w1 * m.normals[t[1]] + w2 * m.normals[t[2]];
    const double len = length(n);
    if (len > 0.0) n = (1.0 / len) * n;
    return {p, n};
}

const std::string& LevelSetShape::gridName() const { return mMesh->gridName; }
double LevelSetShape::voxelSize() const { return mMesh->voxelSize; }
std::size_t LevelSetShape::triangleCount() const { return mMesh->triangles.size(); }
double LevelSetShape::area() const { return mMesh->cumulativeArea.back(); }
Vec3d LevelSetShape::boundsCentre() const { return mMesh->boundsCentre; }

std::string LevelSetShape::describe() const
{
    std::ostringstream os;
    os << "level set \"" << gridName() << "\" of " << mFile << " offset=" << mOffset << " m voxel=" << voxelSize()
       << " m triangles=" << triangleCount() << " area=" << area() << " m²";
    return os.str();
}

}  // namespace windfx
