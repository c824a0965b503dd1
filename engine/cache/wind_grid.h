#pragma once
// The wind as an OpenVDB grid: a Vec3SGrid named "vel" sampled at voxel centres over a box,
// vector type contravariant-relative (as Houdini expects velocity), for viewing and checking
// the field in other tools (e.g. `vdb_tool -read FILE.vdb -div -print`) and as a per-frame
// output beside the points (docs/EXTRA-OUTPUTS.md).
//
// In a y-up file (CacheOptions::upAxis) the lattice is axis-aligned in y-up: each voxel centre X'
// is mapped back to the engine's z-up world, the wind is sampled there and turned into y-up,
// u'(X') = R u(Rᵀ X') with R the rotation of up_axis.h. R permutes axes with one sign, so the
// y-up lattice is the z-up lattice turned and the two files hold the same samples.
#include <cstdint>
#include <filesystem>

#include "engine/cache/cache_options.h"
#include "engine/cache/frame_contract.h"
#include "engine/cache/up_axis.h"
#include "fields/wind_field.h"

namespace windfx {

struct WindGridOptions {
    Vec3d min{-5.0, -5.0, 0.0}, max{5.0, 5.0, 5.0};  // m, the box in the engine's z-up world
    double voxelSize = 0.0;                          // m; 0 = the longest side / 64
    double time = 0.0;                               // s
    UpAxis upAxis = UpAxis::Z;                       // the frame of the lattice and the vectors
};

/// The most voxels a wind grid may have: 512³.
inline constexpr std::uint64_t kMaxWindGridVoxels = std::uint64_t(512) * 512 * 512;

/// The voxel size writeWindGrid uses for these options.
double windGridVoxelSize(const WindGridOptions& options);

/// How many voxels writeWindGrid would sample: the lattice that covers the box.
std::uint64_t windGridVoxelCount(const WindGridOptions& options);

/// The grid of a frame's wind file: the [domain] box, [cache] wind_voxel_size and up axis, at
/// `time` (s).
WindGridOptions windFrameOptions(const Vec3d& domainMin, const Vec3d& domainMax, const CacheOptions& cache,
                                 double time);

/// Writes the grid atomically with the frame file metadata (vdb_file.h). Throws InputError for a
/// box of more than kMaxWindGridVoxels voxels.
void writeWindGrid(const std::filesystem::path& path, const WindField& wind, const WindGridOptions& options,
                   const FrameMetadata& metadata);

/// A frame's wind file: writeWindGrid of a private copy of `wind`. Safe on a writer thread while the
/// simulation runs: the copy's cache of gauge fits (wind_field.h) is not shared with the
/// simulation's.
void writeWindFrame(const std::filesystem::path& path, const WindField& wind, const WindGridOptions& options,
                    const FrameMetadata& metadata);

}  // namespace windfx
