#include "engine/cache/frame_reader.h"

#include <openvdb/openvdb.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>

#include <algorithm>
#include <optional>

#include "core/errors.h"
#include "core/parallel.h"
#include "core/vdb_file_check.h"
#include "engine/cache/frame_layout_reader.h"
#include "engine/cache/up_axis.h"
#include "engine/cache/vdb_file.h"

namespace windfx {

namespace vdbp = openvdb::points;

const FrameAttribute* FrameData::attribute(const std::string& name) const
{
    for (const FrameAttribute& a : attributes)
        if (a.name == name) return &a;
    return nullptr;
}

const FrameGroup* FrameData::group(const std::string& name) const
{
    for (const FrameGroup& g : groups)
        if (g.name == name) return &g;
    return nullptr;
}

const MetadataEntry* FrameData::metadataEntry(const std::string& name) const
{
    for (const MetadataEntry& m : metadata)
        if (m.name == name) return &m;
    return nullptr;
}

namespace {

using Leaf = vdbp::PointDataTree::LeafNodeType;

// How an attribute's values land in its column, by its value type; nullopt for types not read.
enum class ValueKind { Float, Vec3, Quat, Double, Vec3d, Integer };

std::optional<ValueKind> columnOf(const std::string& type)
{
    if (type == "float") return ValueKind::Float;
    if (type == "vec3s") return ValueKind::Vec3;
    if (type == "quats") return ValueKind::Quat;
    if (type == "double") return ValueKind::Double;
    if (type == "vec3d") return ValueKind::Vec3d;
    for (const char* t : {"bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "uint64"})
        if (type == t) return ValueKind::Integer;
    return std::nullopt;
}

int widthOf(ValueKind c) { return c == ValueKind::Vec3 || c == ValueKind::Vec3d ? 3 : c == ValueKind::Quat ? 4 : 1; }

// The attribute of one leaf appended at point n onwards: n is the frame's index of the leaf's first
// point. Vectors are turned back from the file's up axis (a colour is not a direction).
template <class Integer>
void readIntegers(const Leaf& leaf, std::size_t pos, std::size_t n, FrameAttribute& out)
{
    const vdbp::AttributeHandle<Integer> h(leaf.constAttributeArray(pos));
    for (auto idx = leaf.beginIndexOn(); idx; ++idx) out.integers[n++] = static_cast<std::int64_t>(h.get(*idx));
}

// An array's values as stored, when they are the values (the null codec, one per point, not
// uniform) and the leaf's points are all in active voxels, so index order is point order; nullptr
// otherwise, and the attribute is read through its handle.
// `allOn`: the leaf's points are all in active voxels (onPointCount, a walk of the leaf's voxels,
// counted once per leaf).
template <class Value>
const Value* storedValues(const vdbp::AttributeArray& array, bool allOn)
{
    if (array.codecType() != vdbp::NullCodec::name() || array.isUniform() || array.stride() != 1 ||
        array.valueTypeSize() != sizeof(Value) || !allOn)
        return nullptr;
    return reinterpret_cast<const Value*>(array.constDataAsByteArray());
}

void readLeafAttribute(const Leaf& leaf, bool allOn, std::size_t pos, ValueKind column, UpAxis axis, std::size_t n,
                       FrameAttribute& out)
{
    const bool turn = out.name != "Cd";
    const vdbp::AttributeArray& array = leaf.constAttributeArray(pos);
    const std::size_t count = static_cast<std::size_t>(leaf.pointCount());
    switch (column) {
        case ValueKind::Float:
            if (const float* v = storedValues<float>(array, allOn)) {
                std::copy(v, v + count, out.values.begin() + static_cast<std::ptrdiff_t>(n));
                return;
            }
            break;
        case ValueKind::Vec3:
            if (const float* v = reinterpret_cast<const float*>(storedValues<openvdb::Vec3f>(array, allOn))) {
                float* to = out.values.data() + 3 * n;
                if (!turn || axis == UpAxis::Z) {
                    std::copy(v, v + 3 * count, to);
                    return;
                }
                for (std::size_t i = 0; i < count; ++i) {
                    const Vec3f u = fromUpAxis(axis, Vec3f{v[3 * i], v[3 * i + 1], v[3 * i + 2]});
                    to[3 * i] = u.x, to[3 * i + 1] = u.y, to[3 * i + 2] = u.z;
                }
                return;
            }
            break;
        case ValueKind::Quat:
            if (const float* v =
                    reinterpret_cast<const float*>(storedValues<openvdb::math::Quat<float>>(array, allOn))) {
                float* to = out.values.data() + 4 * n;
                for (std::size_t i = 0; i < count; ++i) {
                    const float* s = v + 4 * i;  // x y z w
                    const Quatf q = fromUpAxis(axis, Quatf{s[3], s[0], s[1], s[2]});
                    to[4 * i] = q.x, to[4 * i + 1] = q.y, to[4 * i + 2] = q.z, to[4 * i + 3] = q.w;
                }
                return;
            }
            break;
        case ValueKind::Integer:
            if (out.type == "int64") {
                if (const std::int64_t* v = storedValues<std::int64_t>(array, allOn)) {
                    std::copy(v, v + count, out.integers.begin() + static_cast<std::ptrdiff_t>(n));
                    return;
                }
            }
            break;
        default:
            break;
    }
    switch (column) {
        case ValueKind::Float: {
            const vdbp::AttributeHandle<float> h(leaf.constAttributeArray(pos));
            for (auto idx = leaf.beginIndexOn(); idx; ++idx) out.values[n++] = h.get(*idx);
            return;
        }
        case ValueKind::Vec3: {
            const vdbp::AttributeHandle<openvdb::Vec3f> h(leaf.constAttributeArray(pos));
            for (auto idx = leaf.beginIndexOn(); idx; ++idx, ++n) {
                const openvdb::Vec3f s = h.get(*idx);
                const Vec3f v = turn ? fromUpAxis(axis, Vec3f{s.x(), s.y(), s.z()}) : Vec3f{s.x(), s.y(), s.z()};
                out.values[3 * n] = v.x, out.values[3 * n + 1] = v.y, out.values[3 * n + 2] = v.z;
            }
            return;
        }
        case ValueKind::Quat: {
            const vdbp::AttributeHandle<openvdb::math::Quat<float>> h(leaf.constAttributeArray(pos));
            for (auto idx = leaf.beginIndexOn(); idx; ++idx, ++n) {
                const openvdb::math::Quat<float> s = h.get(*idx);
                const Quatf q = fromUpAxis(axis, Quatf{s.w(), s.x(), s.y(), s.z()});
                out.values[4 * n] = q.x, out.values[4 * n + 1] = q.y, out.values[4 * n + 2] = q.z;
                out.values[4 * n + 3] = q.w;
            }
            return;
        }
        case ValueKind::Double: {
            const vdbp::AttributeHandle<double> h(leaf.constAttributeArray(pos));
            for (auto idx = leaf.beginIndexOn(); idx; ++idx) out.doubles[n++] = h.get(*idx);
            return;
        }
        case ValueKind::Vec3d: {
            const vdbp::AttributeHandle<openvdb::Vec3d> h(leaf.constAttributeArray(pos));
            for (auto idx = leaf.beginIndexOn(); idx; ++idx, ++n) {
                const openvdb::Vec3d s = h.get(*idx);
                const Vec3d v = turn ? fromUpAxis(axis, Vec3d{s.x(), s.y(), s.z()}) : Vec3d{s.x(), s.y(), s.z()};
                out.doubles[3 * n] = v.x, out.doubles[3 * n + 1] = v.y, out.doubles[3 * n + 2] = v.z;
            }
            return;
        }
        case ValueKind::Integer: {
            const std::string& type = out.type;
            if (type == "bool") return readIntegers<bool>(leaf, pos, n, out);
            if (type == "int8") return readIntegers<std::int8_t>(leaf, pos, n, out);
            if (type == "int16") return readIntegers<std::int16_t>(leaf, pos, n, out);
            if (type == "int32") return readIntegers<std::int32_t>(leaf, pos, n, out);
            if (type == "uint8") return readIntegers<std::uint8_t>(leaf, pos, n, out);
            if (type == "uint16") return readIntegers<std::uint16_t>(leaf, pos, n, out);
            if (type == "uint32") return readIntegers<std::uint32_t>(leaf, pos, n, out);
            if (type == "uint64") return readIntegers<std::uint64_t>(leaf, pos, n, out);
            return readIntegers<std::int64_t>(leaf, pos, n, out);
        }
    }
}

// The typed entries writeFrame wrote (frameFileMetadata, vdb_file.h), the inverse of it.
FrameMetadata frameMetadataOf(const openvdb::MetaMap& meta)
{
    FrameMetadata m;
    auto integer = [&](const char* key) -> std::int64_t {
        if (auto v = meta.getMetadata<openvdb::Int64Metadata>(key)) return v->value();
        if (auto v = meta.getMetadata<openvdb::Int32Metadata>(key)) return v->value();
        return 0;
    };
    auto number = [&](const char* key) -> double {
        if (auto v = meta.getMetadata<openvdb::DoubleMetadata>(key)) return v->value();
        if (auto v = meta.getMetadata<openvdb::FloatMetadata>(key)) return v->value();
        return 0.0;
    };
    m.frame = integer("frame"), m.time = number("time"), m.fps = number("fps");
    m.seed = static_cast<std::uint64_t>(integer("seed"));
    for (auto it = meta.beginMeta(); it != meta.endMeta(); ++it) {
        // By type name, as OpenVDB compares types: safe across shared-library boundaries.
        if (it->second->typeName() != openvdb::StringMetadata::staticTypeName()) continue;
        const auto* text = static_cast<const openvdb::StringMetadata*>(it->second.get());
        if (it->first == "preset")
            m.preset = text->value();
        else if (it->first == "substeps")
            m.substeps = text->value();
        else if (it->first != "up_axis" && it->first != "windfx_version")
            m.extra.emplace_back(it->first, text->value());
    }
    return m;
}

UpAxis upAxisOf(const openvdb::MetaMap& meta, const std::filesystem::path& path, std::string& name)
{
    const openvdb::Metadata::ConstPtr value = meta["up_axis"];
    name = value ? value->str() : "z";
    if (name == "z") return UpAxis::Z;
    if (name == "y") return UpAxis::Y;
    throw InputError(path.string() + ": up_axis metadata \"" + name + "\" is neither \"z\" nor \"y\"");
}

void readPoints(const vdbp::PointDataGrid& grid, UpAxis axis, const std::vector<std::string>* only, FrameData& out)
{
    out.voxelSize = grid.voxelSize()[0];
    out.count = static_cast<std::size_t>(vdbp::pointCount(grid.tree()));
    out.x.resize(out.count), out.y.resize(out.count), out.z.resize(out.count);
    auto first = grid.tree().cbeginLeaf();
    if (!first) return;
    // Every leaf of a point grid shares one descriptor: the columns are laid out once.
    const vdbp::AttributeSet::Descriptor& d = first->attributeSet().descriptor();
    std::vector<std::pair<std::size_t, std::string>> byPosition;
    for (const auto& [name, pos] : d.map()) byPosition.emplace_back(pos, name);
    std::sort(byPosition.begin(), byPosition.end());
    struct Read {
        std::size_t pos;
        ValueKind column;
        std::size_t index;  // in out.attributes
    };
    std::vector<Read> reads;
    for (const auto& [pos, name] : byPosition) {
        const openvdb::NamePair& type = d.type(pos);
        const std::optional<ValueKind> column = columnOf(type.first);
        FrameAttribute a{name, type.first, type.second, column ? widthOf(*column) : 1, {}, {}, {}};
        // P's values are the columns x, y, z; the groups' storage is read as groups below.
        const bool values = name != "P" && type.second != "grp";
        const bool wanted = !only || std::find(only->begin(), only->end(), name) != only->end();
        if (values && !column) out.skipped.push_back(name);
        if (values && column && wanted) {
            const std::size_t n = out.count * static_cast<std::size_t>(a.width);
            if (*column == ValueKind::Double || *column == ValueKind::Vec3d)
                a.doubles.resize(n);
            else if (*column == ValueKind::Integer)
                a.integers.resize(n);
            else
                a.values.resize(n);
            reads.push_back({pos, *column, out.attributes.size()});
        }
        out.attributes.push_back(std::move(a));
    }
    for (const auto& [name, offset] : d.groupMap())
        out.groups.push_back({name, std::vector<std::uint8_t>(out.count, 0)});

    std::vector<vdbp::AttributeSet::Descriptor::GroupIndex> groupIndices;
    for (const FrameGroup& g : out.groups) groupIndices.push_back(first->attributeSet().groupIndex(g.name));
    const std::size_t P = d.find("P");
    if (P == vdbp::AttributeSet::INVALID_POS || d.type(P).first != "vec3s")
        throw InputError(out.path + ": the points grid has no vec3s attribute P");
    const openvdb::math::Transform& xform = grid.transform();
    // Each leaf's points go to their own range of the columns, so the leaves are read side by side.
    std::vector<const Leaf*> leaves;
    std::vector<std::size_t> firsts;
    std::vector<std::uint8_t> allOn;
    std::size_t n = 0;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        if (&leaf->attributeSet().descriptor() != &d && !(leaf->attributeSet().descriptor() == d))
            throw InputError(out.path + ": the points grid's leaves hold different attributes");
        leaves.push_back(&*leaf);
        firsts.push_back(n);
        const auto on = leaf->onPointCount();
        allOn.push_back(on == leaf->pointCount());
        n += static_cast<std::size_t>(on);
    }
    if (n != out.count) throw InputError(out.path + ": the points grid's leaves disagree on their point count");
    forEachChunk(leaves.size(), 16, [&](std::size_t begin, std::size_t end) {
        for (std::size_t l = begin; l < end; ++l) {
            const Leaf& leaf = *leaves[l];
            auto put = [&](std::size_t i, const openvdb::Coord& voxel, const openvdb::Vec3f& offset) {
                const openvdb::Vec3d written = xform.indexToWorld(voxel.asVec3d() + openvdb::Vec3d(offset));
                const Vec3d world = fromUpAxis(axis, Vec3d{written.x(), written.y(), written.z()});
                out.x[i] = static_cast<float>(world.x), out.y[i] = static_cast<float>(world.y);
                out.z[i] = static_cast<float>(world.z);
            };
            if (const openvdb::Vec3f* offsets = storedValues<openvdb::Vec3f>(leaf.constAttributeArray(P), allOn[l])) {
                // Voxel by voxel: each voxel's points are the index range its value ends.
                std::size_t begin = 0;
                for (openvdb::Index v = 0; v < Leaf::SIZE; ++v) {
                    const std::size_t end = leaf.getValue(v);
                    if (end == begin) continue;
                    const openvdb::Coord voxel = leaf.offsetToGlobalCoord(v);
                    for (std::size_t j = begin; j < end; ++j) put(firsts[l] + j, voxel, offsets[j]);
                    begin = end;
                }
            } else {
                const vdbp::AttributeHandle<openvdb::Vec3f> position(leaf.constAttributeArray(P));
                std::size_t i = firsts[l];
                for (auto idx = leaf.beginIndexOn(); idx; ++idx, ++i) put(i, idx.getCoord(), position.get(*idx));
            }
            for (const Read& r : reads)
                readLeafAttribute(leaf, allOn[l], r.pos, r.column, axis, firsts[l], out.attributes[r.index]);
            for (std::size_t k = 0; k < out.groups.size(); ++k) {
                FrameGroup& g = out.groups[k];
                const auto [groupPos, bit] = groupIndices[k];
                // A group array's bytes are each point's group bits (GroupCodec stores them as is).
                const vdbp::AttributeArray& array = leaf.constAttributeArray(groupPos);
                if (array.codecType() == vdbp::GroupCodec::name() && array.stride() == 1 &&
                    array.valueTypeSize() == 1 && allOn[l]) {
                    // Every point's bits, or one byte for all (a group every point of the leaf is in).
                    const auto* bits = reinterpret_cast<const std::uint8_t*>(array.constDataAsByteArray());
                    std::uint8_t* to = g.members.data() + firsts[l];
                    const std::size_t e = leaf.pointCount();
                    if (array.isUniform())
                        std::fill(to, to + e, std::uint8_t((bits[0] >> bit) & 1));
                    else
                        for (std::size_t i = 0; i < e; ++i) to[i] = (bits[i] >> bit) & 1;
                    continue;
                }
                const vdbp::GroupHandle handle = leaf.groupHandle(g.name);
                std::size_t i = firsts[l];
                for (auto idx = leaf.beginIndexOn(); idx; ++idx, ++i) g.members[i] = handle.get(*idx) ? 1 : 0;
            }
        }
    });
}

}  // namespace

namespace {

FrameData readFrameFile(const std::filesystem::path& path, const std::vector<std::string>* only, bool throughOpenVdb)
{
    initializeOpenVdb();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": no such file");
    FrameData frame;
    frame.path = path.string();
    const CheckedVdbFile checked(path, {"points"}, "points");
    try {
        openvdb::io::File file(path.string());
        file.open(/*delayLoad=*/false);
        const openvdb::MetaMap::Ptr meta = file.getMetadata();
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it)
            frame.metadata.push_back({it->first, it->second->typeName(), it->second->str()});
        const UpAxis axis = upAxisOf(*meta, path, frame.fileUpAxis);
        frame.frame = frameMetadataOf(*meta);
        if (!file.hasGrid("points")) {
            file.close();
            throw InputError(path.string() + ": no grid named \"points\" (not a windfx point cache frame)");
        }
        const PointGridLayout* layout = checked.pointGridLayout();
        if (!throughOpenVdb && layout && canDecodeFromLayout(*layout, only)) {
            file.close();
            decodeFromLayout(checked, *layout, axis, only, frame);
            return frame;
        }
        const openvdb::GridBase::Ptr base = file.readGrid("points");
        file.close();
        const auto grid = openvdb::gridPtrCast<vdbp::PointDataGrid>(base);
        if (!grid) throw InputError(path.string() + ": the grid \"points\" is not a PointDataGrid");
        readPoints(*grid, axis, only, frame);
    } catch (const openvdb::Exception& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    } catch (const std::ios_base::failure& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    }
    return frame;
}

}  // namespace

int valuesPerPoint(const std::string& type)
{
    const std::optional<ValueKind> column = columnOf(type);
    return column ? widthOf(*column) : 0;
}

FrameData readFrame(const std::filesystem::path& path, const std::vector<std::string>* only)
{
    return readFrameFile(path, only, /*throughOpenVdb=*/false);
}

FrameData readFrameThroughOpenVdb(const std::filesystem::path& path, const std::vector<std::string>* only)
{
    return readFrameFile(path, only, /*throughOpenVdb=*/true);
}

}  // namespace windfx
