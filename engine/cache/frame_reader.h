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
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/cache/frame_contract.h"

namespace windfx {

struct FrameAttribute {
    std::string name;                    // "v", "id", "Cd", …
    std::string type;                    // OpenVDB's value type: "float", "vec3s", "int64", "quats", …
    std::string codec;                   // "null", "fxpt16", "trnc", "ufxpt8", …
    int width = 1;                       // values per point
    std::vector<float> values;           // float, vec3s and quats, `width` per point
    std::vector<double> doubles;         // double and vec3d
    std::vector<std::int64_t> integers;  // the integer types and bool
};

struct FrameGroup {
    std::string name;
    std::vector<std::uint8_t> members;  // 1 for each point in the group
};

struct FrameData {
    std::string path;
    std::vector<MetadataEntry> metadata;  // the file's, in OpenVDB's (name) order
    // What writeFrame was given: frame, time, fps, seed, preset and substeps from their typed
    // entries (0 or empty when absent), every other string entry but up_axis and windfx_version in
    // `extra`.
    FrameMetadata frame;
    std::string fileUpAxis = "z";  // the up_axis metadata, "z" when absent
    double voxelSize = 0.0;        // of the points grid, m
    std::size_t count = 0;
    std::vector<float> x, y, z;              // P, world, z up
    std::vector<FrameAttribute> attributes;  // in the grid's descriptor order
    std::vector<FrameGroup> groups;          // by name
    std::vector<std::string> skipped;        // attributes of types not read

    const FrameAttribute* attribute(const std::string& name) const;
    const FrameGroup* group(const std::string& name) const;
    const MetadataEntry* metadataEntry(const std::string& name) const;
};

/// Reads the frame's "points" grid. `only`, when given, names the attributes to read (P is
/// always read); the others are listed with no values. Throws InputError naming
/// the file when it is missing, damaged, has no PointDataGrid named "points", or an up_axis
/// other than "z" or "y".
FrameData readFrame(const std::filesystem::path& path, const std::vector<std::string>* only = nullptr);

}  // namespace windfx
