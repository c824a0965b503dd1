#pragma once
// What a .vdb file holds, for `windfx inspect`: its metadata, and per grid its type, voxel size,
// and for the point grid "points" (read by frame_reader.h) the points, attributes with their
// codecs, groups and world bounds (z up, a y-up frame turned back). A
// damaged file is refused before OpenVDB reads it (vdb_file_check.h).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/cache/frame_contract.h"

namespace windfx {

struct AttributeInfo {
    std::string name;
    std::string type;   // OpenVDB value type, e.g. "vec3s", "int64", "float"
    std::string codec;  // e.g. "null", "fxpt16", "trnc"
};

struct GridInfo {
    std::string name;
    std::string type;  // "PointDataGrid", or "<value type> grid" for others
    double voxelSize = 0.0;
    std::uint64_t pointCount = 0;  // 0 for non-point grids
    std::vector<AttributeInfo> attributes;
    std::vector<std::string> groups;
    bool hasBounds = false;
    double boundsMin[3] = {0, 0, 0}, boundsMax[3] = {0, 0, 0};  // P's bounds in the z-up world (frame_reader.h)
};

struct CacheFileInfo {
    std::string path;
    std::uintmax_t bytes = 0;
    std::vector<MetadataEntry> metadata;
    std::vector<GridInfo> grids;
};

/// Reads a .vdb file fully. A missing, unreadable or corrupt file throws InputError.
CacheFileInfo inspectCacheFile(const std::filesystem::path& path);

}  // namespace windfx
