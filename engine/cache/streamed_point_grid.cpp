// The frame's point grid as topology, voxel offsets and a permutation, with arrays that encode
// their values as the file is written (point_grids.h).
#include <openvdb/points/AttributeGroup.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "core/errors.h"
#include "core/parallel.h"
#include "engine/cache/point_grids.h"
#include "engine/cache/point_layout.h"
#include "engine/cache/streamed_attribute_array.h"

namespace windfx {

namespace vdbp = openvdb::points;

namespace {

using MakeArray = std::function<vdbp::AttributeArray::Ptr(std::size_t sequence)>;
// Each leaf's points, in the order the writer visits the leaves (the tree's).
using LeafPoints = std::vector<std::pair<const std::uint32_t*, std::uint32_t>>;

// The arrays of one attribute: a column shared by all leaves, and the leaves' arrays over it.
// `compact` arrays are stored as one value when their values are all one, as populateAttribute
// and setGroup leave them (createPointDataGrid never compacts P).
template <class Array>
MakeArray streamedArrays(const LeafPoints& leaves, std::shared_ptr<const PointLayout> layout,
                         std::shared_ptr<ColumnsAnnouncer> announce, std::shared_ptr<FramePages> pageHeaders,
                         std::optional<FrameColumns> read, bool compact,
                         std::function<void(const std::uint32_t*, std::size_t, typename Array::StorageType*)> encode)
{
    using Streamed = StreamedAttributeArray<typename Array::ValueType, typename Array::Codec>;
    auto column = std::make_shared<typename Streamed::Column>();
    // The layout the leaves' points point into lives as long as the column.
    column->encode = [layout, encode = std::move(encode)](const std::uint32_t* order, std::size_t count,
                                                          typename Array::StorageType* out) {
        encode(order, count, out);
    };
    for (const auto& [order, size] : leaves) column->leaves.push_back({order, size, false});
    column->leavesLeft = leaves.size();
    column->pageHeaders = std::move(pageHeaders);
    if (read) column->written = [announce, columns = *read] { announce->through(columns); };
    return [column, compact](std::size_t sequence) {
        auto array = std::make_shared<Streamed>(column, sequence);
        if (compact) {
            std::vector<typename Array::StorageType> scratch;
            array->compactLikeTyped(scratch);
        }
        return array;
    };
}

// Transform::worldToIndex without a virtual call per point: the uniform scale map of
// createLinearTransform multiplies by its inverse scale, the same arithmetic and so the same bits;
// any other map goes through the transform.
class WorldToIndex {
public:
    explicit WorldToIndex(const openvdb::math::Transform& transform) : mTransform(transform.copy())
    {
        if (const auto scale = transform.constMap<openvdb::math::UniformScaleMap>()) {
            mInverseScale = scale->getInvScale();
            mUniformScale = true;
        }
    }
    /// Whether each index coordinate grows with its world coordinate alone (a uniform scale).
    bool monotone() const { return mUniformScale; }
    openvdb::Vec3d operator()(const openvdb::Vec3d& p) const
    {
        if (!mUniformScale) return mTransform->worldToIndex(p);
        return openvdb::Vec3d(p.x() * mInverseScale.x(), p.y() * mInverseScale.y(), p.z() * mInverseScale.z());
    }

private:
    openvdb::math::Transform::ConstPtr mTransform;
    openvdb::Vec3d mInverseScale;
    bool mUniformScale = false;
};

// Coord::round, ⌊x + ½⌋ on each axis, without a call to libm's floor (the engine is built for
// SSE2, which has no rounding instruction): a truncation and its correction give the same
// integer for any coordinate a grid can hold.
openvdb::Coord roundToVoxel(const openvdb::Vec3d& index)
{
    auto round = [](double x) {
        const double y = x + 0.5;
        const auto t = static_cast<std::int64_t>(y);
        return static_cast<openvdb::Int32>(static_cast<double>(t) > y ? t - 1 : t);
    };
    return openvdb::Coord(round(index.x()), round(index.y()), round(index.z()));
}

// Calls f(i, p) for the frame's points [begin, end) with p the position positionsOf gives point
// i, reading the sets' columns in order rather than point by point.
template <class F>
void forWrittenPositions(const FrameNumbering& parts, UpAxis axis, std::size_t begin, std::size_t end, F&& f)
{
    std::size_t first = 0;
    for (const FramePart& part : parts) {
        const std::size_t lo = std::max(begin, first), hi = std::min(end, part.end);
        const float *x = part.set->px.data(), *y = part.set->py.data(), *z = part.set->pz.data();
        if (axis == UpAxis::Y) {
            for (std::size_t i = lo; i < hi; ++i) f(i, openvdb::Vec3f(x[i - first], z[i - first], -y[i - first]));
        } else {
            for (std::size_t i = lo; i < hi; ++i) f(i, openvdb::Vec3f(x[i - first], y[i - first], z[i - first]));
        }
        first = part.end;
    }
}

// The box of the voxels voxelOf gives the frame's finite positions, from their extent on each axis
// (voxelOf growing with each coordinate alone); empty when no position is finite.
template <class VoxelOf>
openvdb::CoordBBox voxelBoxOf(const FrameNumbering& parts, UpAxis axis, const VoxelOf& voxelOf)
{
    struct Extent {
        openvdb::Vec3f lo{std::numeric_limits<float>::max()}, hi{std::numeric_limits<float>::lowest()};
        bool any = false;
    };
    constexpr std::size_t kChunk = 1 << 16;
    const std::size_t n = pointCount(parts);
    std::vector<Extent> extents((n + kChunk - 1) / kChunk);
    forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
        Extent e;
        forWrittenPositions(parts, axis, begin, end, [&](std::size_t, const openvdb::Vec3f& p) {
            if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) return;
            e.lo = openvdb::math::minComponent(e.lo, p), e.hi = openvdb::math::maxComponent(e.hi, p);
            e.any = true;
        });
        extents[begin / kChunk] = e;
    });
    Extent all;
    for (const Extent& e : extents) {
        if (!e.any) continue;
        all.lo = openvdb::math::minComponent(all.lo, e.lo), all.hi = openvdb::math::maxComponent(all.hi, e.hi);
        all.any = true;
    }
    return all.any ? openvdb::CoordBBox(voxelOf(all.lo), voxelOf(all.hi)) : openvdb::CoordBBox();
}

// The descriptor OpenVDB's converters give this frame: the attributes, codecs and groups
// appended by the same calls to a grid of one point per set.
vdbp::AttributeSet::Descriptor::Ptr frameDescriptor(const FrameNumbering& parts, const CacheOptions& options,
                                                    const FrameGroups* groups)
{
    std::vector<ParticleSet> probes;
    probes.reserve(parts.size());
    for (const FramePart& part : parts)
        probes.emplace_back(part.set->tracksDrift(), part.set->tracksRotation(), part.set->tracksHits()).resize(1);
    std::vector<FramePart> probeList;
    for (std::size_t s = 0; s < probes.size(); ++s) probeList.push_back({&probes[s], s + 1});
    if (probeList.empty()) {
        probes.emplace_back().resize(1);
        probeList.push_back({&probes[0], 1});
    }
    const FrameNumbering probeParts(std::move(probeList));
    const auto grid =
        convertedPointGrid(probeParts, options, groups, *openvdb::math::Transform::createLinearTransform(1.0), {});
    return grid->tree().cbeginLeaf()->attributeSet().descriptorPtr();
}

}  // namespace

vdbp::PointDataGrid::Ptr streamedPointGrid(const FrameNumbering& parts, const CacheOptions& options,
                                           const FrameGroups* groups, const openvdb::math::Transform& transform,
                                           const ColumnsWritten& read, std::shared_ptr<FramePages> pageHeaders)
{
    auto announce = std::make_shared<ColumnsAnnouncer>(read);
    const std::size_t count = pointCount(parts);
    const auto positions = positionsOf(parts, options.upAxis);
    const double shift = roundingShift(options.positionCodec, transform.voxelSize()[0]);
    // The voxel of each point exactly as PointPartitioner assigns it, from the same position: the
    // written one moved by `shift`, in double (ShiftedPositions).
    const WorldToIndex toIndex(transform);
    auto voxelOf = [&](const openvdb::Vec3f& written) {
        return roundToVoxel(toIndex(openvdb::Vec3d(written) + shift));  // worldToIndexCellCentered
    };
    // Under a uniform scale a point's voxel grows with its position on each axis, so the voxels' box
    // is the voxels of the positions' extent: a pass of comparisons rather than one of roundings.
    std::optional<openvdb::CoordBBox> voxelBox;
    if (toIndex.monotone()) voxelBox = voxelBoxOf(parts, options.upAxis, voxelOf);
    auto layout = std::make_shared<PointLayout>(layoutPoints(
        count,
        [&](std::size_t begin, std::size_t end, openvdb::Coord* voxels, std::uint8_t* kept) {
            forWrittenPositions(parts, options.upAxis, begin, end, [&](std::size_t i, const openvdb::Vec3f& written) {
                const openvdb::Vec3d p = openvdb::Vec3d(written) + shift;
                kept[i - begin] = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
                if (kept[i - begin]) voxels[i - begin] = voxelOf(written);
            });
        },
        voxelBox ? &*voxelBox : nullptr));

    const vdbp::AttributeSet::Descriptor::Ptr descriptor = frameDescriptor(parts, options, groups);

    // The topology: each leaf with its voxel offsets, made in parallel and added in order; then
    // the leaves in the order the tree (and so the writer) visits them.
    auto tree = std::make_shared<vdbp::PointDataTree>();
    {
        std::vector<std::unique_ptr<vdbp::PointDataTree::LeafNodeType>> made(layout->leaves.size());
        forEachIndex(0, made.size(), [&](std::size_t l) {
            made[l] = std::make_unique<vdbp::PointDataTree::LeafNodeType>(layout->leaves[l].origin);
            const auto* ends = layout->voxelEnds.data() + l * PointLayout::kVoxelsPerLeaf;
            made[l]->setOffsets(std::vector<openvdb::PointDataIndex32>(ends, ends + PointLayout::kVoxelsPerLeaf));
        });
        for (auto& leaf : made) tree->addLeaf(leaf.release());
        layout->voxelEnds = {};
    }
    std::vector<vdbp::PointDataTree::LeafNodeType*> visited;
    LeafPoints leafPoints;
    for (auto leaf = tree->beginLeaf(); leaf; ++leaf) {
        const auto at = std::lower_bound(
            layout->leaves.begin(), layout->leaves.end(), leaf->origin(),
            [](const PointLayout::Leaf& l, const openvdb::Coord& origin) { return l.origin < origin; });
        visited.push_back(&*leaf);
        leafPoints.emplace_back(layout->order.data() + at->begin, at->end - at->begin);
    }

    std::vector<MakeArray> arrays(descriptor->size());
    // The last attribute written tells of every column, the emitters' (read by the groups) too.
    auto readAt = [&](std::size_t position, std::optional<FrameColumns> columns) {
        return position + 1 == arrays.size() ? std::optional<FrameColumns>(FrameColumns::Emitters) : columns;
    };
    withPositionArray(options.positionCodec, [&](auto* typed) {
        using Array = std::remove_pointer_t<decltype(typed)>;
        const std::size_t position = descriptor->find("P");
        // createPointDataGrid's offset of each point from its voxel's centre, in index space.
        arrays.at(position) = streamedArrays<Array>(
            leafPoints, layout, announce, pageHeaders, readAt(position, FrameColumns::Positions), /*compact=*/false,
            [positions, shift, toIndex](const std::uint32_t* order, std::size_t n, typename Array::StorageType* out) {
                positions.gather(order, n, [&](std::size_t j, const openvdb::Vec3f& p) {
                    const openvdb::Vec3d index = toIndex(openvdb::Vec3d(p) + shift);
                    const openvdb::Vec3f offset(index - roundToVoxel(index).asVec3d());
                    Array::Codec::encode(offset, out[j]);
                });
            });
    });
    forEachFrameAttribute(parts, options, [&](const char* name, auto* typed, const auto& values, auto columns) {
        using Array = std::remove_pointer_t<decltype(typed)>;
        const std::size_t position = descriptor->find(name);
        arrays.at(position) = streamedArrays<Array>(
            leafPoints, layout, announce, pageHeaders, readAt(position, columns), /*compact=*/true,
            [values](const std::uint32_t* order, std::size_t n, typename Array::StorageType* out) {
                values.gather(order, n, [&](std::size_t j, const auto& value) { Array::Codec::encode(value, out[j]); });
            });
    });
    std::string groupNames;
    if (groups) {
        // Each group array's byte of a point: the bits of its set's group and of its emitter's.
        struct Masks {
            std::vector<std::uint8_t> ofSet, ofEmitter;
        };
        std::map<std::size_t, Masks> masks;
        std::vector<std::string> named;
        auto addBit = [&](const std::string& name, std::vector<std::uint8_t> Masks::*of, std::size_t which) {
            const auto [position, bit] = descriptor->groupIndex(name);
            std::vector<std::uint8_t>& m = masks[position].*of;
            m.resize(std::max(m.size(), which + 1));
            m[which] |= std::uint8_t(1u << bit);
            if (std::find(named.begin(), named.end(), name) == named.end()) {
                named.push_back(name);
                groupNames += (groupNames.empty() ? "" : " ") + name;
            }
        };
        for (std::size_t s = 0; s < parts.size() && s < groups->setNames.size(); ++s)
            addBit(groups->setNames[s], &Masks::ofSet, s);
        for (std::size_t e = 0; e < groups->emitterNames.size(); ++e)
            addBit(groups->emitterNames[e], &Masks::ofEmitter, e);
        for (const auto& entry : masks) {  // not a structured binding: clang 14 cannot capture one
            const std::size_t position = entry.first;
            const Masks& m = entry.second;
            auto membership = setsAttribute<std::uint8_t>(
                parts,
                [m](const ParticleSet& s, std::size_t i, std::size_t k) {
                    const std::uint32_t e = s.emitterAt(i);
                    return std::uint8_t((k < m.ofSet.size() ? m.ofSet[k] : 0) |
                                        (e < m.ofEmitter.size() ? m.ofEmitter[e] : 0));
                },
                [](const ParticleSet& s, std::size_t i) { touch(s.id, i); });
            arrays.at(position) = streamedArrays<vdbp::GroupAttributeArray>(
                leafPoints, layout, announce, pageHeaders, readAt(position, std::nullopt), /*compact=*/true,
                [membership](const std::uint32_t* order, std::size_t n, vdbp::GroupType* out) {
                    membership.gather(order, n, [&](std::size_t j, vdbp::GroupType bits) { out[j] = bits; });
                });
        }
    }
    for (std::size_t position = 0; position < arrays.size(); ++position) {
        if (!arrays[position])
            throw RuntimeError("the frame's point attribute " + std::to_string(position) + " has no values");
    }

    // Every leaf's attributes, in parallel (each array settles only its own leaf).
    forEachIndex(0, visited.size(), [&](std::size_t sequence) {
        auto set = std::make_unique<vdbp::AttributeSet>(descriptor, 1);
        for (std::size_t position = 0; position < arrays.size(); ++position)
            set->replace(position, arrays[position](sequence));
        visited[sequence]->replaceAttributeSet(set.release(), /*allowMismatchingDescriptors=*/true);
    });
    if (layout->leaves.empty()) announce->through(FrameColumns::Emitters);

    auto grid = vdbp::PointDataGrid::create(tree);
    grid->setTransform(transform.copy());
    grid->setName("points");
    describePointGrid(*grid, count, groups ? &groupNames : nullptr);
    return grid;
}

}  // namespace windfx
