#pragma once
// Writing a .vdb file so that it appears whole or not at all: a hidden temporary name in the
// destination folder, fsync, rename over the final name, fsync of the folder. Shared by the
// point caches and the wind grids. Internal to the engine (it exposes OpenVDB types).
#include <openvdb/openvdb.h>
#include <filesystem>

namespace windfx {

/// Throws RuntimeError naming the file on any I/O failure; the temporary is then removed.
void writeVdbFileAtomically(const std::filesystem::path& path, const openvdb::GridCPtrVec& grids,
                            const openvdb::MetaMap& metadata);

}  // namespace windfx
