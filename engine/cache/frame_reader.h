#pragma once
// Reading a point frame back: the inverse of writeFrame (frame_writer.h). The "points" grid's
// points become columns in the file's point order (leaves in tree order, their voxels, then each
// voxel's points), every attribute with its codec decoded, every group as a membership column,
// and the file's metadata; a y-up frame (metadata up_axis = "y", up_axis.h) is turned back into
// the engine's z-up world. The file is checked before OpenVDB reads it (vdb_file_check.h), so a
// damaged frame is an InputError in bounded time and memory, never a crash.
//
// | attribute type                 | column             | per point | turned to z up         |
// |--------------------------------|--------------------|-----------|------------------------|
// | P (vec3s, any position codec)  | x, y, z (world, m) | 1 each    | yes                    |
// | float, and its half codec      | values             | 1         | —                      |
// | vec3s (any codec)              | values             | 3         | yes, but Cd (a colour) |
// | quats                          | values (x, y, z, w)| 4         | yes                    |
// | double, vec3d                  | doubles            | 1, 3      | vec3d as vec3s         |
// | bool, int8/16/32/64, uint8     | integers           | 1         | —                      |
// Every attribute is listed in `attributes`, in the grid's order; P (whose values are x, y, z), the
// groups' storage (codec "grp", read as `groups`) and attributes of other types (strings,
// matrices; also named in `skipped`) are listed with no values.
#include <filesystem>
#include <string>
#include <vector>

#include "engine/cache/frame_data.h"

namespace windfx {

/// Reads the frame's "points" grid. `only`, when given, names the attributes to read (P is
/// always read); the others are listed with no values. Throws InputError naming
/// the file when it is missing, damaged, has no PointDataGrid named "points", or an up_axis
/// other than "z" or "y".
/// The file is decoded straight from its bytes when it can be (frame_layout_reader.h), through
/// OpenVDB's tree otherwise.
FrameData readFrame(const std::filesystem::path& path, const std::vector<std::string>* only = nullptr);

/// readFrame through OpenVDB's tree and handles, always: the reference the direct decoding is
/// tested against.
FrameData readFrameThroughOpenVdb(const std::filesystem::path& path, const std::vector<std::string>* only = nullptr);

}  // namespace windfx
