#pragma once
// The wind as an OpenVDB grid: a Vec3SGrid named "vel" sampled at voxel centres over a box,
// vector type contravariant-relative (as Houdini expects velocity), for viewing and checking
// the field in other tools (e.g. `vdb_tool -read FILE.vdb -div -print`).
#include <cstdint>
#include <filesystem>

#include "engine/vdb_cache.h"
#include "fields/wind_field.h"

namespace windfx {

struct WindGridOptions {
    Vec3d min{-5.0, -5.0, 0.0}, max{5.0, 5.0, 5.0};  // m
    double voxelSize = 0.0;                          // m; 0 = the longest side / 64
    double time = 0.0;                               // s
};

/// The voxel size writeWindGrid uses for these options.
double windGridVoxelSize(const WindGridOptions& options);

/// Writes the grid atomically. Throws InputError for a box of more than 512³ voxels.
void writeWindGrid(const std::filesystem::path& path, const WindField& wind, const WindGridOptions& options,
                   const FrameMetadata& metadata);

}  // namespace windfx
