#include "engine/wind_grid.h"

#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/parallel.h"
#include "core/version.h"
#include "engine/vdb_file.h"

namespace windfx {

double windGridVoxelSize(const WindGridOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    const Vec3d e = options.max - options.min;
    return std::max({e.x, e.y, e.z}) / 64.0;
}

void writeWindGrid(const std::filesystem::path& path, const WindField& wind, const WindGridOptions& options,
                   const FrameMetadata& metadata)
{
    initializeOpenVdb();
    const double h = windGridVoxelSize(options);
    const openvdb::Coord lo(static_cast<int>(std::floor(options.min.x / h)),
                            static_cast<int>(std::floor(options.min.y / h)),
                            static_cast<int>(std::floor(options.min.z / h)));
    const openvdb::Coord hi(static_cast<int>(std::ceil(options.max.x / h)),
                            static_cast<int>(std::ceil(options.max.y / h)),
                            static_cast<int>(std::ceil(options.max.z / h)));
    const openvdb::CoordBBox box(lo, hi);
    const openvdb::Coord dim = box.dim();
    if (double(dim.x()) * dim.y() * dim.z() > 512.0 * 512.0 * 512.0) {
        throw InputError("--voxel-size " + std::to_string(h) + ": the domain would need more than 512³ voxels");
    }
    // Dense in OpenVDB's own order (LayoutZYX: z fastest), filled one x-slab per task.
    openvdb::tools::Dense<openvdb::Vec3s, openvdb::tools::LayoutZYX> dense(box);
    openvdb::Vec3s* data = dense.data();
    const std::size_t slab = static_cast<std::size_t>(dim.y()) * dim.z();
    forEachChunk(static_cast<std::size_t>(dim.x()), 1, [&](std::size_t i, std::size_t) {
        std::vector<float> x(slab), y(slab), z(slab), u(slab), v(slab), w(slab);
        for (int j = 0; j < dim.y(); ++j) {
            for (int k = 0; k < dim.z(); ++k) {
                const std::size_t p = static_cast<std::size_t>(j) * dim.z() + k;
                x[p] = float((lo.x() + int(i)) * h), y[p] = float((lo.y() + j) * h), z[p] = float((lo.z() + k) * h);
            }
        }
        wind.sample<float>(options.time, Vec3Span<const float>{x.data(), y.data(), z.data(), slab},
                           Vec3Span<float>{u.data(), v.data(), w.data(), slab});
        for (std::size_t p = 0; p < slab; ++p) data[i * slab + p] = openvdb::Vec3s(u[p], v[p], w[p]);
    });
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
    openvdb::tools::copyFromDense(dense, *grid, openvdb::Vec3s(0.0f));
    grid->setName("vel");
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);

    openvdb::MetaMap meta;
    meta.insertMeta("frame", openvdb::Int64Metadata(metadata.frame));
    meta.insertMeta("time", openvdb::DoubleMetadata(metadata.time));
    meta.insertMeta("fps", openvdb::DoubleMetadata(metadata.fps));
    meta.insertMeta("preset", openvdb::StringMetadata(metadata.preset));
    meta.insertMeta("up_axis", openvdb::StringMetadata("z"));
    meta.insertMeta("windfx_version", openvdb::StringMetadata(kEngineVersion));
    writeVdbFileAtomically(path, openvdb::GridCPtrVec{grid}, meta);
}

}  // namespace windfx
