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
#include <filesystem>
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

}  // namespace windfx
