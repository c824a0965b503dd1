#pragma once
// The two ways windfx makes a frame's PointDataGrid named "points", which write the same file:
// - converted: built whole by OpenVDB's converters (createPointIndexGrid, createPointDataGrid,
//   appendAttribute + populateAttribute, appendGroup + setGroup), about 51 bytes per point at
//   full precision plus the point index while it is made; the reference the other is tested on.
// - streamed: only the topology, each leaf's voxel offsets and one permutation (point_layout.h),
//   about 4 bytes per point; its attribute arrays (streamed_attribute_array.h) encode their
//   values from the sets' columns as io::File::write asks for them. It can only be written, and
//   the sets and `parts` must outlive it.
// Both take the frame's attributes from frame_attributes.h and tell `read` of each group of
// columns once nothing reads it any more. Internal to the engine (it exposes OpenVDB types).
#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>

#include <memory>

#include "engine/cache/attribute_pages.h"
#include "engine/cache/cache_options.h"
#include "engine/cache/frame_attributes.h"
#include "engine/cache/frame_contract.h"

namespace windfx {

/// Positions are moved by roundingShift(options.positionCodec, voxel size) before voxels are
/// assigned; `groups` may be null.
openvdb::points::PointDataGrid::Ptr convertedPointGrid(const FrameNumbering& parts, const CacheOptions& options,
                                                       const FrameGroups* groups,
                                                       const openvdb::math::Transform& transform,
                                                       const ColumnsWritten& read);
/// The streamed grid's Blosc pages leave their headers in `pageHeaders`, to be filled in once
/// the grid is written (writeVdbFileAtomically's afterGrids: FramePages::fill).
openvdb::points::PointDataGrid::Ptr streamedPointGrid(const FrameNumbering& parts, const CacheOptions& options,
                                                      const FrameGroups* groups,
                                                      const openvdb::math::Transform& transform,
                                                      const ColumnsWritten& read,
                                                      std::shared_ptr<FramePages> pageHeaders);

/// The grid metadata both carry for `vdb_print -l`: point_attributes (all but the groups' arrays),
/// point_count and, when `groupNames` is given, point_groups.
void describePointGrid(openvdb::points::PointDataGrid& grid, std::size_t count, const std::string* groupNames);

}  // namespace windfx
