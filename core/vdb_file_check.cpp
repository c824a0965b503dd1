#include "core/vdb_file_check.h"

#include <blosc.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <string_view>

#include "core/errors.h"

// The layout walked here is OpenVDB 10.0's reader, field by field: io/Archive.cc (header, grid
// descriptors, grid blocks), MetaMap.cc, math/Transform.cc and Maps.h, tree/RootNode.h,
// InternalNode.h, LeafNode.h, io/Compression.h (readCompressedValues), points/PointDataGrid.h (the
// multi-pass buffers), points/AttributeSet.cc (descriptors), points/AttributeArray.h (array
// metadata and buffers) and points/StreamCompression.cc (paged streams), at tag v10.0.1.

namespace windfx {

namespace {

struct Problem {
    std::string why;
};

[[noreturn]] void fail(const std::string& why) { throw Problem{why}; }

// `why` says what failed, built only when it fails: a walk makes thousands of checks per file.
template <class Why>
void need(bool ok, const Why& why)
{
    if (!ok) fail(why());
}

// A name read from the file, fit to print: a damaged one may hold any bytes.
std::string printable(std::string_view text)
{
    std::string out;
    for (unsigned char c : text.substr(0, 80)) {
        if (c >= 0x20 && c < 0x7f) {
            out += static_cast<char>(c);
        } else {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", c);
            out += hex;
        }
    }
    return text.size() > 80 ? out + "..." : out;
}

constexpr std::int64_t kVdbMagic = 0x56444220;  // " BDV"
constexpr std::uint32_t kOldestVersion = 222, kNewestVersion = 224;
constexpr std::uint32_t kZip = 0x1, kActiveMask = 0x2, kBlosc = 0x4;
constexpr std::int64_t kPageSize = 1 << 20;  // points/StreamCompression.h PageSize

// What a read is of, for the message when it fails: a name, or a function that builds one (only
// then).
std::string describe(std::string_view what) { return std::string(what); }
template <std::invocable What>
std::string describe(const What& what)
{
    return std::string(what());
}

// The bytes of [begin, end) of the mapped file, read in order; every read is checked.
class Bytes {
public:
    Bytes(const unsigned char* data, std::uint64_t begin, std::uint64_t end) : mData(data), mPos(begin), mEnd(end) {}
    std::uint64_t left() const { return mEnd - mPos; }
    std::uint64_t position() const { return mPos; }
    template <class What>
    const unsigned char* take(std::uint64_t n, const What& what)
    {
        if (n > left())
            fail("truncated: " + describe(what) + " needs " + std::to_string(n) + " bytes at byte " +
                 std::to_string(mPos) + ", " + std::to_string(left()) + " left");
        const unsigned char* p = mData + mPos;
        mPos += n;
        return p;
    }
    template <class T, class What>
    T value(const What& what)
    {
        T v;
        std::memcpy(&v, take(sizeof v, what), sizeof v);
        return v;
    }
    template <class What>
    std::string_view string(const What& what)
    {
        const auto n = value<std::uint32_t>(what);
        return {reinterpret_cast<const char*>(take(n, what)), n};
    }

private:
    const unsigned char* mData;
    std::uint64_t mPos, mEnd;
};

// ---- blosc chunks (c-blosc 1.x: a 16-byte header; decompression is bounded by the header's own
// cbytes, so it is safe once cbytes is the chunk's real length) -------------------------------

struct BloscHeader {
    std::int32_t nbytes, blocksize, cbytes;
};

template <class What>
BloscHeader bloscHeader(const unsigned char* chunk, std::uint64_t length, const What& what)
{
    need(length >= 16, [&] { return describe(what) + ": a blosc chunk of " + std::to_string(length) + " bytes"; });
    BloscHeader h;
    std::memcpy(&h.nbytes, chunk + 4, 4);
    std::memcpy(&h.blocksize, chunk + 8, 4);
    std::memcpy(&h.cbytes, chunk + 12, 4);
    need(chunk[0] == 2, [&] { return describe(what) + ": blosc format " + std::to_string(chunk[0]); });
    need((chunk[2] & 0x08) == 0 && chunk[3] >= 1, [&] { return describe(what) + ": a damaged blosc header"; });
    need(h.cbytes >= 16 && std::uint64_t(h.cbytes) == length, [&] {
        return describe(what) + ": a blosc chunk that says it is " + std::to_string(h.cbytes) + " bytes, in " +
               std::to_string(length);
    });
    need(h.nbytes >= 0 && (h.nbytes == 0 || h.blocksize >= 1),
         [&] { return describe(what) + ": a damaged blosc header"; });
    if (chunk[2] & 0x02) need(h.cbytes == h.nbytes + 16, [&] { return describe(what) + ": a damaged blosc header"; });
    // LZ4, which OpenVDB compresses with, expands at most about 255-fold.
    need(std::int64_t(h.nbytes) <= 256 * std::int64_t(h.cbytes) + 256, [&] {
        return describe(what) + ": a blosc chunk claims " + std::to_string(h.nbytes) + " bytes from " +
               std::to_string(h.cbytes);
    });
    return h;
}

// A chunk that must hold `expected` bytes; OpenVDB pads inputs of 49-127 bytes to 128.
template <class What>
void checkBlosc(const unsigned char* chunk, std::uint64_t length, std::uint64_t expected, bool padded, const What& what)
{
    const BloscHeader h = bloscHeader(chunk, length, what);
    const bool ok = std::uint64_t(h.nbytes) == expected || (padded && expected <= 128 && h.nbytes == 128);
    need(ok, [&] {
        return describe(what) + ": a blosc chunk of " + std::to_string(h.nbytes) + " bytes where " +
               std::to_string(expected) + " belong";
    });
}

// ---- metadata ----------------------------------------------------------------------------------

std::uint32_t typedMetadataSize(std::string_view type)
{
    static const std::map<std::string_view, std::uint32_t> sizes = {
        {"bool", 1},    {"float", 4},   {"double", 8},  {"int32", 4},       {"int64", 8},
        {"vec2i", 8},   {"vec2s", 8},   {"vec2d", 16},  {"vec3i", 12},      {"vec3s", 12},
        {"vec3d", 24},  {"vec4i", 16},  {"vec4s", 16},  {"vec4d", 32},      {"mat4s", 64},
        {"mat4d", 128}, {"ptidx32", 4}, {"ptidx64", 8}, {"ptdataidx32", 4}, {"ptdataidx64", 8}};
    const auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

// A delayed-load table (io/DelayedLoadMetadata.cc): its arrays must fit the bytes it claims.
void checkDelayedLoad(Bytes& in, std::uint32_t bytes, const std::string& what)
{
    if (bytes == 0) return;
    Bytes body(in.take(bytes, what), 0, bytes);  // the entry's own bytes
    const auto count = body.value<std::uint32_t>(what);
    const auto maskBytes = body.value<std::uint32_t>(what);
    if (maskBytes > 0) {
        const unsigned char* chunk = body.take(maskBytes, what);
        checkBlosc(chunk, maskBytes, count, true, describe(what) + " (mask)");
    } else {
        body.take(count, what);
    }
    const auto sizeBytes = body.value<std::uint32_t>(what);
    if (sizeBytes == 0xFFFFFFFFu) {
        // no compressed sizes: written for archives compressed with neither blosc nor zip
    } else if (sizeBytes > 0) {
        const unsigned char* chunk = body.take(sizeBytes, what);
        checkBlosc(chunk, sizeBytes, std::uint64_t(count) * 8, true, describe(what) + " (sizes)");
    } else {
        need(count <= body.left() / 8, [&] { return describe(what) + ": truncated"; });
        body.take(std::uint64_t(count) * 8, what);
    }
    need(body.left() == 0,
         [&] { return describe(what) + ": " + std::to_string(body.left()) + " bytes more than its tables"; });
}

struct GridMetadata {
    bool halfFloat = false;  // is_saved_as_half_float
};

GridMetadata checkMetaMap(Bytes& in, const std::string& what)
{
    GridMetadata found;
    const auto count = in.value<std::uint32_t>([&] { return describe(what) + " count"; });
    need(count <= in.left() / 12, [&] {
        return describe(what) + ": " + std::to_string(count) + " entries in " + std::to_string(in.left()) + " bytes";
    });
    std::set<std::string_view> names;
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::string_view name = in.string([&] { return describe(what) + " name"; });
        const std::string_view type = in.string([&] { return describe(what) + " type"; });
        const auto bytes = in.value<std::uint32_t>([&] { return describe(what) + " size"; });
        need(!name.empty() && names.insert(name).second,
             [&] { return describe(what) + ": an empty or repeated name"; });
        const std::string entry = describe(what) + " \"" + printable(name) + "\"";
        need(bytes <= in.left(), [&] { return "truncated: " + entry + " of " + std::to_string(bytes) + " bytes"; });
        if (const std::uint32_t size = typedMetadataSize(type)) {
            need(bytes == size,
                 [&] { return entry + ": " + std::to_string(bytes) + " bytes for a " + printable(type); });
            const unsigned char* value = in.take(bytes, entry);
            if (type == "bool") need(value[0] <= 1, [&] { return entry + ": a bool of " + std::to_string(value[0]); });
            if (name == "is_saved_as_half_float" && type == "bool") found.halfFloat = value[0] == 1;
        } else if (type == "__delayedload") {
            checkDelayedLoad(in, bytes, entry);
        } else {
            in.take(bytes, entry);  // strings and types OpenVDB keeps as raw bytes
        }
    }
    return found;
}

// The scale of a ScaleMap or UniformScaleMap (its first three doubles, math/Maps.h ScaleMap::read),
// the only maps a reader without OpenVDB decodes; nullopt for the others.
std::optional<std::array<double, 3>> checkTransform(Bytes& in, const std::string& what)
{
    static const std::map<std::string_view, std::uint64_t> bodies = {{"AffineMap", 128},
                                                                     {"UnitaryMap", 128},
                                                                     {"ScaleMap", 120},
                                                                     {"UniformScaleMap", 120},
                                                                     {"TranslationMap", 24},
                                                                     {"ScaleTranslateMap", 144},
                                                                     {"UniformScaleTranslateMap", 144}};
    const std::string_view map = in.string(what);
    if (map == "NonlinearFrustumMap") {
        in.take(64, what);  // bounding box, taper, depth
        need(in.string(what) == "AffineMap",
             [&] { return describe(what) + ": a frustum whose second map is not affine"; });
        in.take(128, what);
        return std::nullopt;
    }
    const auto it = bodies.find(map);
    need(it != bodies.end(), [&] { return describe(what) + ": an unknown map \"" + printable(map) + "\""; });
    const unsigned char* values = in.take(it->second, what);
    if (map != "ScaleMap" && map != "UniformScaleMap") return std::nullopt;
    std::array<double, 3> scale;
    std::memcpy(scale.data(), values, sizeof scale);
    return scale;
}

// ---- trees ---------------------------------------------------------------------------------------

// The value type of a grid's tree: its size, and whether it is stored as half floats when asked.
struct ValueType {
    std::uint32_t size = 0, halfSize = 0;  // halfSize 0: never half
    bool points = false;
};

std::optional<ValueType> valueTypeOf(std::string_view tree)
{
    static const std::map<std::string_view, ValueType> types = {
        {"Tree_float_5_4_3", {4, 2, false}},  {"Tree_double_5_4_3", {8, 2, false}},
        {"Tree_int32_5_4_3", {4, 0, false}},  {"Tree_int64_5_4_3", {8, 0, false}},
        {"Tree_vec3i_5_4_3", {12, 0, false}}, {"Tree_vec3s_5_4_3", {12, 6, false}},
        {"Tree_vec3d_5_4_3", {24, 6, false}}, {"Tree_ptdataidx32_5_4_3", {4, 0, true}}};
    const auto it = types.find(tree);
    if (it == types.end()) return std::nullopt;
    return it->second;
}

using LeafMask = std::array<std::uint64_t, 8>;

std::uint64_t popcount(const unsigned char* mask, std::uint64_t bytes)
{
    std::uint64_t n = 0;
    for (std::uint64_t i = 0; i < bytes; ++i) n += static_cast<std::uint64_t>(std::popcount(mask[i]));
    return n;
}

class GridWalk {
public:
    /// `layout`, for a point grid, receives where its values are.
    GridWalk(const std::string& name, ValueType type, std::uint32_t compression, bool half,
             PointGridLayout* layout = nullptr)
        : mName("grid \"" + printable(name) + "\""),
          mType(type),
          mCompression(compression),
          mHalf(half && type.halfSize > 0),
          mLayout(type.points ? layout : nullptr)
    {
    }

    void topology(Bytes& in)
    {
        need(in.value<std::int32_t>(mName + " buffer count") == 1,
             [&] { return mName + ": a buffer count other than 1"; });
        const unsigned char* background = in.take(mType.size, [&] { return mName + " background"; });
        if (mType.points) {
            // A point tree's leaves assert a zero background.
            for (std::uint32_t i = 0; i < mType.size; ++i)
                need(background[i] == 0, [&] { return mName + ": a point grid whose background is not 0"; });
        }
        const auto tiles = in.value<std::uint32_t>([&] { return mName + " tile count"; });
        const auto children = in.value<std::uint32_t>([&] { return mName + " child count"; });
        need(tiles <= in.left() / (13 + mType.size),
             [&] { return mName + ": " + std::to_string(tiles) + " root tiles"; });
        need(children <= in.left() / 8205, [&] { return mName + ": " + std::to_string(children) + " root children"; });
        std::set<std::array<std::int32_t, 3>> origins;
        auto origin = [&](const std::optional<std::array<std::int32_t, 3>>& previous, const char* what) {
            std::array<std::int32_t, 3> o;
            std::memcpy(o.data(), in.take(12, [&] { return mName + " root origin"; }), 12);
            for (std::int32_t c : o)
                need(c % 4096 == 0,
                     [&] { return mName + ": a root " + describe(what) + " off the 4096-voxel lattice"; });
            need(!previous || *previous < o, [&] { return mName + ": root " + describe(what) + "s out of order"; });
            need(origins.insert(o).second, [&] { return mName + ": two root entries at one origin"; });
            return o;
        };
        std::optional<std::array<std::int32_t, 3>> previous;
        for (std::uint32_t t = 0; t < tiles; ++t) {
            previous = origin(previous, "tile");
            in.take(mType.size, [&] { return mName + " root tile"; });
            need(in.value<std::uint8_t>(mName + " root tile") <= 1,
                 [&] { return mName + ": a root tile neither on nor off"; });
        }
        previous.reset();
        for (std::uint32_t c = 0; c < children; ++c) {
            previous = origin(previous, "child");
            internal(in, 5, *previous);
        }
    }

    void valueBuffers(Bytes& in)
    {
        for (std::size_t l = 0; l < mLeaves.size(); ++l) {
            const auto what = [&] { return mName + " leaf " + std::to_string(l); };
            checkMaskCopy(in, l, what);
            compressedValues(in, 512, reinterpret_cast<const unsigned char*>(mLeaves[l].data()), 64, what);
        }
    }

    void pointBuffers(Bytes& in);

private:
    struct Array {
        std::uint64_t bytes = 0;  // payload
        std::uint64_t expected = 0;
        std::uint32_t size = 0;
        bool uniform = false, paged = false, strided = false;
    };
    struct Page {
        std::int32_t compressed = 0;
        std::int64_t uncompressed = 0;
    };

    // A node of 2^(3 log2Dim) children at `origin`: child i at origin + (i's x, y, z) × its size.
    void internal(Bytes& in, int log2Dim, const std::array<std::int32_t, 3>& origin)
    {
        const std::uint64_t values = std::uint64_t(1) << (3 * log2Dim), maskBytes = values / 8;
        const std::string what = mName + (log2Dim == 5 ? " upper node" : " lower node");
        const unsigned char* childMask = in.take(maskBytes, what);
        const unsigned char* valueMask = in.take(maskBytes, what);
        for (std::uint64_t i = 0; i < maskBytes; ++i)
            need((childMask[i] & valueMask[i]) == 0, [&] { return describe(what) + ": a child that is also a value"; });
        compressedValues(in, values, valueMask, maskBytes, what);
        for (std::uint64_t i = 0; i < values; ++i) {
            if (!(childMask[i >> 3] & (1u << (i & 7)))) continue;
            const std::int32_t dim = 1 << log2Dim, childLog2 = log2Dim == 5 ? 7 : 3;
            const auto index = static_cast<std::int32_t>(i);
            const std::array<std::int32_t, 3> child{origin[0] + (((index >> (2 * log2Dim)) & (dim - 1)) << childLog2),
                                                    origin[1] + (((index >> log2Dim) & (dim - 1)) << childLog2),
                                                    origin[2] + ((index & (dim - 1)) << childLog2)};
            if (log2Dim == 5) {
                internal(in, 4, child);
            } else {
                if (mLayout) mLayout->leafOrigins.push_back(child);
                LeafMask mask;
                std::memcpy(mask.data(), in.take(64, [&] { return mName + " leaf mask"; }), 64);
                mLeaves.push_back(mask);
            }
        }
    }

    // io::readCompressedValues: a metadata byte, inactive values, a selection mask, then the values
    // of every voxel (or of the active ones, with ACTIVE_MASK) as one blosc, zip or raw chunk.
    template <class What>
    void compressedValues(Bytes& in, std::uint64_t count, const unsigned char* valueMask, std::uint64_t maskBytes,
                          const What& what)
    {
        const auto metadata = in.value<std::int8_t>([&] { return describe(what) + " values"; });
        need(metadata >= 0 && metadata <= 6,
             [&] { return describe(what) + ": value metadata " + std::to_string(metadata); });
        need((mCompression & kActiveMask) || metadata == 6,
             [&] { return describe(what) + ": value metadata " + std::to_string(metadata); });
        if (metadata == 2 || metadata == 4 || metadata == 5)
            in.take(mType.size, [&] { return describe(what) + " inactive value"; });
        if (metadata == 5) in.take(mType.size, [&] { return describe(what) + " inactive value"; });
        if (metadata >= 3 && metadata <= 5) in.take(maskBytes, [&] { return describe(what) + " selection mask"; });
        const std::uint64_t n = (mCompression & kActiveMask) && metadata != 6 ? popcount(valueMask, maskBytes) : count;
        const std::uint64_t element = mHalf ? mType.halfSize : mType.size;
        if (mHalf && n == 0) return;  // half values of none are not written at all
        const std::uint64_t bytes = n * element;
        if (mCompression & (kBlosc | kZip)) {
            const auto stored = in.value<std::int64_t>([&] { return describe(what) + " values"; });
            if (stored <= 0) {
                need(stored != INT64_MIN && std::uint64_t(-stored) == bytes, [&] {
                    return describe(what) + ": " + std::to_string(-stored) + " raw bytes of values where " +
                           std::to_string(bytes) + " belong";
                });
                in.take(bytes, [&] { return describe(what) + " values"; });
            } else {
                const unsigned char* chunk = in.take(std::uint64_t(stored), [&] { return describe(what) + " values"; });
                if (mCompression & kBlosc) checkBlosc(chunk, std::uint64_t(stored), bytes, false, what);
                // zlib's output is bounded by the expected size and checked by OpenVDB itself.
            }
        } else {
            in.take(bytes, [&] { return describe(what) + " values"; });
        }
    }

    template <class What>
    void checkMaskCopy(Bytes& in, std::size_t leaf, const What& what)
    {
        need(std::memcmp(in.take(64, what), mLeaves[leaf].data(), 64) == 0,
             [&] { return describe(what) + ": its two value masks differ"; });
    }

    std::vector<std::uint64_t> descriptor(Bytes& in, const std::string& what, PointGridLayout* layout);
    template <class What>
    Array arrayMetadata(Bytes& in, std::uint64_t storage, const What& what);

    std::string mName;
    ValueType mType;
    std::uint32_t mCompression;
    bool mHalf;
    std::vector<LeafMask> mLeaves;  // in the order the buffers visit them
    PointGridLayout* mLayout;
};

// Bytes per value of each registered attribute type (openvdb.h AttributeTypes).
std::uint64_t attributeStorage(std::string_view type, std::string_view codec)
{
    static const std::map<std::pair<std::string_view, std::string_view>, std::uint64_t> storage = {
        {{"float", "null"}, 4},    {{"double", "null"}, 8},  {{"float", "trnc"}, 2},   {{"float", "ufxpt8"}, 1},
        {{"float", "ufxpt16"}, 2}, {{"int8", "null"}, 1},    {{"int16", "null"}, 2},   {{"int32", "null"}, 4},
        {{"int64", "null"}, 8},    {{"vec3i", "null"}, 12},  {{"vec3s", "null"}, 12},  {{"vec3d", "null"}, 24},
        {{"vec3s", "trnc"}, 6},    {{"vec3s", "fxpt8"}, 3},  {{"vec3s", "fxpt16"}, 6}, {{"vec3s", "ufxpt8"}, 3},
        {{"vec3s", "ufxpt16"}, 6}, {{"vec3s", "uvec"}, 2},   {{"mat3s", "null"}, 36},  {{"mat3d", "null"}, 72},
        {{"mat4s", "null"}, 64},   {{"mat4d", "null"}, 128}, {{"quats", "null"}, 16},  {{"quatd", "null"}, 32},
        {{"uint8", "grp"}, 1},     {{"uint32", "str"}, 4},   {{"bool", "null"}, 1}};
    const auto it = storage.find({type, codec});
    return it == storage.end() ? 0 : it->second;
}

bool validAttributeName(std::string_view name)
{
    if (name.empty()) return false;
    for (char c : name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '|' || c == ':')) return false;
    return true;
}

// An attribute set's descriptor (AttributeSet::Descriptor::read): the storage of each attribute.
std::vector<std::uint64_t> GridWalk::descriptor(Bytes& in, const std::string& what, PointGridLayout* layout)
{
    const auto count = in.value<std::uint64_t>([&] { return describe(what) + " attribute count"; });
    need(count <= in.left() / 20, [&] { return describe(what) + ": " + std::to_string(count) + " attributes"; });
    std::vector<std::uint64_t> storage;
    std::uint64_t groupArrays = 0;
    for (std::uint64_t a = 0; a < count; ++a) {
        const std::string_view type = in.string([&] { return describe(what) + " attribute type"; }),
                               codec = in.string([&] { return describe(what) + " attribute codec"; });
        const std::uint64_t bytes = attributeStorage(type, codec);
        need(bytes > 0, [&] {
            return describe(what) + ": an attribute of the unknown type " + printable(type) + "/" + printable(codec);
        });
        storage.push_back(bytes);
        groupArrays += type == "uint8" && codec == "grp";
        if (layout) layout->attributes.push_back({"", std::string(type), std::string(codec), bytes});
    }
    std::set<std::string_view> names;
    std::vector<bool> positions(count, false);
    for (std::uint64_t a = 0; a < count; ++a) {
        const std::string_view name = in.string([&] { return describe(what) + " attribute name"; });
        const auto position = in.value<std::uint64_t>([&] { return describe(what) + " attribute position"; });
        need(validAttributeName(name) && names.insert(name).second,
             [&] { return describe(what) + ": an empty, odd or repeated attribute name"; });
        need(position < count && !positions[position],
             [&] { return describe(what) + ": attribute positions that are no permutation"; });
        positions[position] = true;
        if (layout) layout->attributes[position].name = name;
    }
    const auto groups = in.value<std::uint64_t>([&] { return describe(what) + " group count"; });
    need(groups <= in.left() / 12, [&] { return describe(what) + ": " + std::to_string(groups) + " groups"; });
    std::set<std::string_view> groupNames;
    for (std::uint64_t g = 0; g < groups; ++g) {
        const std::string_view name = in.string([&] { return describe(what) + " group name"; });
        const auto offset = in.value<std::uint64_t>([&] { return describe(what) + " group offset"; });
        need(validAttributeName(name) && groupNames.insert(name).second,
             [&] { return describe(what) + ": an empty, odd or repeated group name"; });
        need(offset < 8 * groupArrays,
             [&] { return describe(what) + ": group \"" + printable(name) + "\" beyond the group arrays"; });
        if (layout) layout->groups.emplace_back(name, offset);
    }
    checkMetaMap(in, describe(what) + " metadata");
    return storage;
}

// An attribute array's metadata (TypedAttributeArray::readMetadata) and the payload it implies.
template <class What>
GridWalk::Array GridWalk::arrayMetadata(Bytes& in, std::uint64_t storage, const What& what)
{
    const auto bytes = in.value<std::uint64_t>(what);
    const auto flags = in.value<std::uint8_t>(what);
    const auto serialization = in.value<std::uint8_t>(what);
    const auto size = in.value<std::uint32_t>(what);
    need(bytes >= 7 && bytes - 6 <= std::uint64_t(INT32_MAX),
         [&] { return describe(what) + ": " + std::to_string(bytes) + " bytes"; });
    need((flags & ~std::uint8_t(0x1b)) == 0, [&] { return describe(what) + ": flags " + std::to_string(flags); });
    need(serialization < 0x10 && (serialization & 0x4) == 0,
         [&] { return describe(what) + ": serialization flags " + std::to_string(serialization); });
    need(size >= 1, [&] { return describe(what) + ": no values"; });
    std::uint64_t strideOrTotal = 1;
    if (serialization & 0x1) strideOrTotal = in.value<std::uint32_t>(what);
    need(strideOrTotal >= 1, [&] { return describe(what) + ": a stride of 0"; });
    const bool constant = flags & 0x8;
    need(constant || (serialization & 0x1), [&] { return describe(what) + ": a varying stride without its total"; });
    const std::uint64_t values = constant ? std::uint64_t(size) * strideOrTotal : strideOrTotal;
    need(values < (std::uint64_t(1) << 32) && values >= size,
         [&] { return describe(what) + ": " + std::to_string(values) + " values"; });
    Array a;
    a.bytes = bytes - 6;
    a.size = size;
    a.uniform = serialization & 0x2;
    a.paged = serialization & 0x8;
    a.strided = serialization & 0x1;
    a.expected = a.uniform ? storage : values * storage;
    return a;
}

// A point tree's buffers (PointDataLeafNode::readBuffers): pass 0 the voxel buffers' sizes, pass 1
// the descriptors and arrays' metadata, then per attribute the page headers of its paged stream,
// the voxel offsets, and per attribute its buffers or pages.
void GridWalk::pointBuffers(Bytes& in)
{
    const auto passes = in.value<std::uint16_t>([&] { return mName + " pass count"; });
    if (mLeaves.empty()) {
        need(passes == 0, [&] { return mName + ": " + std::to_string(passes) + " passes over no leaves"; });
        return;
    }
    need(passes >= 4 && passes % 2 == 0, [&] { return mName + ": " + std::to_string(passes) + " passes"; });
    const std::size_t attributes = (passes - 4) / 2;
    const std::size_t leaves = mLeaves.size();
    std::vector<std::uint16_t> voxelBytes(leaves);
    for (std::size_t l = 0; l < leaves; ++l)
        voxelBytes[l] = in.value<std::uint16_t>([&] { return mName + " voxel buffer size"; });

    if (mLayout) {
        mLayout->complete = true;
        mLayout->arrayBytes.assign(attributes, std::vector<std::uint32_t>(leaves, 0));
        mLayout->uniform.assign(attributes, std::vector<std::uint8_t>(leaves, 0));
        mLayout->pages.assign(attributes, {});
        mLayout->voxelEnds.assign(leaves * 512, 0);
    }
    std::vector<std::vector<Array>> arrays(leaves);
    std::optional<std::vector<std::uint64_t>> shared;
    std::size_t most = 0;
    for (std::size_t l = 0; l < leaves; ++l) {
        const auto what = [&] { return mName + " leaf " + std::to_string(l); };
        std::vector<std::uint64_t> storage;
        if (shared) {
            storage = *shared;
        } else {
            const auto header = in.value<std::uint8_t>([&] { return describe(what) + " descriptor"; });
            need(header <= 3, [&] { return describe(what) + ": descriptor flags " + std::to_string(header); });
            // The first leaf's descriptor is the layout's; a layout of leaves that each have their own is
            // incomplete.
            storage = descriptor(in, describe(what), mLayout && l == 0 ? mLayout : nullptr);
            if (mLayout && !(header & 1)) mLayout->complete = false;
            if (header & 1) shared = storage;
            if (header & 2) in.take(in.value<std::uint64_t>(what), what);
        }
        need(storage.size() <= attributes, [&] {
            return describe(what) + ": " + std::to_string(storage.size()) + " attributes in " + std::to_string(passes) +
                   " passes";
        });
        most = std::max(most, storage.size());
        for (std::size_t a = 0; a < storage.size(); ++a)
            arrays[l].push_back(
                arrayMetadata(in, storage[a], [&] { return describe(what) + " attribute " + std::to_string(a); }));
        if (mLayout) {
            if (storage.size() != attributes) mLayout->complete = false;
            for (std::size_t a = 0; a < arrays[l].size(); ++a) {
                const Array& array = arrays[l][a];
                if (!array.paged || array.strided) mLayout->complete = false;
                mLayout->arrayBytes[a][l] = static_cast<std::uint32_t>(array.bytes);
                mLayout->uniform[a][l] = array.uniform;
            }
        }
    }
    need(passes == 4 + 2 * most,
         [&] { return mName + ": " + std::to_string(passes) + " passes for " + std::to_string(most) + " attributes"; });

    // Each attribute's paged stream: page headers now, each read when the stream's last page is used
    // up; the handles (the leaves' arrays, in order) must tile the pages exactly.
    std::vector<std::vector<Page>> pages(attributes);
    std::vector<std::vector<std::size_t>> pageOf(attributes);  // per leaf with the attribute paged
    for (std::size_t a = 0; a < attributes; ++a) {
        const auto what = [&] { return mName + " attribute " + std::to_string(a) + " pages"; };
        std::int64_t used = 0, size = 0;
        std::size_t handles = 0;
        for (std::size_t l = 0; l < leaves; ++l) {
            if (a >= arrays[l].size() || !arrays[l][a].paged) continue;
            const Array& array = arrays[l][a];
            need(array.bytes == array.expected, [&] {
                return describe(what) + ": leaf " + std::to_string(l) + " holds " + std::to_string(array.bytes) +
                       " bytes where " + std::to_string(array.expected) + " belong";
            });
            if (used == size) {
                Page page;
                page.compressed = in.value<std::int32_t>(what);
                need(page.compressed != 0 && page.compressed != INT32_MIN,
                     [&] { return describe(what) + ": a page of 0 bytes"; });
                page.uncompressed = page.compressed > 0 ? in.value<std::int32_t>(what) : -std::int64_t(page.compressed);
                need(page.uncompressed > 0, [&] { return describe(what) + ": a page of no values"; });
                if (!pages[a].empty())
                    need(pages[a].back().uncompressed <= kPageSize || handles == 1,
                         [&] { return describe(what) + ": a page of several arrays over 1 MiB"; });
                pages[a].push_back(page);
                used = 0, size = page.uncompressed, handles = 0;
                if (mLayout) {
                    PointGridLayout::Page& p = mLayout->pages[a].emplace_back();
                    p.bytes = std::uint64_t(page.uncompressed), p.compressed = page.compressed > 0;
                    p.firstLeaf = l, p.endLeaf = leaves;
                    if (mLayout->pages[a].size() > 1) mLayout->pages[a][mLayout->pages[a].size() - 2].endLeaf = l;
                }
            }
            need(used + std::int64_t(array.bytes) <= size,
                 [&] { return describe(what) + ": an array that runs past its page"; });
            used += std::int64_t(array.bytes);
            ++handles;
            pageOf[a].push_back(pages[a].size() - 1);
        }
        need(used == size, [&] { return describe(what) + ": the last page is not used up"; });
        if (!pages[a].empty())
            need(pages[a].back().uncompressed <= kPageSize || handles == 1,
                 [&] { return describe(what) + ": a page of several arrays over 1 MiB"; });
    }

    // The voxel offsets: each leaf's point count is the last, and every array holds that many.
    for (std::size_t l = 0; l < leaves; ++l) {
        const auto what = [&] { return mName + " leaf " + std::to_string(l) + " voxel offsets"; };
        checkMaskCopy(in, l, what);
        const auto bytes = in.value<std::uint16_t>(what);
        need(bytes == voxelBytes[l], [&] {
            return describe(what) + ": two sizes, " + std::to_string(voxelBytes[l]) + " and " + std::to_string(bytes);
        });
        std::array<std::uint32_t, 512> offsets;
        if (bytes == 0xFFFF) {
            std::memcpy(offsets.data(), in.take(2048, what), 2048);
        } else {
            const unsigned char* chunk = in.take(bytes, what);
            checkBlosc(chunk, bytes, 2048, false, what);
            need(blosc_decompress_ctx(chunk, offsets.data(), 2048, 1) == 2048,
                 [&] { return describe(what) + ": damaged compressed offsets"; });
        }
        for (std::size_t v = 1; v < 512; ++v)
            need(offsets[v - 1] <= offsets[v], [&] { return describe(what) + ": offsets that go back"; });
        const std::uint32_t points = std::max<std::uint32_t>(1, offsets[511]);
        if (mLayout) {
            std::copy(offsets.begin(), offsets.end(), mLayout->voxelEnds.begin() + std::ptrdiff_t(l * 512));
            // OpenVDB's readers see the points of active voxels only: a layout of others is incomplete.
            for (std::size_t v = 0; v < 512; ++v)
                if (offsets[v] > (v ? offsets[v - 1] : 0) && !((mLeaves[l][v >> 6] >> (v & 63)) & 1))
                    mLayout->complete = false;
        }
        for (std::size_t a = 0; a < arrays[l].size(); ++a) {
            need(arrays[l][a].size == points, [&] {
                return mName + " leaf " + std::to_string(l) + " attribute " + std::to_string(a) + ": " +
                       std::to_string(arrays[l][a].size) + " values for " + std::to_string(offsets[511]) + " points";
            });
        }
    }

    // The buffers: unpaged arrays in place, each paged stream's page bodies where its pages begin.
    for (std::size_t a = 0; a < attributes; ++a) {
        const auto what = [&] { return mName + " attribute " + std::to_string(a); };
        std::size_t handle = 0, nextPage = 0;
        for (std::size_t l = 0; l < leaves; ++l) {
            if (a >= arrays[l].size()) continue;
            const Array& array = arrays[l][a];
            if (!array.paged) {
                bool blosc = false;
                if (!array.uniform) {
                    const auto flag = in.value<std::uint8_t>(what);
                    need(flag <= 1, [&] { return describe(what) + ": compression flag " + std::to_string(flag); });
                    blosc = flag == 1;
                }
                const unsigned char* data = in.take(array.bytes, [&] { return describe(what) + " values"; });
                if (blosc)
                    checkBlosc(data, array.bytes, array.expected, true, what);
                else
                    need(array.bytes == array.expected, [&] {
                        return describe(what) + ": leaf " + std::to_string(l) + " holds " +
                               std::to_string(array.bytes) + " bytes where " + std::to_string(array.expected) +
                               " belong";
                    });
                continue;
            }
            if (pageOf[a][handle++] == nextPage) {
                if (mLayout) {
                    PointGridLayout::Page& p = mLayout->pages[a][nextPage];
                    p.at = in.position();
                    p.stored = std::uint64_t(std::abs(std::int64_t(pages[a][nextPage].compressed)));
                }
                const Page& page = pages[a][nextPage++];
                if (page.compressed > 0) {
                    const unsigned char* chunk =
                        in.take(std::uint64_t(page.compressed), [&] { return describe(what) + " page"; });
                    checkBlosc(chunk, std::uint64_t(page.compressed), std::uint64_t(page.uncompressed), true,
                               [&] { return describe(what) + " page"; });
                } else {
                    in.take(std::uint64_t(-std::int64_t(page.compressed)), [&] { return describe(what) + " page"; });
                }
            }
        }
    }
}

// ---- the file ------------------------------------------------------------------------------------

struct MappedFile {
    explicit MappedFile(const std::filesystem::path& path)
    {
        mFd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (mFd < 0) fail("cannot open it: " + std::string(std::strerror(errno)));
        struct stat st;
        if (::fstat(mFd, &st) != 0 || !S_ISREG(st.st_mode)) fail("not a regular file");
        size = static_cast<std::uint64_t>(st.st_size);
        if (size == 0) fail("an empty file");
        void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, mFd, 0);
        if (p == MAP_FAILED) fail("cannot map it: " + std::string(std::strerror(errno)));
        data = static_cast<const unsigned char*>(p);
    }
    ~MappedFile()
    {
        if (data) ::munmap(const_cast<unsigned char*>(data), size);
        if (mFd >= 0) ::close(mFd);
    }
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    const unsigned char* data = nullptr;
    std::uint64_t size = 0;

private:
    int mFd = -1;
};

void checkUuid(const unsigned char* uuid)
{
    for (int i = 0; i < 36; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        need(dash ? uuid[i] == '-' : std::isxdigit(uuid[i]) != 0,
             [&] { return std::string("a damaged file identifier (UUID)"); });
    }
}

// One grid block: compression, metadata, transform (what reading any grid's metadata reads), then,
// for a grid to be read and unless an instance, topology and buffers.
void checkGrid(Bytes& in, const std::string& name, std::optional<ValueType> type, const std::string& tree,
               bool halfSuffix, bool instance, bool read, std::optional<std::uint64_t> blockPosition,
               PointGridLayout* layout)
{
    const std::string what = "grid \"" + printable(name) + "\"";
    const auto compression = in.value<std::uint32_t>([&] { return describe(what) + " compression"; });
    need((compression & ~std::uint32_t(7)) == 0,
         [&] { return describe(what) + ": compression flags " + std::to_string(compression); });
    const GridMetadata meta = checkMetaMap(in, describe(what) + " metadata");
    need(meta.halfFloat == halfSuffix,
         [&] { return describe(what) + ": its type and its metadata disagree on half floats"; });
    const std::optional<std::array<double, 3>> scale = checkTransform(in, describe(what) + " transform");
    if (instance || !read) return;
    need(type.has_value(),
         [&] { return describe(what) + " is a " + printable(tree) + ", which windfx does not read"; });
    GridWalk walk(name, *type, compression, meta.halfFloat, layout);
    walk.topology(in);
    if (blockPosition)
        need(in.position() == *blockPosition, [&] {
            return describe(what) + ": its tree ends at byte " + std::to_string(in.position()) + ", not at " +
                   std::to_string(*blockPosition);
        });
    if (type->points)
        walk.pointBuffers(in);
    else
        walk.valueBuffers(in);
    if (layout && type->points) {
        layout->complete = layout->complete && scale.has_value();
        if (scale) layout->scale = *scale;
    }
}

// `layout` receives the layout of the first point grid named `layoutOf` among those read.
void checkFile(const MappedFile& file, const std::vector<std::string>& wanted, const std::string& layoutOf,
               std::optional<PointGridLayout>& layout)
{
    Bytes in(file.data, 0, file.size);
    need(in.value<std::int64_t>("the header") == kVdbMagic, [&] { return std::string("no VDB magic number"); });
    const auto version = in.value<std::uint32_t>("the header");
    need(version >= kOldestVersion && version <= kNewestVersion, [&] {
        return std::string("file version " + std::to_string(version) +
                           " (windfx reads versions 222-224, written by OpenVDB 6 to 12)");
    });
    in.take(8, "the header");  // the writing library's major and minor version
    const auto offsets = in.value<std::uint8_t>("the header");
    need(offsets <= 1, [&] { return std::string("a damaged header"); });
    checkUuid(in.take(36, "the header"));
    checkMetaMap(in, "file metadata");
    const auto grids = in.value<std::int32_t>("the grid count");
    need(grids >= 0 && std::uint64_t(grids) <= in.left() / 36,
         [&] { return std::string(std::to_string(grids) + " grids"); });
    for (std::int32_t g = 0; g < grids; ++g) {
        std::string name(in.string("a grid name"));
        std::string tree(in.string("a grid type"));
        const bool half = tree.size() > 10 && tree.ends_with("_HalfFloat");
        if (half) tree.resize(tree.size() - 10);
        const bool instance = !in.string("a grid's instance parent").empty();
        const auto gridPosition = in.value<std::int64_t>("a grid's offsets");
        const auto blockPosition = in.value<std::int64_t>("a grid's offsets");
        const auto endPosition = in.value<std::int64_t>("a grid's offsets");
        const std::string base = name.substr(0, name.find('\x1e'));  // "name\x1eN" for repeated names
        const bool read = wanted.empty() || std::find(wanted.begin(), wanted.end(), base) != wanted.end();
        const std::optional<ValueType> type = valueTypeOf(tree);
        PointGridLayout* walked = nullptr;
        if (!layout && read && !instance && !layoutOf.empty() && base == layoutOf && type && type->points)
            walked = &layout.emplace();
        if (offsets) {
            need(gridPosition == std::int64_t(in.position()),
                 [&] { return std::string("grid \"" + printable(base) + "\": damaged offsets"); });
            need(endPosition >= gridPosition && std::uint64_t(endPosition) <= file.size, [&] {
                return std::string("truncated: grid \"" + base + "\" ends at byte " + std::to_string(endPosition) +
                                   " of " + std::to_string(file.size));
            });
            need(instance ? blockPosition == 0 : blockPosition > gridPosition && blockPosition <= endPosition,
                 [&] { return std::string("grid \"" + printable(base) + "\": damaged offsets"); });
            Bytes block(file.data, std::uint64_t(gridPosition), std::uint64_t(endPosition));
            checkGrid(block, base, type, tree, half, instance, read,
                      instance ? std::nullopt : std::optional<std::uint64_t>(blockPosition), walked);
            if (read || instance)
                need(block.left() == 0, [&] {
                    return std::string("grid \"" + printable(base) + "\": " + std::to_string(block.left()) +
                                       " bytes after its last leaf");
                });
            in = Bytes(file.data, std::uint64_t(endPosition), file.size);
        } else {
            // A stream's grids follow their descriptors: every one is read, and walked to find the next.
            checkGrid(in, base, type, tree, half, instance, true, std::nullopt, walked);
        }
    }
}

}  // namespace

std::optional<std::string> vdbFileProblem(const std::filesystem::path& path, const std::vector<std::string>& grids)
{
    try {
        const MappedFile file(path);
        std::optional<PointGridLayout> none;
        checkFile(file, grids, {}, none);
    } catch (const Problem& p) {
        return p.why;
    }
    return std::nullopt;
}

void checkVdbFile(const std::filesystem::path& path, const std::vector<std::string>& grids)
{
    if (const auto why = vdbFileProblem(path, grids))
        throw InputError(path.string() + ": not a readable VDB file: " + *why);
}

struct CheckedVdbFile::Mapping {
    explicit Mapping(const std::filesystem::path& path) : file(path) {}
    MappedFile file;
};

CheckedVdbFile::CheckedVdbFile(const std::filesystem::path& path, const std::vector<std::string>& grids,
                               const std::string& layoutOf)
{
    try {
        mMapping = std::make_unique<Mapping>(path);
        checkFile(mMapping->file, grids, layoutOf, mLayout);
    } catch (const Problem& p) {
        throw InputError(path.string() + ": not a readable VDB file: " + p.why);
    }
}

CheckedVdbFile::~CheckedVdbFile() = default;

const unsigned char* CheckedVdbFile::data() const { return mMapping->file.data; }

std::uint64_t CheckedVdbFile::size() const { return mMapping->file.size; }

}  // namespace windfx
