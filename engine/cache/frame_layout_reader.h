#pragma once
// A frame's points read straight from the file's bytes, by the layout its check found
// (core/vdb_file_check.h): every attribute's pages decompressed on every thread at once and decoded
// into the columns with OpenVDB's own codecs, no OpenVDB tree built. OpenVDB's reader decompresses
// a grid's pages one after another on one thread and builds every leaf's arrays before a value is
// read; this is the way readFrame (frame_reader.h) takes whenever it can, and both ways give the same
// columns bit for bit (frame_reader_test.cpp). Internal to the engine.
#include <string>
#include <vector>

#include "core/vdb_file_check.h"
#include "engine/cache/frame_data.h"
#include "engine/cache/up_axis.h"

namespace windfx {

/// Whether the layout is complete and every attribute to be read (`only`, or all; P and the groups
/// always) has a type and codec decoded here: float, vec3s (every codec), quats, int64, groups.
bool canDecodeFromLayout(const PointGridLayout& layout, const std::vector<std::string>* only);

/// Fills `frame`'s voxel size, count, positions (z up), attributes, groups and skipped as reading
/// the grid through OpenVDB would. Throws InputError naming frame.path for a page whose compressed
/// bytes are damaged.
void decodeFromLayout(const CheckedVdbFile& file, const PointGridLayout& layout, UpAxis axis,
                      const std::vector<std::string>* only, FrameData& frame);

}  // namespace windfx
