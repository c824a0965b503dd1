#pragma once
// Checks a .vdb file's own table of grids against its size before OpenVDB reads it. OpenVDB 10
// trusts the byte counts it reads: a truncated file makes it allocate whatever garbage follows
// (terabytes, seen under AddressSanitizer), so a cut-off frame must be refused first, by layout.
// The header, file metadata and grid descriptors are read as OpenVDB writes them
// (io/Archive.cc, io/GridDescriptor.cc); every grid must end within the file.
#include <filesystem>
#include <optional>
#include <string>

namespace windfx {

/// Why the file cannot be read whole ("truncated: grid "points" ends at byte … of …", "no VDB
/// magic number", …), or nullopt when its layout is sound. Files without grid offsets (very old
/// writers) are not checked beyond their header.
std::optional<std::string> vdbFileLayoutProblem(const std::filesystem::path& path);

/// Throws InputError "FILE: not a readable VDB file: why" when vdbFileLayoutProblem finds one.
void checkVdbFileIsWhole(const std::filesystem::path& path);

}  // namespace windfx
