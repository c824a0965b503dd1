#include "engine/cache/density_grid.h"

#include <openvdb/math/Math.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointRasterizeFrustum.h>
#include <openvdb/tools/PointIndexGrid.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <utility>

#include "core/errors.h"
#include "core/parallel.h"
#include "engine/cache/density_grid_vdb.h"
#include "engine/cache/up_axis.h"
#include "engine/cache/vdb_file.h"
#include "engine/sim/simulation.h"

namespace windfx {

namespace vdbp = openvdb::points;

// Why points::FrustumRasterizer: of OpenVDB 10's point rasterisers it is the one that sums a
// density. rasterizeTrilinear averages an attribute under a fixed one-voxel hat (a PIC transfer,
// weights divided out), PointRasterizeSDF builds level sets of spheres. FrustumRasterizer with
// useRadius adds, into a linear grid, a cone value · (1 − d/R) of each point's own radius R, so
// overlapping particles make a smooth fog. Its splats are not normalised (a point adds `value`
// at its centre whatever R), so each point's value is its mass over the cone's discrete volume,
// summed here over the very voxel centres it will touch (coneSum). Its threaded mode sums
// per-thread grids in schedule order; run serially on fixed groups and summed in group order,
// it gives the same bytes on any number of threads. (engine/CMakeLists.txt compiles this file
// with __TBB_USE_CONSTRAINTS=0: the header's GridTransformer.h fails oneTBB's C++20 checks.)

namespace {

constexpr double kMinRadiusVoxels = 2.0;        // below √3 voxels OpenVDB splats a one-voxel point, which aliases
constexpr std::size_t kGroupPoints = 16384;     // points per rasterisation group: the unit of parallel work
constexpr double kSortCellVoxels = 64.0;        // points are ordered by cells this wide, so a group is compact
constexpr double kMaxSplatVisits = 2147483648;  // 2³¹ voxel visits: 10–20 s of rasterising on one core

// The particles that count, in the written frame.
struct Splats {
    std::vector<openvdb::Vec3f> position;  // m
    std::vector<float> pscale;             // m
    std::vector<float> mass;               // density × m³
    std::size_t size() const { return position.size(); }
};

double kindWeight(ParticleKind kind, const CacheOptions& options)
{
    switch (kind) {
        case ParticleKind::Smoke:
            return 1.0;
        case ParticleKind::Dust:
            return options.densityDustWeight;
        case ParticleKind::Leaves:
            return 0.0;
    }
    return 0.0;
}

Splats gatherSplats(const std::vector<DensitySource>& sources, const CacheOptions& options)
{
    Splats s;
    for (const DensitySource& source : sources) {
        if (!source.particles || !(kindWeight(source.kind, options) > 0.0)) continue;
        const ParticleSet& p = *source.particles;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec3f x = toUpAxis(options.upAxis, Vec3f{p.px[i], p.py[i], p.pz[i]});
            const float pscale = p.pscaleAt(i);
            const auto mass = static_cast<float>(densityParticleMass(source.kind, pscale, options));
            const bool finite = std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z) && std::isfinite(mass);
            if (!finite || !(mass > 0.0f)) continue;
            s.position.emplace_back(x.x, x.y, x.z);
            s.pscale.push_back(pscale);
            s.mass.push_back(mass);
        }
    }
    return s;
}

// The value a fraction q of the way through the sorted values (nth_element: linear, and the same
// answer whatever the input order's history).
float quantile(std::vector<float> values, double q)
{
    const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
}

// Fine enough to resolve a typical particle, coarse enough that the longest side of where the
// particles are (outliers aside) has at most 256 voxels: splats of at least two voxels then
// overlap their neighbours in a plume, and a frame costs at most ~256² × depth voxels.
double automaticVoxelSize(const Splats& s)
{
    if (s.size() == 0) return 1.0;
    double longest = 0.0;
    std::vector<float> coordinate(s.size());
    for (int axis = 0; axis < 3; ++axis) {
        for (std::size_t i = 0; i < s.size(); ++i) coordinate[i] = s.position[i][axis];
        longest = std::max(longest, double(quantile(coordinate, 0.99)) - double(quantile(coordinate, 0.01)));
    }
    return std::max(double(quantile(s.pscale, 0.5)), longest / 256.0);
}

double voxelSizeFor(const Splats& s, const CacheOptions& options)
{
    return options.densityVoxelSize > 0.0 ? options.densityVoxelSize : automaticVoxelSize(s);
}

// A point's position in index space exactly as the rasteriser will see it: binned to the nearest
// voxel centre by the point index grid and stored as a float offset from it.
openvdb::Vec3d rasterPosition(const openvdb::math::Transform& xform, const openvdb::Vec3f& world)
{
    const openvdb::Vec3d index = xform.worldToIndex(openvdb::Vec3d(world));
    const openvdb::Coord ijk = openvdb::Coord::round(index);
    return openvdb::Vec3d(openvdb::Vec3f(index - ijk.asVec3d())) + ijk.asVec3d();
}

// Σ over voxel centres of the cone weight the rasteriser adds, float(1 − d/r) for d < r (index
// units), with its own arithmetic (rasterVoxelSphere and the distance op of
// PointRasterizeFrustumImpl.h), so mass / (h³ · coneSum) deposits the mass to float rounding. Each
// row of k is cut to the chord |k − p_z| < √(r² − x² − y²) first; the test d² < r² stays exact.
double coneSum(const openvdb::Vec3d& p, float radius)
{
    namespace m = openvdb::math;
    const double r2 = radius * radius, r = std::sqrt(r2);
    const int i0 = m::Floor(p[0] - radius), i1 = m::Ceil(p[0] + radius);
    const int j0 = m::Floor(p[1] - radius), j1 = m::Ceil(p[1] + radius);
    const int k0 = m::Floor(p[2] - radius), k1 = m::Ceil(p[2] + radius);
    double sum = 0.0;
    for (int i = i0; i <= i1; ++i) {
        const double x2 = m::Pow2(i - p[0]);
        for (int j = j0; j <= j1; ++j) {
            const double x2y2 = m::Pow2(j - p[1]) + x2;
            if (!(x2y2 < r2)) continue;
            const double chord = std::sqrt(r2 - x2y2);
            const int kLo = std::max(k0, m::Floor(p[2] - chord)), kHi = std::min(k1, m::Ceil(p[2] + chord));
            for (int k = kLo; k <= kHi; ++k) {
                const double d2 = x2y2 + m::Pow2(k - p[2]);
                if (d2 < r2) sum += static_cast<float>(1.0 - std::sqrt(d2) / r);
            }
        }
    }
    return sum;
}

// Each point's splat radius (m) and the value at its centre.
struct SplatShapes {
    std::vector<float> radius, peak;
};

SplatShapes shapeSplats(const Splats& s, const openvdb::math::Transform& xform, const CacheOptions& options)
{
    const double h = xform.voxelSize()[0];
    SplatShapes shapes;
    shapes.radius.resize(s.size());
    shapes.peak.resize(s.size());
    double visits = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        shapes.radius[i] = static_cast<float>(std::max(options.densityRadiusScale * s.pscale[i], kMinRadiusVoxels * h));
        const double side = 2.0 * std::ceil(shapes.radius[i] / h) + 2.0;  // voxels per axis, at most
        visits += side * side * side;
    }
    if (visits > kMaxSplatVisits) {
        throw InputError("[cache] density_voxel_size " + std::to_string(h) + " m: the particles' splats would need " +
                         std::to_string(visits) + " voxel visits (at most 2³¹); raise density_voxel_size or lower " +
                         "density_radius_scale");
    }
    const float voxel = static_cast<float>(h);  // the rasteriser's radius in voxels is a float quotient
    forEachChunk(s.size(), 1024, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const double sum = coneSum(rasterPosition(xform, s.position[i]), shapes.radius[i] / voxel);
            shapes.peak[i] = static_cast<float>(double(s.mass[i]) / (h * h * h * sum));
        }
    });
    return shapes;
}

// The points ordered by the cell of side kSortCellVoxels they fall in (x, then y, then z), then by
// index: a fixed order, so consecutive runs of it are compact groups whatever the thread count. A
// frame's cloud spans few such cells, so a counting sort over the map of occupied cells is cheap.
std::vector<std::uint32_t> spatialOrder(const Splats& s, const openvdb::math::Transform& xform)
{
    using Cell = std::array<std::int64_t, 3>;
    std::vector<Cell> cells(s.size());
    forEachChunk(s.size(), 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const openvdb::Vec3d c = xform.worldToIndex(openvdb::Vec3d(s.position[i])) / kSortCellVoxels;
            cells[i] = {std::int64_t(std::floor(c[0])), std::int64_t(std::floor(c[1])), std::int64_t(std::floor(c[2]))};
        }
    });
    // Neighbours in the input mostly share a cell: look the map up only when the cell changes.
    std::map<Cell, std::size_t> start;
    auto forEachRun = [&](auto&& f) {
        for (std::size_t i = 0; i < cells.size();) {
            std::size_t j = i + 1;
            while (j < cells.size() && cells[j] == cells[i]) ++j;
            f(i, j);
            i = j;
        }
    };
    forEachRun([&](std::size_t i, std::size_t j) { start[cells[i]] += j - i; });
    std::size_t offset = 0;
    for (auto& [cell, count] : start) offset += std::exchange(count, offset);
    std::vector<std::uint32_t> order(s.size());
    forEachRun([&](std::size_t i, std::size_t j) {
        std::size_t& next = start[cells[i]];
        for (std::size_t k = i; k < j; ++k) order[next++] = static_cast<std::uint32_t>(k);
    });
    return order;
}

template <class T>
void addPointAttribute(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const std::string& name,
                       const std::vector<T>& values)
{
    vdbp::appendAttribute<T>(grid.tree(), name);
    vdbp::populateAttribute(grid.tree(), index.tree(), name, vdbp::PointAttributeVector<T>(values));
}

// One group's points as a point grid, rasterised serially (see the top of this file).
openvdb::FloatGrid::Ptr rasterizeGroup(const Splats& s, const SplatShapes& shapes,
                                       const std::vector<std::uint32_t>& members,
                                       const openvdb::math::Transform::Ptr& xform)
{
    std::vector<openvdb::Vec3f> position;
    std::vector<float> radius, peak;
    for (const std::uint32_t i : members) {
        position.push_back(s.position[i]);
        radius.push_back(shapes.radius[i]);
        peak.push_back(shapes.peak[i]);
    }
    const vdbp::PointAttributeVector<openvdb::Vec3f> positions(position);
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(positions, *xform);
    // Full-float positions: this grid lives only for the rasterisation.
    vdbp::PointDataGrid::Ptr points =
        vdbp::createPointDataGrid<vdbp::NullCodec, vdbp::PointDataGrid>(*index, positions, *xform);
    addPointAttribute(*points, *index, "radius", radius);
    addPointAttribute(*points, *index, "peak", peak);

    vdbp::FrustumRasterizerSettings settings(*xform);
    settings.useRadius = true;
    settings.radiusAttribute = "radius";
    settings.radiusScale = 1.0f;
    settings.threshold = 0.0f;  // keep the faint rim of every cone: it is part of the mass
    settings.threaded = false;
    vdbp::FrustumRasterizer<vdbp::PointDataGrid> rasterizer(settings);
    vdbp::PointDataGrid::ConstPtr constPoints = points;
    rasterizer.addPoints(constPoints);
    return rasterizer.rasterizeDensity("peak", vdbp::RasterMode::ACCUMULATE);
}

// sum += part, voxel by voxel; part's leaves that sum lacks are moved over whole.
void addInto(openvdb::FloatTree& sum, openvdb::FloatTree& part)
{
    using Leaf = openvdb::FloatTree::LeafNodeType;
    std::vector<Leaf*> leaves;
    part.getNodes(leaves);
    for (Leaf* leaf : leaves) {
        if (Leaf* target = sum.probeLeaf(leaf->origin())) {
            for (auto it = leaf->cbeginValueOn(); it; ++it) {
                target->setValueOn(it.pos(), target->getValue(it.pos()) + *it);
            }
        } else {
            sum.addLeaf(part.stealNode<Leaf>(leaf->origin(), 0.0f, false));
        }
    }
}

}  // namespace

std::vector<DensitySource> densitySources(const SimulationState& state)
{
    std::vector<DensitySource> sources;
    for (const PopulationState& p : state.populations)
        for (const ParticleSet* s : p.sets()) sources.push_back({s, p.kind});
    return sources;
}

double densityParticleMass(ParticleKind kind, double pscale, const CacheOptions& options)
{
    if (!(pscale > 0.0)) return 0.0;
    return options.densityScale * kindWeight(kind, options) * (4.0 / 3.0) * std::numbers::pi * pscale * pscale * pscale;
}

double densityVoxelSize(const std::vector<DensitySource>& sources, const CacheOptions& options)
{
    if (options.densityVoxelSize > 0.0) return options.densityVoxelSize;
    return automaticVoxelSize(gatherSplats(sources, options));
}

openvdb::FloatGrid::Ptr densityGrid(const std::vector<DensitySource>& sources, const CacheOptions& options)
{
    initializeOpenVdb();
    const Splats splats = gatherSplats(sources, options);
    if (splats.size() > std::numeric_limits<std::uint32_t>::max()) {
        throw RuntimeError("density grid: more than 2³² particles to rasterise in one frame");
    }
    const openvdb::math::Transform::Ptr xform =
        openvdb::math::Transform::createLinearTransform(voxelSizeFor(splats, options));
    const SplatShapes shapes = shapeSplats(splats, *xform, options);
    const std::vector<std::uint32_t> order = spatialOrder(splats, *xform);

    const std::size_t groups = (splats.size() + kGroupPoints - 1) / kGroupPoints;
    std::vector<openvdb::FloatGrid::Ptr> parts(groups);
    forEachChunk(groups, 1, [&](std::size_t g, std::size_t) {
        const auto first = order.begin() + static_cast<std::ptrdiff_t>(g * kGroupPoints);
        const auto last = order.begin() + static_cast<std::ptrdiff_t>(std::min(order.size(), (g + 1) * kGroupPoints));
        parts[g] = rasterizeGroup(splats, shapes, std::vector<std::uint32_t>(first, last), xform);
    });

    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    grid->setTransform(xform);
    for (const openvdb::FloatGrid::Ptr& part : parts) {
        if (part) addInto(grid->tree(), part->tree());
    }
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->insertMeta("point_count", openvdb::Int64Metadata(static_cast<std::int64_t>(splats.size())));
    return grid;
}

void writeDensityFrame(const std::filesystem::path& path, const std::vector<DensitySource>& sources,
                       const FrameMetadata& metadata, const CacheOptions& options)
{
    const openvdb::FloatGrid::Ptr grid = densityGrid(sources, options);
    writeVdbFileAtomically(path, openvdb::GridCPtrVec{grid}, frameFileMetadata(metadata, options.upAxis));
}

}  // namespace windfx
