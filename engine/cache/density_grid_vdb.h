#pragma once
// The OpenVDB-typed half of density_grid.h: the grid itself, for tests and for writers that add
// it to files of their own. Internal to the engine (it exposes OpenVDB types, like vdb_file.h).
#include <openvdb/openvdb.h>
#include <vector>

#include "engine/cache/density_grid.h"

namespace windfx {

/// The density grid of the sources (density_grid.h): named "density", class fog volume,
/// background 0, a linear transform of voxel size densityVoxelSize(sources, options) with voxel
/// centres at ijk·h, grid metadata `point_count` (the particles rasterised).
openvdb::FloatGrid::Ptr densityGrid(const std::vector<DensitySource>& sources, const CacheOptions& options);

}  // namespace windfx
