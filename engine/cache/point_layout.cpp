#include "engine/cache/point_layout.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <stdexcept>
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

// A chunk's voxels, in buffers each thread keeps.
struct ChunkVoxels {
    std::vector<openvdb::Coord> voxels;
    std::vector<std::uint8_t> kept;
    void fill(const VoxelsOf& voxelsOf, std::size_t begin, std::size_t end)
    {
        voxels.resize(end - begin), kept.resize(end - begin);
        voxelsOf(begin, end, voxels.data(), kept.data());
    }
};
thread_local ChunkVoxels tChunk;

// Every point's cell: leaf << 9 | voxel, its leaf numbered by its rank by origin, or kDropped.
struct Cells {
    Column<std::uint32_t> cell;
    std::vector<openvdb::Coord> origins;  // the occupied leaves, sorted
};

// The bounding box of the points' leaves (in leaves: voxel >> 3).
openvdb::CoordBBox leafBox(std::size_t count, const VoxelsOf& voxelsOf)
{
    std::vector<openvdb::CoordBBox> boxes((count + kChunk - 1) / kChunk);
    forEachChunk(count, kChunk, [&](std::size_t begin, std::size_t end) {
        ChunkVoxels& chunk = tChunk;
        chunk.fill(voxelsOf, begin, end);
        openvdb::CoordBBox b;
        for (std::size_t j = 0; j < end - begin; ++j)
            if (chunk.kept[j]) b.expand(chunk.voxels[j] >> 3);
        boxes[begin / kChunk] = b;
    });
    openvdb::CoordBBox box;
    for (const openvdb::CoordBBox& b : boxes)
        if (!b.empty()) box.expand(b);
    return box;
}

// Over a bounding box of at most kDenseLeaves leaves (a plume's, a shot's), a dense table marks
// the occupied leaves and numbers them: one pass over the points, then one over their cells.
constexpr std::uint64_t kDenseLeaves = std::uint64_t(1) << 22;  // below 2²³: a table index fits a cell

bool fitsDensely(const openvdb::CoordBBox& box)
{
    const openvdb::Coord d = box.dim();  // each at most 2²⁹: the products below cannot overflow
    const std::uint64_t x = std::uint64_t(d.x()), y = std::uint64_t(d.y()), z = std::uint64_t(d.z());
    return x <= kDenseLeaves && y <= kDenseLeaves && x * y <= kDenseLeaves && x * y * z <= kDenseLeaves;
}

Cells denseCells(std::size_t count, const VoxelsOf& voxelsOf, const openvdb::CoordBBox& box)
{
    const openvdb::Coord dim = box.dim();
    const std::size_t ny = std::size_t(dim.y()), nz = std::size_t(dim.z());
    // x major, as Coord's order: numbering the table in index order numbers the leaves by origin.
    auto indexOf = [&](const openvdb::Coord& leaf) {
        const openvdb::Coord d = leaf - box.min();
        return std::uint32_t((std::size_t(d.x()) * ny + std::size_t(d.y())) * nz + std::size_t(d.z()));
    };
    Cells cells;
    cells.cell.resize(count);
    std::vector<std::uint32_t> table(std::size_t(dim.x()) * ny * nz, 0);  // marks, then numbers
    forEachChunk(count, kChunk, [&](std::size_t begin, std::size_t end) {
        ChunkVoxels& chunk = tChunk;
        chunk.fill(voxelsOf, begin, end);
        std::uint32_t last = kDropped;
        for (std::size_t j = 0; j < end - begin; ++j) {
            if (!chunk.kept[j]) {
                cells.cell[begin + j] = kDropped;
                continue;
            }
            const openvdb::Coord leaf = chunk.voxels[j] >> 3;
            if (!box.isInside(leaf)) throw std::logic_error("a point's voxel lies outside the box given for the frame");
            const std::uint32_t at = indexOf(leaf);
            cells.cell[begin + j] = at << 9 | voxelIndex(chunk.voxels[j]);
            if (at == last) continue;
            // Read before writing: the table's lines stay shared between the threads once marked.
            std::atomic_ref<std::uint32_t> mark(table[at]);
            if (!mark.load(std::memory_order_relaxed)) mark.store(1, std::memory_order_relaxed);
            last = at;
        }
    });
    std::uint32_t next = 0;
    for (std::size_t at = 0; at < table.size(); ++at) {
        if (!table[at]) continue;
        table[at] = next++;
        const std::size_t x = at / (ny * nz), y = (at / nz) % ny, z = at % nz;
        cells.origins.push_back((box.min() + openvdb::Coord(int(x), int(y), int(z))) << 3);
    }
    forEachChunk(count, kChunk, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const std::uint32_t c = cells.cell[i];
            if (c != kDropped) cells.cell[i] = table[c >> 9] << 9 | (c & 511);
        }
    });
    return cells;
}

// Any wider spread: each chunk's leaves found through a hash set, merged and sorted, then each
// point's number looked up in a hash map.
Cells hashedCells(std::size_t count, const VoxelsOf& voxelsOf)
{
    Cells cells;
    std::vector<std::vector<openvdb::Coord>> found((count + kChunk - 1) / kChunk);
    forEachChunk(count, kChunk, [&](std::size_t begin, std::size_t end) {
        ChunkVoxels& chunk = tChunk;
        chunk.fill(voxelsOf, begin, end);
        std::unordered_set<openvdb::Coord, CoordHash> seen;
        openvdb::Coord last(std::numeric_limits<openvdb::Int32>::min());
        for (std::size_t j = 0; j < end - begin; ++j) {
            if (!chunk.kept[j]) continue;
            const openvdb::Coord origin = leafOrigin(chunk.voxels[j]);
            if (origin != last) seen.insert(last = origin);
        }
        found[begin / kChunk].assign(seen.begin(), seen.end());
    });
    for (std::vector<openvdb::Coord>& f : found) cells.origins.insert(cells.origins.end(), f.begin(), f.end());
    found = {};
    parallelSort(cells.origins.begin(), cells.origins.end(), std::less<>());
    cells.origins.erase(std::unique(cells.origins.begin(), cells.origins.end()), cells.origins.end());
    if (cells.origins.size() > kMaxLeaves) return cells;  // refused by the caller
    std::unordered_map<openvdb::Coord, std::uint32_t, CoordHash> numbers;
    numbers.reserve(cells.origins.size());
    for (std::size_t l = 0; l < cells.origins.size(); ++l) numbers.emplace(cells.origins[l], std::uint32_t(l));
    cells.cell.resize(count);
    forEachChunk(count, kChunk, [&](std::size_t begin, std::size_t end) {
        ChunkVoxels& chunk = tChunk;
        chunk.fill(voxelsOf, begin, end);
        openvdb::Coord last(std::numeric_limits<openvdb::Int32>::min());
        std::uint32_t leaf = 0;
        for (std::size_t j = 0; j < end - begin; ++j) {
            if (!chunk.kept[j]) {
                cells.cell[begin + j] = kDropped;
                continue;
            }
            const openvdb::Coord origin = leafOrigin(chunk.voxels[j]);
            if (origin != last) leaf = numbers.at(last = origin);
            cells.cell[begin + j] = leaf << 9 | voxelIndex(chunk.voxels[j]);
        }
    });
    return cells;
}

}  // namespace

PointLayout layoutPoints(std::size_t count, const VoxelsOf& voxelsOf, const openvdb::CoordBBox* voxelBox,
                         std::size_t groupCounts)
{
    if (count >= kDropped) throw RuntimeError("a frame of " + std::to_string(count) + " points is too large to write");
    PointLayout layout;

    openvdb::CoordBBox box;
    if (!voxelBox)
        box = leafBox(count, voxelsOf);
    else if (!voxelBox->empty())
        box = openvdb::CoordBBox(voxelBox->min() >> 3, voxelBox->max() >> 3);
    Cells cells;
    if (!box.empty()) cells = fitsDensely(box) ? denseCells(count, voxelsOf, box) : hashedCells(count, voxelsOf);
    if (cells.origins.size() > kMaxLeaves) {
        throw RuntimeError("a frame spread over " + std::to_string(cells.origins.size()) +
                           " leaves is too large to write: raise the cache's voxel_size");
    }
    const std::size_t leaves = cells.origins.size();
    if (leaves == 0) return layout;

    // Each group's count of points per leaf. Groups are runs of whole chunks, so which points
    // share one never depends on the threads.
    const std::size_t chunks = (count + kChunk - 1) / kChunk;
    const std::size_t groups = std::clamp<std::size_t>(groupCounts / leaves, 1, std::max<std::size_t>(chunks, 1));
    const std::size_t groupPoints = ((chunks + groups - 1) / groups) * kChunk;
    std::vector<std::uint32_t> starts(groups * leaves, 0);  // group g's counts, then its first slots
    forEachChunk(count, groupPoints, [&](std::size_t groupBegin, std::size_t groupEnd) {
        std::uint32_t* counts = starts.data() + (groupBegin / groupPoints) * leaves;
        for (std::size_t i = groupBegin; i < groupEnd; ++i)
            if (cells.cell[i] != kDropped) ++counts[cells.cell[i] >> 9];
    });

    // Leaf by leaf, group by group: where each group's points of each leaf go.
    layout.leaves.resize(leaves);
    std::uint32_t next = 0;
    for (std::size_t l = 0; l < leaves; ++l) {
        layout.leaves[l].origin = cells.origins[l];
        layout.leaves[l].begin = next;
        for (std::size_t g = 0; g < groups; ++g) {
            const std::uint32_t n = starts[g * leaves + l];
            starts[g * leaves + l] = next;
            next += n;
        }
        layout.leaves[l].end = next;
    }

    // The points by leaf, in index order within each (a stable scatter per group), with their
    // voxels beside them ...
    layout.order.resize(next);
    Column<std::uint16_t> voxelOf(next);
    forEachChunk(count, groupPoints, [&](std::size_t groupBegin, std::size_t groupEnd) {
        std::uint32_t* slot = starts.data() + (groupBegin / groupPoints) * leaves;
        for (std::size_t i = groupBegin; i < groupEnd; ++i) {
            const std::uint32_t cell = cells.cell[i];
            if (cell == kDropped) continue;
            const std::uint32_t at = slot[cell >> 9]++;
            layout.order[at] = std::uint32_t(i);
            voxelOf[at] = std::uint16_t(cell & 511);
        }
    });
    starts = {}, cells = Cells{};

    // ... then by voxel within each leaf (a stable counting sort), with each voxel's end.
    layout.voxelEnds.resize(leaves * PointLayout::kVoxelsPerLeaf);
    forEachChunk(leaves, 64, [&](std::size_t first, std::size_t end) {
        std::vector<std::uint32_t> sorted;
        std::uint32_t slots[PointLayout::kVoxelsPerLeaf];
        for (std::size_t l = first; l < end; ++l) {
            std::uint32_t* points = layout.order.data() + layout.leaves[l].begin;
            const std::uint16_t* voxels = voxelOf.data() + layout.leaves[l].begin;
            const std::size_t n = layout.leaves[l].end - layout.leaves[l].begin;
            std::uint32_t* ends = layout.voxelEnds.data() + l * PointLayout::kVoxelsPerLeaf;
            std::fill(ends, ends + PointLayout::kVoxelsPerLeaf, 0u);
            for (std::size_t j = 0; j < n; ++j) ++ends[voxels[j]];
            std::uint32_t sum = 0;
            for (std::uint32_t v = 0; v < PointLayout::kVoxelsPerLeaf; ++v) {
                slots[v] = sum;
                ends[v] = sum += ends[v];
            }
            sorted.resize(n);
            for (std::size_t j = 0; j < n; ++j) sorted[slots[voxels[j]]++] = points[j];
            std::copy(sorted.begin(), sorted.end(), points);
        }
    });
    return layout;
}

}  // namespace windfx
