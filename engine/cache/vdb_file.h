#pragma once
// Writing a .vdb file so that it appears whole or not at all: a hidden temporary name in the
// destination folder, fsync, rename over the final name, fsync of the folder. Shared by the
// point caches, the density and the wind grids, with the file metadata they all carry. Internal
// to the engine (it exposes OpenVDB types).
#include <openvdb/openvdb.h>
#include <filesystem>
#include <functional>
#include <ostream>

#include "engine/cache/frame_contract.h"
#include "engine/cache/up_axis.h"

namespace windfx {

/// Calls openvdb::initialize() once; every entry point of this folder that uses OpenVDB calls it.
void initializeOpenVdb();

/// Throws RuntimeError naming the file on any I/O failure; the temporary is then removed.
/// `afterGrids`, when given, is called with the stream once the grids are written, before the
/// file is flushed (a streamed point grid fills in its page headers: attribute_pages.h).
void writeVdbFileAtomically(const std::filesystem::path& path, const openvdb::GridCPtrVec& grids,
                            const openvdb::MetaMap& metadata,
                            const std::function<void(std::ostream&)>& afterGrids = {});

/// The metadata every frame file carries, whatever its grids: frame, time, fps, seed, preset,
/// up_axis (the axis the file's contents are written in), windfx_version and, when given,
/// substeps. One function so the points, density and wind files of a frame agree.
openvdb::MetaMap frameFileMetadata(const FrameMetadata& metadata, UpAxis upAxis);

}  // namespace windfx
