#include "engine/preview/preview_points.h"

#include "engine/sim/particles/orientation.h"
#include "engine/sim/particles/particle_set.h"
#include "engine/sim/simulation.h"

namespace windfx {

void PreviewPoints::reserve(std::size_t n)
{
    for (std::vector<float>* column : {&x, &y, &z, &r, &g, &b, &radius}) column->reserve(n);
    kind.reserve(n);
}

void PreviewPoints::push(float px, float py, float pz, float cr, float cg, float cb, float pradius, PreviewKind pkind)
{
    x.push_back(px), y.push_back(py), z.push_back(pz);
    r.push_back(cr), g.push_back(cg), b.push_back(cb);
    radius.push_back(pradius);
    kind.push_back(pkind);
    if (hasNormals()) nx.push_back(0.0f), ny.push_back(0.0f), nz.push_back(0.0f);
}

void PreviewPoints::setNormal(std::size_t i, float vx, float vy, float vz)
{
    if (!hasNormals()) nx.assign(size(), 0.0f), ny.assign(size(), 0.0f), nz.assign(size(), 0.0f);
    nx[i] = vx, ny[i] = vy, nz[i] = vz;
}

void discNormal(float w, float x, float y, float z, float& nx, float& ny, float& nz)
{
    const Vec3f n = bodyNormal(Quatf{w, x, y, z});
    nx = n.x, ny = n.y, nz = n.z;
}

PreviewKind previewKindOf(ParticleKind kind)
{
    switch (kind) {
        case ParticleKind::Smoke:
            return PreviewKind::Smoke;
        case ParticleKind::Dust:
            return PreviewKind::Dust;
        case ParticleKind::Leaves:
            return PreviewKind::Leaves;
    }
    return PreviewKind::Dust;
}

void appendParticles(PreviewPoints& points, const ParticleSet& particles, PreviewKind kind,
                     const OrientationColumns* orientation)
{
    const std::size_t first = points.size();
    points.reserve(first + particles.size());
    for (std::size_t i = 0; i < particles.size(); ++i) {
        const Vec3f c = particles.colourAt(i);
        points.push(particles.px[i], particles.py[i], particles.pz[i], c.x, c.y, c.z, particles.pscaleAt(i), kind);
    }
    if (!orientation) return;
    for (std::size_t i = 0; i < particles.size() && i < orientation->qw.size(); ++i) {
        float nx, ny, nz;
        discNormal(orientation->qw[i], orientation->qx[i], orientation->qy[i], orientation->qz[i], nx, ny, nz);
        points.setNormal(first + i, nx, ny, nz);
    }
}

PreviewPoints previewPointsOf(const Simulation& simulation)
{
    PreviewPoints points;
    // Kinds that turn (leaves) pass their orientation, so their discs are drawn edge-on or flat.
    for (ParticleKind kind : simulation.kinds()) {
        const ParticleSet particles = simulation.particles(kind);
        if (particles.tracksRotation()) {
            const OrientationColumns q{particles.qw, particles.qx, particles.qy, particles.qz};
            appendParticles(points, particles, previewKindOf(kind), &q);
        } else {
            appendParticles(points, particles, previewKindOf(kind));
        }
    }
    return points;
}

}  // namespace windfx
