#include "engine/cache/frame_layout_reader.h"

#include <blosc.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/AttributeArray.h>
#include <openvdb/points/AttributeGroup.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <type_traits>

#include "core/errors.h"
#include "core/parallel.h"

namespace windfx {

namespace {

namespace vdbp = openvdb::points;
using Layout = PointGridLayout;

// Where an attribute's values go: the columns of frame_reader.h.
enum class ValueKind { Float, Vec3, Quat, Int64, Group, None };

ValueKind columnOf(const Layout::Attribute& a)
{
    const std::string& c = a.codec;
    if (a.type == "float" && (c == "null" || c == "trnc" || c == "ufxpt8" || c == "ufxpt16")) return ValueKind::Float;
    if (a.type == "vec3s" &&
        (c == "null" || c == "trnc" || c == "fxpt8" || c == "fxpt16" || c == "ufxpt8" || c == "ufxpt16" || c == "uvec"))
        return ValueKind::Vec3;
    if (a.type == "quats" && c == "null") return ValueKind::Quat;
    if (a.type == "int64" && c == "null") return ValueKind::Int64;
    if (a.type == "uint8" && c == "grp") return ValueKind::Group;
    return ValueKind::None;
}

bool wanted(const std::vector<std::string>* only, const std::string& name)
{
    return !only || std::find(only->begin(), only->end(), name) != only->end();
}

// Calls f(codec) with a value of the OpenVDB codec type the name stands for (vec3s and float).
template <class F>
void withCodec(const std::string& name, F&& f)
{
    if (name == "null") return f(vdbp::NullCodec{});
    if (name == "trnc") return f(vdbp::TruncateCodec{});
    if (name == "fxpt8") return f(vdbp::FixedPointCodec<true, vdbp::PositionRange>{});
    if (name == "fxpt16") return f(vdbp::FixedPointCodec<false, vdbp::PositionRange>{});
    if (name == "ufxpt8") return f(vdbp::FixedPointCodec<true, vdbp::UnitRange>{});
    if (name == "ufxpt16") return f(vdbp::FixedPointCodec<false, vdbp::UnitRange>{});
    if (name == "uvec") return f(vdbp::UnitVecCodec{});
    throw std::logic_error("frame_layout_reader: no codec " + name);  // canDecodeFromLayout checked
}

// The stored value k of an array, decoded as OpenVDB's handle decodes it; one value for all points
// of a uniform array.
template <class Value, class Codec>
Value decoded(const unsigned char* data, bool uniform, std::size_t k)
{
    using Storage = typename Codec::template Storage<Value>::Type;
    Storage stored;
    std::memcpy(&stored, data + (uniform ? 0 : k * sizeof(Storage)), sizeof stored);
    Value value;
    Codec::decode(stored, value);
    return value;
}

// One leaf's array, `n` points, into the columns from point `first` on.
struct LeafArray {
    const unsigned char* data;
    bool uniform;
    std::size_t leaf, first, n;
};

template <class Codec>
void decodeFloats(const LeafArray& a, FrameAttribute& out)
{
    float* to = out.values.data() + a.first;
    if constexpr (std::is_same_v<Codec, vdbp::NullCodec>) {
        if (!a.uniform) {
            std::memcpy(to, a.data, a.n * sizeof(float));
            return;
        }
    }
    for (std::size_t k = 0; k < a.n; ++k) to[k] = decoded<float, Codec>(a.data, a.uniform, k);
}

template <class Codec>
void decodeVectors(const LeafArray& a, UpAxis axis, FrameAttribute& out)
{
    // Directions turn back from the file's up axis; a colour is not a direction.
    const bool turn = out.name != "Cd" && axis != UpAxis::Z;
    float* to = out.values.data() + 3 * a.first;
    if constexpr (std::is_same_v<Codec, vdbp::NullCodec>) {
        if (!a.uniform && !turn) {
            std::memcpy(to, a.data, a.n * 3 * sizeof(float));
            return;
        }
    }
    for (std::size_t k = 0; k < a.n; ++k) {
        const openvdb::Vec3f s = decoded<openvdb::Vec3f, Codec>(a.data, a.uniform, k);
        const Vec3f v = turn ? fromUpAxis(axis, Vec3f{s.x(), s.y(), s.z()}) : Vec3f{s.x(), s.y(), s.z()};
        to[3 * k] = v.x, to[3 * k + 1] = v.y, to[3 * k + 2] = v.z;
    }
}

void decodeQuats(const LeafArray& a, UpAxis axis, FrameAttribute& out)
{
    float* to = out.values.data() + 4 * a.first;
    for (std::size_t k = 0; k < a.n; ++k) {
        float s[4];  // x y z w
        std::memcpy(s, a.data + (a.uniform ? 0 : 16 * k), sizeof s);
        const Quatf q = fromUpAxis(axis, Quatf{s[3], s[0], s[1], s[2]});
        to[4 * k] = q.x, to[4 * k + 1] = q.y, to[4 * k + 2] = q.z, to[4 * k + 3] = q.w;
    }
}

void decodeIntegers(const LeafArray& a, FrameAttribute& out)
{
    std::int64_t* to = out.integers.data() + a.first;
    if (!a.uniform) {
        std::memcpy(to, a.data, a.n * sizeof(std::int64_t));
        return;
    }
    std::int64_t value;
    std::memcpy(&value, a.data, sizeof value);
    std::fill(to, to + a.n, value);
}

// P: each point's offset in its voxel (index space) and the voxel, through the transform's scale, in
// double as Transform::indexToWorld, then turned back to z up.
template <class Codec>
void decodePositions(const LeafArray& a, const Layout& layout, UpAxis axis, FrameData& out)
{
    const std::array<std::int32_t, 3>& origin = layout.leafOrigins[a.leaf];
    const std::uint32_t* ends = layout.voxelEnds.data() + a.leaf * 512;
    const std::array<double, 3>& scale = layout.scale;
    std::size_t begin = 0;
    for (std::uint32_t v = 0; v < 512; ++v) {
        const std::size_t end = ends[v];
        if (end == begin) continue;
        const double voxel[3] = {double(origin[0] + std::int32_t(v >> 6)),
                                 double(origin[1] + std::int32_t((v >> 3) & 7)),
                                 double(origin[2] + std::int32_t(v & 7))};
        for (std::size_t j = begin; j < end; ++j) {
            const openvdb::Vec3f offset = decoded<openvdb::Vec3f, Codec>(a.data, a.uniform, j);
            const Vec3d written{(voxel[0] + double(offset.x())) * scale[0], (voxel[1] + double(offset.y())) * scale[1],
                                (voxel[2] + double(offset.z())) * scale[2]};
            const Vec3d world = fromUpAxis(axis, written);
            const std::size_t i = a.first + j;
            out.x[i] = static_cast<float>(world.x), out.y[i] = static_cast<float>(world.y);
            out.z[i] = static_cast<float>(world.z);
        }
        begin = end;
    }
}

}  // namespace

bool canDecodeFromLayout(const PointGridLayout& layout, const std::vector<std::string>* only)
{
    if (!layout.complete) return false;
    bool hasP = false;
    for (const Layout::Attribute& a : layout.attributes) {
        const ValueKind column = columnOf(a);
        if (a.name == "P") {
            hasP = true;
            if (a.type != "vec3s" || (a.codec != "null" && a.codec != "fxpt8" && a.codec != "fxpt16")) return false;
        } else if (a.codec == "grp") {
            if (column != ValueKind::Group) return false;
        } else if (valuesPerPoint(a.type) > 0 && wanted(only, a.name) && column == ValueKind::None) {
            return false;
        }
    }
    return hasP;
}

void decodeFromLayout(const CheckedVdbFile& file, const PointGridLayout& layout, UpAxis axis,
                      const std::vector<std::string>* only, FrameData& out)
{
    const std::size_t leaves = layout.leafOrigins.size();
    std::vector<std::size_t> firsts(leaves + 1, 0);
    for (std::size_t l = 0; l < leaves; ++l) firsts[l + 1] = firsts[l] + layout.pointCount(l);
    out.voxelSize = std::abs(layout.scale[0]);
    out.count = firsts[leaves];
    out.x.resize(out.count), out.y.resize(out.count), out.z.resize(out.count);

    // The attributes in the descriptor's order, as readFrame lists them; the columns to fill.
    std::vector<std::ptrdiff_t> columnOfPosition(layout.attributes.size(), -1);  // in out.attributes
    std::size_t position = layout.attributes.size();
    for (std::size_t pos = 0; pos < layout.attributes.size(); ++pos) {
        const Layout::Attribute& a = layout.attributes[pos];
        const ValueKind column = columnOf(a);
        const int width = column == ValueKind::Vec3 ? 3 : column == ValueKind::Quat ? 4 : 1;
        FrameAttribute attribute{a.name, a.type, a.codec, width, {}, {}, {}};
        const bool values = a.name != "P" && a.codec != "grp";
        if (a.name == "P") position = pos;
        if (values && valuesPerPoint(a.type) == 0) out.skipped.push_back(a.name);
        if (values && column != ValueKind::None && wanted(only, a.name)) {
            if (column == ValueKind::Int64)
                attribute.integers.resize(out.count);
            else
                attribute.values.resize(out.count * static_cast<std::size_t>(width));
            columnOfPosition[pos] = static_cast<std::ptrdiff_t>(out.attributes.size());
        }
        out.attributes.push_back(std::move(attribute));
    }
    if (position == layout.attributes.size()) throw std::logic_error("decodeFromLayout: no P");  // canDecode checked

    // Groups by name, as OpenVDB's descriptor maps them; offset o is bit o % 8 of the (o / 8)th group
    // array in position order (AttributeSet::Descriptor::groupIndex).
    std::vector<std::size_t> groupArrays;
    for (std::size_t pos = 0; pos < layout.attributes.size(); ++pos)
        if (columnOf(layout.attributes[pos]) == ValueKind::Group) groupArrays.push_back(pos);
    std::map<std::string, std::uint64_t> groupOffsets(layout.groups.begin(), layout.groups.end());
    struct GroupBit {
        std::size_t group, array;
        unsigned bit;
    };
    std::vector<GroupBit> groupBits;
    for (const auto& [name, offset] : groupOffsets) {
        groupBits.push_back({out.groups.size(), groupArrays.at(offset / 8), unsigned(offset % 8)});
        out.groups.push_back({name, std::vector<std::uint8_t>(out.count, 0)});
    }

    // Every page of every attribute read is a task of its own.
    struct Task {
        std::size_t pos, page;
    };
    std::vector<Task> tasks;
    for (std::size_t pos = 0; pos < layout.attributes.size(); ++pos) {
        const bool group =
            std::any_of(groupBits.begin(), groupBits.end(), [&](const GroupBit& g) { return g.array == pos; });
        if (pos != position && columnOfPosition[pos] < 0 && !group) continue;
        for (std::size_t p = 0; p < layout.pages[pos].size(); ++p) tasks.push_back({pos, p});
    }
    forEachIndex(0, tasks.size(), [&](std::size_t t) {
        const auto [pos, p] = tasks[t];
        const Layout::Attribute& attribute = layout.attributes[pos];
        const Layout::Page& page = layout.pages[pos][p];
        const unsigned char* data = file.data() + page.at;
        thread_local std::vector<unsigned char> scratch;
        if (page.compressed) {
            // The check read the chunk's header: its size is the page's, or 128 for a small one
            // OpenVDB padded.
            std::int32_t bytes;
            std::memcpy(&bytes, data + 4, sizeof bytes);
            scratch.resize(std::max<std::size_t>(scratch.size(), std::size_t(bytes)));
            if (blosc_decompress_ctx(data, scratch.data(), scratch.size(), 1) != bytes)
                throw InputError(out.path + ": not a readable VDB file: a damaged page of attribute \"" +
                                 attribute.name + "\"");
            data = scratch.data();
        }
        std::size_t at = 0;
        for (std::size_t l = page.firstLeaf; l < page.endLeaf; ++l) {
            const LeafArray a{data + at, layout.uniform[pos][l] != 0, l, firsts[l], firsts[l + 1] - firsts[l]};
            at += layout.arrayBytes[pos][l];
            if (pos == position) {
                withCodec(attribute.codec, [&](auto codec) { decodePositions<decltype(codec)>(a, layout, axis, out); });
                continue;
            }
            if (columnOfPosition[pos] >= 0) {
                FrameAttribute& column = out.attributes[std::size_t(columnOfPosition[pos])];
                switch (columnOf(attribute)) {
                    case ValueKind::Float:
                        withCodec(attribute.codec, [&](auto codec) {
                            using Codec = decltype(codec);
                            if constexpr (std::is_same_v<Codec, vdbp::UnitVecCodec>)
                                throw std::logic_error("decodeFromLayout: a float as a unit vector");
                            else
                                decodeFloats<Codec>(a, column);
                        });
                        break;
                    case ValueKind::Vec3:
                        withCodec(attribute.codec,
                                  [&](auto codec) { decodeVectors<decltype(codec)>(a, axis, column); });
                        break;
                    case ValueKind::Quat:
                        decodeQuats(a, axis, column);
                        break;
                    case ValueKind::Int64:
                        decodeIntegers(a, column);
                        break;
                    default:
                        break;
                }
            }
            for (const GroupBit& g : groupBits) {
                if (g.array != pos) continue;
                std::uint8_t* to = out.groups[g.group].members.data() + a.first;
                for (std::size_t k = 0; k < a.n; ++k) to[k] = (a.data[a.uniform ? 0 : k] >> g.bit) & 1;
            }
        }
    });
}

}  // namespace windfx
