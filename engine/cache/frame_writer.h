#pragma once
// VDB point caches: one file per frame holding one PointDataGrid named "points" with the
// Houdini attributes P (vec3s, inside its voxel: 16-bit fixed point by default), v (vec3s, m/s),
// id (int64), age, life (float, s), pscale (float, m), Cd (vec3s, linear RGB), when a kind turns
// (leaves) orient (quats: the rotation of the body frame, x y z w; always the null codec, the only
// one OpenVDB 10 has for quats) and w (vec3s, angular velocity, rad/s; the engine's identity and
// zero for the points of kinds that do not turn), with [cache] hit_attributes Houdini's hitpos
// (vec3s, m, null codec), hitnml (vec3s, unit, outward), hitv (vec3s, m/s: the obstacle surface's
// velocity there) and hittime (float, s, null codec) of each point's last hit in the frame
// (hittime −1 and zeros for a point that met nothing), and file metadata frame, time, fps, seed,
// preset, up_axis, windfx_version and substeps (the steps each particle kind took in the frame).
//
// CacheOptions (cache_options.h) chooses each attribute's codec (cache_codecs.h: fixed-point positions
// and unit colours are rounded to the nearest level, half a step at most; half floats round to
// nearest) and the up axis: a y-up frame has P, v, w, orient, hitpos, hitnml and hitv turned by up_axis.h and
// up_axis = "y". docs/CACHE.md has every codec's measured error and size.
//
// A frame is written to a hidden temporary name in the destination folder, flushed to disk and
// renamed over the final name: a frame file is whole or absent, whatever kills the process.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "engine/cache/cache_options.h"
#include "engine/cache/frame_contract.h"
#include "engine/sim/particles/particle_set.h"

namespace windfx {

/// The voxel size used for a frame: options.voxelSize, or when 0 one chosen so that
/// occupied voxels hold about options.pointsPerVoxel points (of the positions as written, in
/// options.upAxis).
double chooseVoxelSize(const ParticleSet& particles, const CacheOptions& options);

/// Frees a set's columns of one group (Velocities includes the staggered `drift`, which frames do
/// not hold), giving their memory back: what a `ColumnsWritten` of a set's owner calls.
void releaseFrameColumns(ParticleSet& set, FrameColumns written);

/// Writes one frame atomically: the particles of every set, in order, as one point grid, with the
/// groups when given. The sets' columns are read where OpenVDB asks for them, never gathered into
/// copies; `written`, when given, hears of each group of columns as soon as it has been read (and
/// no column is read after its group was announced: the sets' sizes are taken first), and of every
/// group, the emitters last, once the grid is in the file's stream, before the flush. Throws
/// RuntimeError naming the file on any I/O failure.
void writeFrame(const std::filesystem::path& path, const std::vector<const ParticleSet*>& sets,
                const FrameMetadata& metadata, const CacheOptions& options, const FrameGroups* groups = nullptr,
                const ColumnsWritten& written = {});
void writeFrame(const std::filesystem::path& path, const ParticleSet& particles, const FrameMetadata& metadata,
                const CacheOptions& options);

/// Checks that files can be created in `directory` (creating it if needed) before any work is
/// done, so a bad output path fails fast. Throws InputError.
void checkOutputDirectory(const std::filesystem::path& directory);

}  // namespace windfx
