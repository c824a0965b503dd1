#pragma once
// The points a preview draws, as plain structure-of-arrays columns: position, colour, radius,
// kind and an optional disc normal. Filled from a cache frame (frame_points.h) or from a
// simulation in memory (previewPointsOf below); the renderer (point_preview.h) knows only this.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/sim/particles/particle_kind.h"

namespace windfx {

class ParticleSet;
class Simulation;

/// How a point is drawn: smoke as soft, faint splats that build up a plume, dust as small dense
/// grains, leaves as opaque discs.
enum class PreviewKind : std::uint8_t { Smoke, Dust, Leaves };

struct PreviewPoints {
    std::vector<float> x, y, z;  // m, world position (z up)
    std::vector<float> r, g, b;  // linear RGB (Cd)
    std::vector<float> radius;   // m (pscale)
    std::vector<PreviewKind> kind;
    // Disc normals, unit length; either empty or one per point. (0, 0, 0) means "no orientation":
    // the point is drawn as a round disc facing the camera.
    std::vector<float> nx, ny, nz;

    std::size_t size() const { return x.size(); }
    bool empty() const { return x.empty(); }
    bool hasNormals() const { return !nx.empty(); }
    void reserve(std::size_t n);
    /// Adds one point; the normal columns are grown with (0, 0, 0) once any point has a normal.
    void push(float px, float py, float pz, float cr, float cg, float cb, float pradius, PreviewKind pkind);
    void setNormal(std::size_t i, float x, float y, float z);
};

/// The normal of a disc whose body z axis the unit quaternion (w, x, y, z) rotates:
/// n = q ẑ q⁻¹ = (2(xz + wy), 2(yz − wx), 1 − 2(x² + y²)).
void discNormal(float w, float x, float y, float z, float& nx, float& ny, float& nz);

/// Orientation columns of a particle set (OpenVDB's `orient`), one quaternion per particle.
struct OrientationColumns {
    std::span<const float> qw, qx, qy, qz;
};

PreviewKind previewKindOf(ParticleKind kind);

/// Appends a particle set's points drawn as `kind`; with `orientation`, each gets the normal of
/// its disc.
void appendParticles(PreviewPoints& points, const ParticleSet& particles, PreviewKind kind,
                     const OrientationColumns* orientation = nullptr);

/// Every population of a simulation, each drawn as its particle kind.
PreviewPoints previewPointsOf(const Simulation& simulation);

}  // namespace windfx
