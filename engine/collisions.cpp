#include "engine/collisions.h"

#include <atomic>
#include <cmath>

#include "core/parallel.h"
#include "core/preset_table.h"

namespace windfx {

namespace {

// How far outside the surface a particle is put back: above float rounding at scene scale.
constexpr double kSkin = 1e-4;  // m
// Projections per obstacle: one is exact for spheres, boxes and the ground; curved level sets
// may need another.
constexpr int kProjections = 3;

}  // namespace

CollisionDef parseCollisionDef(const PresetTable& table, CollisionDef fallback)
{
    CollisionDef def = fallback;
    const char* names[] = {"none", "kill", "stick", "bounce"};
    const std::string response =
        table.choice("collision", names[static_cast<int>(def.response)], {"none", "kill", "stick", "bounce"});
    for (int i = 0; i < 4; ++i)
        if (response == names[i]) def.response = static_cast<CollisionResponse>(i);
    def.restitution = table.number("restitution", def.restitution, Range::between(0.0, 1.0));
    def.friction = table.number("friction", def.friction, Range::between(0.0, 1.0));
    return def;
}

std::uint64_t resolveCollisions(const std::vector<Obstacle>& obstacles, const CollisionDef& def, bool hasVelocity,
                                ParticleSet& p, std::vector<std::uint8_t>& killed)
{
    const std::size_t n = p.size();
    killed.assign(n, 0);
    if (obstacles.empty() || def.response == CollisionResponse::None) return 0;
    std::atomic<std::uint64_t> collisions{0};
    forEachChunk(n, 1024, [&](std::size_t begin, std::size_t end) {
        std::uint64_t local = 0;
        for (std::size_t i = begin; i < end; ++i) {
            Vec3d x{p.px[i], p.py[i], p.pz[i]};
            Vec3d v{p.vx[i], p.vy[i], p.vz[i]};
            bool hit = false;
            // Twice over the obstacles: pushing out of one can push into a neighbour.
            for (int pass = 0; pass < 2 && !killed[i]; ++pass) {
                for (const Obstacle& o : obstacles) {
                    for (int k = 0; k < kProjections; ++k) {
                        const DistanceSample d = o.distanceAt(x);
                        if (!(d.distance < 0.0)) break;
                        hit = true;
                        if (def.response == CollisionResponse::Kill) {
                            killed[i] = 1;
                            break;
                        }
                        const double g = length(d.gradient);
                        const Vec3d normal = g > 0.0 ? (1.0 / g) * d.gradient : Vec3d{0.0, 0.0, 1.0};
                        x = x + (kSkin - d.distance) * normal;
                        if (!hasVelocity) continue;
                        if (def.response == CollisionResponse::Stick) {
                            v = {};
                        } else if (const double vn = dot(v, normal); vn < 0.0) {
                            const Vec3d tangential = v - vn * normal;
                            v = (1.0 - def.friction) * tangential + (-def.restitution * vn) * normal;
                        }
                    }
                    if (killed[i]) break;
                }
            }
            if (!hit) continue;
            ++local;
            if (killed[i]) continue;
            p.px[i] = float(x.x), p.py[i] = float(x.y), p.pz[i] = float(x.z);
            if (hasVelocity) p.vx[i] = float(v.x), p.vy[i] = float(v.y), p.vz[i] = float(v.z);
            if (p.tracksRotation()) {
                // Contact stops a stuck leaf turning and takes friction's share of a bouncing one's spin.
                const float keep = def.response == CollisionResponse::Stick ? 0.0f : float(1.0 - def.friction);
                p.wx[i] *= keep, p.wy[i] *= keep, p.wz[i] *= keep;
            }
        }
        collisions += local;
    });
    return collisions.load();
}

}  // namespace windfx
