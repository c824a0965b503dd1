#include "engine/sim/particles/collisions.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>

#include "core/parallel.h"

namespace windfx {

namespace {

// How far outside the surface a particle is put back: above float rounding at scene scale.
constexpr double kSkin = 1e-4;  // m
// Projections per obstacle: one is exact for spheres, boxes and the ground; curved level sets
// may need another.
constexpr int kProjections = 3;

// Where a particle inside `box` leaves it: through the nearest face whose exit point is outside
// every other obstacle. The nearest face alone can be one that another obstacle covers — the
// floor of a barn standing on the ground — and pushing through it would trade one obstacle for
// the other forever. Sets `normal` to the chosen face's outward normal.
Vec3d exitFromBox(const BoxObstacle& box, const Obstacle& self, const std::vector<Obstacle>& obstacles, const Vec3d& x,
                  Vec3d& normal)
{
    const double c[3] = {box.center.x, box.center.y, box.center.z};
    const double h[3] = {box.halfSize.x, box.halfSize.y, box.halfSize.z};
    const double p[3] = {x.x, x.y, x.z};
    double bestDepth = 0.0;
    Vec3d best = x;
    bool found = false, foundFree = false;
    for (int axis = 0; axis < 3; ++axis) {
        for (const double side : {-1.0, 1.0}) {
            const double depth = h[axis] - side * (p[axis] - c[axis]);  // how far inside this face
            double q[3] = {p[0], p[1], p[2]};
            q[axis] = c[axis] + side * (h[axis] + kSkin);
            const Vec3d exit{q[0], q[1], q[2]};
            bool free = true;
            for (const Obstacle& o : obstacles)
                if (&o != &self && o.distanceAt(exit).distance < 0.0) free = false;
            if (found && (foundFree && !free)) continue;
            if (found && foundFree == free && depth >= bestDepth) continue;
            found = true, foundFree = free, bestDepth = depth, best = exit;
            normal = Vec3d{axis == 0 ? side : 0.0, axis == 1 ? side : 0.0, axis == 2 ? side : 0.0};
        }
    }
    return best;
}

}  // namespace

std::uint64_t resolveCollisions(const std::vector<Obstacle>& obstacles, const CollisionDef& def, bool hasVelocity,
                                ParticleSet& p, std::vector<std::uint8_t>& killed)
{
    const std::size_t n = p.size();
    killed.assign(n, 0);
    if (obstacles.empty() || def.response == CollisionResponse::None) return 0;
    // Most particles are far from every obstacle: a float test without square roots (the SIMD
    // kernels' nearObstacles) clears them, and only the rest take the exact double path. Its
    // margin covers float rounding at the obstacles' distance from the origin, so a particle it
    // clears has a positive exact distance and the results are those of the exact path alone.
    // Level sets have no cheap test: with one, every particle takes the exact path.
    std::vector<ObstacleKernel> kernels;
    double reach = 0.0;
    for (const Obstacle& o : obstacles) {
        const std::optional<ObstacleKernel> k = obstacleKernel(o);
        if (!k) {
            kernels.clear();
            break;
        }
        kernels.push_back(*k);
        for (int a = 0; a < 3; ++a) reach = std::max(reach, double(std::abs(k->center[a])) + double(k->size[a]));
    }
    const float margin = float(1e-3 + 1e-6 * reach);
    constexpr std::size_t kChunk = 1024;
    std::atomic<std::uint64_t> collisions{0};
    forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
        std::uint8_t near[kChunk];
        if (!kernels.empty()) {
            simdKernels().nearObstacles(kernels.data(), kernels.size(), margin, &p.px[begin], &p.py[begin],
                                        &p.pz[begin], end - begin, near);
        }
        std::uint64_t local = 0;
        for (std::size_t i = begin; i < end; ++i) {
            if (!kernels.empty() && !near[i - begin]) continue;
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
                        Vec3d normal = g > 0.0 ? (1.0 / g) * d.gradient : Vec3d{0.0, 0.0, 1.0};
                        if (const auto* box = std::get_if<BoxObstacle>(&o.shape)) {
                            x = exitFromBox(*box, o, obstacles, x, normal);
                        } else {
                            x = x + (kSkin - d.distance) * normal;
                        }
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
