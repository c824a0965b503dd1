#pragma once
// Checks a .vdb file before OpenVDB reads it. OpenVDB 10 trusts every size and count it reads: a
// cut-off file, or a few flipped bits in its headers, make it allocate gigabytes, loop for tens
// of seconds over counts it never checks, overflow a heap buffer, or abort on an assert() (which
// Debian's build keeps). So every file windfx reads — frames, parts, resume frames, level-set
// obstacles and emitters — is walked here first, as OpenVDB would read it, and every size and count
// is checked against the bytes that hold it, in time linear in the file and with no allocation
// beyond a few fixed buffers.
//
// What is walked (file versions 222-224, what OpenVDB 6-12 write): the header and UUID, the file's
// metadata, every grid descriptor and its offsets, and for each grid its compression flags,
// metadata (typed sizes exact, the delayed-load table consistent with the tree), transform, tree
// topology (root tiles and children sorted, unique and aligned; node masks; each node's compressed
// values: metadata byte, inactive values, selection mask, the blosc, zip or raw chunk whose size
// must be what the mask implies) and buffers — for value grids (float, double, int32, int64, vec3s,
// vec3d, vec3i) each leaf's values; for point grids the multi-pass layout: the pass count, each
// leaf's voxel offsets (decoded: they give its point count), attribute descriptors (registered
// types, names a permutation), each array's metadata (its size the leaf's point count, its bytes
// what its type and size imply) and the paged streams, whose pages must tile their arrays exactly.
// A blosc chunk's header must give its own length and the size the structure implies, and expand
// at most 256-fold (LZ4's limit). Grids of other types (bool, mask, point index) are checked for
// their offsets only, and refused when they are among the grids to read.
// docs/CACHE.md says what is checked; tests/engine/cache/damaged_files_test.cpp sweeps mutations.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace windfx {

/// Why the file cannot be read safely ("truncated: grid \"points\" ends at byte … of …", "grid
/// \"points\": attribute 2 of leaf 7 holds 512 points, not 513", …), or nullopt when it is sound.
/// `grids` names the grids that will be read; empty = every grid.
std::optional<std::string> vdbFileProblem(const std::filesystem::path& path,
                                          const std::vector<std::string>& grids = {});

/// Throws InputError "FILE: not a readable VDB file: why" when vdbFileProblem finds one.
void checkVdbFile(const std::filesystem::path& path, const std::vector<std::string>& grids = {});

/// A point grid as the walk found it in its file: where each attribute's values lie, and all a
/// reader needs to decode them without building OpenVDB's tree (engine/cache/frame_reader.cpp reads
/// windfx's frames so). Positions are the file's bytes; leaves are in the tree's order.
struct PointGridLayout {
    struct Attribute {
        std::string name, type, codec;  // "v", "vec3s", "null"
        std::uint64_t storage = 0;      // bytes of one stored value
    };
    struct Page {
        std::uint64_t at = 0, stored = 0;        // the body's first byte in the file, and its bytes there
        std::uint64_t bytes = 0;                 // the values' bytes (once decompressed)
        bool compressed = false;                 // a blosc chunk, else the values as they are
        std::size_t firstLeaf = 0, endLeaf = 0;  // the leaves whose arrays the page holds, in order
    };
    std::vector<Attribute> attributes;                          // by position in the descriptor
    std::vector<std::pair<std::string, std::uint64_t>> groups;  // each group's name and bit offset
    std::vector<std::array<std::int32_t, 3>> leafOrigins;
    std::vector<std::uint32_t> voxelEnds;                // per leaf its 512 voxels' point ends
    std::vector<std::vector<Page>> pages;                // by attribute
    std::vector<std::vector<std::uint32_t>> arrayBytes;  // by attribute, by leaf
    std::vector<std::vector<std::uint8_t>> uniform;      // by attribute, by leaf: one value for all
    std::array<double, 3> scale{1.0, 1.0, 1.0};          // index → world: i · scale
    /// Every leaf holds every attribute of one descriptor in paged, unit-stride arrays, every point
    /// is in an active voxel, and the transform is a scale alone: what the layout describes whole.
    /// Otherwise it is incomplete and a reader goes through OpenVDB.
    bool complete = false;

    std::size_t pointCount(std::size_t leaf) const { return voxelEnds[leaf * 512 + 511]; }
};

/// A .vdb file mapped and checked as vdbFileProblem checks it, to read in place. The point grid
/// named `layoutOf`, when it is among those checked, comes with its layout.
class CheckedVdbFile {
public:
    /// Throws InputError "FILE: not a readable VDB file: why".
    CheckedVdbFile(const std::filesystem::path& path, const std::vector<std::string>& grids,
                   const std::string& layoutOf);
    ~CheckedVdbFile();
    CheckedVdbFile(const CheckedVdbFile&) = delete;
    CheckedVdbFile& operator=(const CheckedVdbFile&) = delete;

    const unsigned char* data() const;
    std::uint64_t size() const;
    /// Null when the file has no point grid of that name.
    const PointGridLayout* pointGridLayout() const { return mLayout ? &*mLayout : nullptr; }

private:
    struct Mapping;
    std::unique_ptr<Mapping> mMapping;
    std::optional<PointGridLayout> mLayout;
};

}  // namespace windfx
