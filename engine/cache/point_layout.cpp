#include "engine/cache/point_layout.h"

#include <algorithm>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "core/errors.h"
#include "core/parallel.h"

namespace windfx {

namespace {

constexpr std::size_t kChunk = 1 << 16;
constexpr std::uint32_t kDropped = std::numeric_limits<std::uint32_t>::max();
constexpr std::size_t kMaxLeaves = std::size_t(1) << 23;  // leaf << 9 | voxel fits 32 bits below kDropped

struct CoordHash {
    std::size_t operator()(const openvdb::Coord& c) const { return c.hash<30>(); }
};

openvdb::Coord leafOrigin(const openvdb::Coord& ijk) { return ijk & ~openvdb::Int32(7); }

std::uint32_t voxelIndex(const openvdb::Coord& ijk)
{
    return std::uint32_t(((ijk.x() & 7) << 6) | ((ijk.y() & 7) << 3) | (ijk.z() & 7));
}

}  // namespace

PointLayout layoutPoints(std::size_t count, const std::function<bool(std::size_t, openvdb::Coord&)>& voxelOf)
{
    if (count >= kDropped) throw RuntimeError("a frame of " + std::to_string(count) + " points is too large to write");
    PointLayout layout;

    // The occupied leaves, each chunk's found on its own and merged in chunk order, then sorted.
    std::vector<std::vector<openvdb::Coord>> found((count + kChunk - 1) / kChunk);
    forEachChunk(count, kChunk, [&](std::size_t begin, std::size_t end) {
        std::unordered_set<openvdb::Coord, CoordHash> seen;
        openvdb::Coord ijk, last(std::numeric_limits<openvdb::Int32>::min());
        for (std::size_t i = begin; i < end; ++i) {
            if (!voxelOf(i, ijk)) continue;
            const openvdb::Coord origin = leafOrigin(ijk);
            if (origin != last) seen.insert(last = origin);
        }
        found[begin / kChunk].assign(seen.begin(), seen.end());
    });
    std::vector<openvdb::Coord> origins;
    for (std::vector<openvdb::Coord>& f : found) origins.insert(origins.end(), f.begin(), f.end());
    found = {};
    std::sort(origins.begin(), origins.end());
    origins.erase(std::unique(origins.begin(), origins.end()), origins.end());
    if (origins.size() > kMaxLeaves) {
        throw RuntimeError("a frame spread over " + std::to_string(origins.size()) +
                           " leaves is too large to write: raise the cache's voxel_size");
    }
    std::unordered_map<openvdb::Coord, std::uint32_t, CoordHash> leafOf;
    leafOf.reserve(origins.size());
    for (std::size_t l = 0; l < origins.size(); ++l) leafOf.emplace(origins[l], std::uint32_t(l));

    // Each point's cell: its leaf's number and its voxel in the leaf.
    std::vector<std::uint32_t> cells(count);
    forEachChunk(count, kChunk, [&](std::size_t begin, std::size_t end) {
        openvdb::Coord ijk, last(std::numeric_limits<openvdb::Int32>::min());
        std::uint32_t leaf = 0;
        for (std::size_t i = begin; i < end; ++i) {
            if (!voxelOf(i, ijk)) {
                cells[i] = kDropped;
                continue;
            }
            const openvdb::Coord origin = leafOrigin(ijk);
            if (origin != last) leaf = leafOf.at(last = origin);
            cells[i] = leaf << 9 | voxelIndex(ijk);
        }
    });
    leafOf = {};

    // A counting sort by cell keeps the points of a cell in index order, as PointPartitioner does.
    std::vector<std::uint32_t> starts(origins.size() * PointLayout::kVoxelsPerLeaf + 1, 0);
    for (std::uint32_t cell : cells)
        if (cell != kDropped) ++starts[cell + 1];
    for (std::size_t c = 1; c < starts.size(); ++c) starts[c] += starts[c - 1];
    layout.order.resize(starts.back());
    layout.leaves.resize(origins.size());
    layout.voxelEnds.resize(origins.size() * PointLayout::kVoxelsPerLeaf);
    for (std::size_t l = 0; l < origins.size(); ++l) {
        PointLayout::Leaf& leaf = layout.leaves[l];
        leaf.origin = origins[l];
        leaf.begin = starts[l * PointLayout::kVoxelsPerLeaf];
        leaf.end = starts[(l + 1) * PointLayout::kVoxelsPerLeaf];
        for (std::uint32_t v = 0; v < PointLayout::kVoxelsPerLeaf; ++v) {
            layout.voxelEnds[l * PointLayout::kVoxelsPerLeaf + v] =
                starts[l * PointLayout::kVoxelsPerLeaf + v + 1] - leaf.begin;
        }
    }
    for (std::size_t i = 0; i < count; ++i) {
        if (cells[i] != kDropped) layout.order[starts[cells[i]]++] = std::uint32_t(i);
    }
    return layout;
}

}  // namespace windfx
