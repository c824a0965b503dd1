#pragma once
// The density grid: the smoke and dust of a frame as a fog volume, a FloatGrid named `density`
// (class fog volume, background 0, values ≥ 0) that renderers read directly (Blender's Cycles,
// Houdini, Karma, Arnold; docs/EXTRA-OUTPUTS.md). Leaves are solid bodies, never fog: their
// sets are left out whatever is passed.
//
// Preset table [cache] (the density keys; parsed by engine/scene/scene.cpp)
// | key                  | type   | unit | default | range      | meaning |
// |----------------------|--------|------|---------|------------|---------|
// | density_voxel_size   | number | m    | 0       | [0, 10⁴]   | voxel size h; 0 = max(median pscale, longest side of the particles' 1st–99th percentile box / 256) |
// | density_scale        | number | —    | 1       | (0, 10⁶]   | fog density of one particle's own sphere |
// | density_dust_weight  | number | —    | 1       | [0, 10³]   | a dust particle's density relative to a smoke particle's; 0 leaves dust out |
// | density_radius_scale | number | —    | 2       | [0.5, 100] | splat radius R = max(density_radius_scale · pscale, 2h) |
//
//   [cache]
//   density_voxel_size = 0.05   # m: fix the voxel size for a whole sequence
//   density_scale = 4           # a thicker smoke
//
// What the values mean. Particle i carries the mass of a sphere of radius pscale_i filled with
// fog of density density_scale (times the dust weight for dust):
//     m_i = density_scale · w_kind · 4/3 π pscale_i³,
// and spreads it over a cone splat of radius R_i, so ∫ density dV = Σ m_i exactly (up to float
// rounding), whatever the voxel size. Where particles' spheres would fill space the density is
// about density_scale; at frame 72 the smoke preset's plume has a median of 0.08 over its
// voxels and peaks at 8 in the thin sheet above the chimney.
//
// The grid is deterministic: the same particles give the same bytes whatever the thread count.
// Every function only reads its arguments; call them from any thread, several at a time (each
// writing its own file).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "engine/cache/cache_options.h"
#include "engine/cache/frame_contract.h"
#include "engine/sim/particles/particle_kind.h"
#include "engine/sim/particles/particle_set.h"

namespace windfx {

struct SimulationState;

/// One particle set offered to the density grid, with the kind it holds (which decides whether
/// and how much it counts).
struct DensitySource {
    const ParticleSet* particles = nullptr;
    ParticleKind kind = ParticleKind::Smoke;
};

/// Every population's set and kind, in kind order.
std::vector<DensitySource> densitySources(const SimulationState& state);

/// m_i of a particle of this kind and pscale (density × m³); 0 for leaves and for pscale ≤ 0.
double densityParticleMass(ParticleKind kind, double pscale, const CacheOptions& options);

/// The voxel size h (m) the grid of these sources gets: options.densityVoxelSize, or the
/// automatic size of the header's table (1 m when no particle counts).
double densityVoxelSize(const std::vector<DensitySource>& sources, const CacheOptions& options);

/// Rasterises the sources (turned into options.upAxis, so the grid is axis-aligned in the
/// written frame) and writes the grid atomically with the frame file metadata (vdb_file.h). The
/// sets must not change while it runs: a writer thread passes its own copy of the frame. Throws
/// InputError when the splats would cover more than 2³¹ voxel visits (a voxel size far below the
/// particles' size), RuntimeError on I/O failure.
void writeDensityFrame(const std::filesystem::path& path, const std::vector<DensitySource>& sources,
                       const FrameMetadata& metadata, const CacheOptions& options);

}  // namespace windfx
