#pragma once
// How a run writes its frames: the preset's [cache] table, read by engine/scene/, used by every
// writer of this folder. Each codec's error and size: cache_codecs.h and docs/CACHE.md.
#include "engine/cache/cache_codecs.h"
#include "engine/cache/up_axis.h"

namespace windfx {

struct CacheOptions {
    double voxelSize = 0.0;                                // m; 0 = chosen from the particle distribution
    double pointsPerVoxel = 8.0;                           // target for the automatic voxel size
    UpAxis upAxis = UpAxis::Z;                             // the frame everything is written in (up_axis.h)
    PositionCodec positionCodec = PositionCodec::Fixed16;  // P
    VectorCodec velocityCodec = VectorCodec::Float;        // v, w, hitnml and hitv
    ColorCodec colorCodec = ColorCodec::Float;             // Cd
    ScalarCodec scalarCodec = ScalarCodec::Float;          // age, life, pscale
    // hitpos, hitnml, hitv and hittime in every frame (frame_writer.h). The simulation keeps them
    // (SimulationDef::recordHits) and the writer writes them for sets that keep them.
    bool hitAttributes = false;
    // A voxel size rounded to a power of two, for the float position codec: P then reads back bit
    // for bit (a sharded run's part files). Not a preset key.
    bool exactPositions = false;
    // The extra per-frame outputs (docs/EXTRA-OUTPUTS.md): the density grid (density_grid.h)
    // and the wind grid (wind_grid.h).
    double densityVoxelSize = 0.0;    // m; 0 = automatic from the particles
    double densityScale = 1.0;        // fog density of one particle's own sphere (a renderer's density)
    double densityDustWeight = 1.0;   // a dust particle's density relative to a smoke particle's
    double densityRadiusScale = 2.0;  // splat radius in pscales (at least two voxels)
    double windVoxelSize = 0.0;       // m; 0 = the longest [domain] side / 64
};

}  // namespace windfx
