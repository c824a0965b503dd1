#include "engine/cache/wind_grid.h"

#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/parallel.h"
#include "engine/cache/vdb_file.h"

namespace windfx {

namespace {

// The lattice of the written frame that covers the box: its z-up corners turned into that
// frame, then every voxel centre ijk·h from the floor of the low corner to the ceiling of the
// high one.
openvdb::CoordBBox latticeOf(const WindGridOptions& options, double h)
{
    const Vec3d a = toUpAxis(options.upAxis, options.min), b = toUpAxis(options.upAxis, options.max);
    openvdb::Coord lo, hi;
    for (int axis = 0; axis < 3; ++axis) {
        lo[axis] = static_cast<int>(std::floor(std::min(a[axis], b[axis]) / h));
        hi[axis] = static_cast<int>(std::ceil(std::max(a[axis], b[axis]) / h));
    }
    return {lo, hi};
}

}  // namespace

double windGridVoxelSize(const WindGridOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    const Vec3d e = options.max - options.min;
    return std::max({e.x, e.y, e.z}) / 64.0;
}

std::uint64_t windGridVoxelCount(const WindGridOptions& options)
{
    const double h = windGridVoxelSize(options);
    const Vec3d e = options.max - options.min;
    // A lattice too large for int coordinates is too large to sample: say so before converting.
    if (std::max({e.x, e.y, e.z}) / h > 1e9) return ~std::uint64_t(0);
    const openvdb::Coord dim = latticeOf(options, h).dim();
    return std::uint64_t(dim.x()) * std::uint64_t(dim.y()) * std::uint64_t(dim.z());
}

WindGridOptions windFrameOptions(const Vec3d& domainMin, const Vec3d& domainMax, const CacheOptions& cache, double time)
{
    WindGridOptions options;
    options.min = domainMin, options.max = domainMax;
    options.voxelSize = cache.windVoxelSize;
    options.time = time;
    options.upAxis = cache.upAxis;
    return options;
}

void writeWindGrid(const std::filesystem::path& path, const WindField& wind, const WindGridOptions& options,
                   const FrameMetadata& metadata)
{
    initializeOpenVdb();
    const double h = windGridVoxelSize(options);
    if (windGridVoxelCount(options) > kMaxWindGridVoxels) {
        throw InputError("wind grid voxel size " + std::to_string(h) + " m: the box would need more than 512³ voxels");
    }
    const openvdb::CoordBBox box = latticeOf(options, h);
    const openvdb::Coord lo = box.min(), dim = box.dim();
    // Dense in OpenVDB's own order (LayoutZYX: z fastest), filled one x-slab per task.
    openvdb::tools::Dense<openvdb::Vec3s, openvdb::tools::LayoutZYX> dense(box);
    openvdb::Vec3s* data = dense.data();
    const std::size_t slab = static_cast<std::size_t>(dim.y()) * dim.z();
    forEachChunk(static_cast<std::size_t>(dim.x()), 1, [&](std::size_t i, std::size_t) {
        std::vector<float> x(slab), y(slab), z(slab), u(slab), v(slab), w(slab);
        for (int j = 0; j < dim.y(); ++j) {
            for (int k = 0; k < dim.z(); ++k) {
                const std::size_t p = static_cast<std::size_t>(j) * dim.z() + k;
                const Vec3d written{(lo.x() + int(i)) * h, (lo.y() + j) * h, (lo.z() + k) * h};
                const Vec3d world = fromUpAxis(options.upAxis, written);
                x[p] = float(world.x), y[p] = float(world.y), z[p] = float(world.z);
            }
        }
        wind.sample<float>(options.time, Vec3Span<const float>{x.data(), y.data(), z.data(), slab},
                           Vec3Span<float>{u.data(), v.data(), w.data(), slab});
        for (std::size_t p = 0; p < slab; ++p) {
            const Vec3f turned = toUpAxis(options.upAxis, Vec3f{u[p], v[p], w[p]});
            data[i * slab + p] = openvdb::Vec3s(turned.x, turned.y, turned.z);
        }
    });
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
    openvdb::tools::copyFromDense(dense, *grid, openvdb::Vec3s(0.0f));
    grid->setName("vel");
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    writeVdbFileAtomically(path, openvdb::GridCPtrVec{grid}, frameFileMetadata(metadata, options.upAxis));
}

void writeWindFrame(const std::filesystem::path& path, const WindField& wind, const WindGridOptions& options,
                    const FrameMetadata& metadata)
{
    const WindField copy = wind;  // its own gauge cache, see the header
    writeWindGrid(path, copy, options, metadata);
}

}  // namespace windfx
