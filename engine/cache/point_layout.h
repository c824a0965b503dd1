#pragma once
// Where each point of a frame goes in a point grid: its leaf (8³ voxels) and its voxel, and the
// order OpenVDB's own converters give the points (tools::PointPartitioner: leaf by leaf, voxel by
// voxel, and within a voxel by index). Kept as one permutation and the leaves' voxel offsets,
// about 4 bytes per point, so a grid can be written from it without being built
// (streamed_point_grid.cpp). Internal to the engine (it exposes OpenVDB types).
#include <openvdb/openvdb.h>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/mapped_allocator.h"

namespace windfx {

struct PointLayout {
    static constexpr std::uint32_t kVoxelsPerLeaf = 512;
    struct Leaf {
        openvdb::Coord origin;
        std::uint32_t begin = 0, end = 0;  // the leaf's points are order[begin, end)
    };
    Column<std::uint32_t> order;  // frame indices, leaf after leaf in `leaves`' order
    std::vector<Leaf> leaves;     // sorted by origin
    /// kVoxelsPerLeaf per leaf: each voxel's one-past-last point relative to the leaf's begin, in
    /// OpenVDB's voxel order (x major): a PointDataLeafNode's values.
    std::vector<std::uint32_t> voxelEnds;
};

/// Gives the voxels of points [begin, end): voxels[i − begin] (cell-centred, as PointPartitioner
/// assigns it) and kept[i − begin] = 1, or kept 0 for a point OpenVDB would drop (a non-finite
/// position). Called from several threads at once, for different ranges.
using VoxelsOf = std::function<void(std::size_t begin, std::size_t end, openvdb::Coord* voxels, std::uint8_t* kept)>;

/// Sorts `count` points into leaves and voxels, on every thread: a counting sort by leaf over
/// groups of points, then one by voxel within each leaf, both stable. Deterministic whatever the
/// threads. Throws RuntimeError for more than 2³² − 1 points or 2²³ leaves. `voxelBox`, when the
/// caller knows it (from the points' extent, say), is the box of every kept point's voxel: it
/// saves a pass over the points, and a point outside it is a std::logic_error. `groupCounts` bounds the
/// per-group leaf counts held at once (4 bytes each): the more leaves, the fewer groups.
PointLayout layoutPoints(std::size_t count, const VoxelsOf& voxelsOf, const openvdb::CoordBBox* voxelBox = nullptr,
                         std::size_t groupCounts = std::size_t(1) << 22);

}  // namespace windfx
