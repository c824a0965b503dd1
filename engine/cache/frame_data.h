#pragma once
// A point frame read back as columns (frame_reader.h): every attribute's values in the file's point
// order, its groups as membership columns, and the file's metadata. The table of what each
// attribute type becomes is in frame_reader.h.
#include <cstdint>
#include <string>
#include <vector>

#include "core/mapped_allocator.h"
#include "engine/cache/frame_contract.h"

namespace windfx {

struct FrameAttribute {
    std::string name;               // "v", "id", "Cd", …
    std::string type;               // OpenVDB's value type: "float", "vec3s", "int64", "quats", …
    std::string codec;              // "null", "fxpt16", "trnc", "ufxpt8", …
    int width = 1;                  // values per point
    Column<float> values;           // float, vec3s and quats, `width` per point
    std::vector<double> doubles;    // double and vec3d
    Column<std::int64_t> integers;  // the integer types and bool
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
    Column<float> x, y, z;                   // P, world, z up
    std::vector<FrameAttribute> attributes;  // in the grid's descriptor order
    std::vector<FrameGroup> groups;          // by name
    std::vector<std::string> skipped;        // attributes of types not read

    const FrameAttribute* attribute(const std::string& name) const;
    const FrameGroup* group(const std::string& name) const;
    const MetadataEntry* metadataEntry(const std::string& name) const;
};

/// How many values per point readFrame gives an attribute of OpenVDB's type `type` (float, double,
/// bool and the integers 1, vec3s and vec3d 3, quats 4); 0 for the types it lists as skipped.
int valuesPerPoint(const std::string& type);

}  // namespace windfx
