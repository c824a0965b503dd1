#include "engine/sim/particles/collisions.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "core/parallel.h"

namespace windfx {

namespace {

// How far outside the surface a particle is put back: above float rounding at scene scale.
constexpr double kSkin = 1e-4;  // m
// Projections per obstacle: one is exact for spheres, boxes and the ground; curved level sets
// may need another.
constexpr int kProjections = 3;

Vec3d toRest(const Obstacle& o, const Vec3d& x) { return o.pose ? o.pose->state.toRest(x, o.pose->restCentre) : x; }
Vec3d fromRest(const Obstacle& o, const Vec3d& y) { return o.pose ? o.pose->state.place(y, o.pose->restCentre) : y; }
Vec3d turned(const Obstacle& o, const Vec3d& n) { return o.pose ? o.pose->state.turn(n) : n; }

// Where a path a + s·D (s in [0, 1], in an obstacle's rest frame) first enters the solid, and
// the outward normal there. None when it starts inside or on the surface: the end check pushes
// such a particle out.
struct Entry {
    double s;
    Vec3d normal;  // rest frame, unit
};

std::optional<Entry> enterSphere(const SphereObstacle& sphere, const Vec3d& a, const Vec3d& D)
{
    // |y + s D|² = R²: the smaller root, written so that it does not cancel.
    const Vec3d y = a - sphere.center;
    const double c = dot(y, y) - sphere.radius * sphere.radius, b = dot(y, D), dd = dot(D, D);
    if (!(c > 0.0) || !(b < 0.0)) return std::nullopt;  // inside, or not closing in
    const double disc = b * b - dd * c;
    if (disc < 0.0) return std::nullopt;
    const double s = c / (-b + std::sqrt(disc));
    if (s > 1.0) return std::nullopt;
    const Vec3d at = y + s * D;
    const double r = length(at);
    return Entry{s, r > 0.0 ? (1.0 / r) * at : Vec3d{0.0, 0.0, 1.0}};
}

std::optional<Entry> enterBox(const BoxObstacle& box, const Vec3d& a, const Vec3d& D)
{
    // The slabs: the path is inside the box where it is inside all three.
    const Vec3d y = a - box.center;
    double sIn = -std::numeric_limits<double>::infinity(), sOut = std::numeric_limits<double>::infinity();
    int axisIn = -1;
    double sideIn = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
        const double h = box.halfSize[axis];
        if (D[axis] == 0.0) {
            if (!(std::abs(y[axis]) < h)) return std::nullopt;
            continue;
        }
        double s0 = (-h - y[axis]) / D[axis], s1 = (h - y[axis]) / D[axis], side = -1.0;
        if (s0 > s1) std::swap(s0, s1), side = 1.0;
        if (s0 > 1.0 || !(s1 > 0.0)) return std::nullopt;  // met after the step, or left before it
        if (s0 > sIn) sIn = s0, axisIn = axis, sideIn = side;
        sOut = std::min(sOut, s1);
    }
    if (axisIn < 0 || !(sIn <= sOut) || !(sIn > 0.0) || sIn > 1.0) return std::nullopt;
    Vec3d normal{0.0, 0.0, 0.0};
    normal[axisIn] = sideIn;
    return Entry{sIn, normal};
}

std::optional<Entry> enterGround(const GroundObstacle& ground, const Vec3d& a, const Vec3d& D)
{
    const double above = a.z - ground.height, below = a.z + D.z - ground.height;
    if (!(above > 0.0) || !(below < 0.0)) return std::nullopt;
    return Entry{above / (above - below), Vec3d{0.0, 0.0, 1.0}};
}

// A level set's distance is near enough a true distance (the B-spline of one) that steps of 0.8
// of it never step over the surface; where it is small the steps stay at least a twentieth of
// a voxel, and a crossing is refined by bisection.
std::optional<Entry> enterLevelSet(const Obstacle& rest, double voxel, const Vec3d& a, const Vec3d& D)
{
    const double L = length(D);
    double d = rest.distanceAt(a).distance;
    if (!(d > 0.0) || L == 0.0) return std::nullopt;
    const double least = 0.05 * voxel / L;
    double s = 0.0;
    for (int k = 0; k < 1024 && s < 1.0; ++k) {
        const double before = s;
        s = std::min(1.0, s + std::max(0.8 * d / L, least));
        d = rest.distanceAt(a + s * D).distance;
        if (d < 0.0) {
            double out = before, in = s;
            for (int b = 0; b < 40; ++b) {
                const double mid = 0.5 * (out + in);
                (rest.distanceAt(a + mid * D).distance < 0.0 ? in : out) = mid;
            }
            const Vec3d g = rest.distanceAt(a + out * D).gradient;
            const double gl = length(g);
            return Entry{out, gl > 0.0 ? (1.0 / gl) * g : Vec3d{0.0, 0.0, 1.0}};
        }
    }
    return std::nullopt;
}

// A level-set sequence's shape over a step (in its own frame): its copies at the step's ends and
// at every source frame between them, at parameters s in [0, 1]. Between two of them the distance
// is their blend, linear in s, exactly (fields/obstacles.h: linear in time within each frame pair).
struct SequenceKnot {
    double s;
    Obstacle shape;  // unposed
};

std::vector<SequenceKnot> sequenceKnots(const Obstacle& o, double t0, double t1)
{
    auto shapeAt = [&](double t) {
        Obstacle shape = o.posedAt(t);
        shape.pose.reset();
        return shape;
    };
    std::vector<SequenceKnot> knots{{0.0, shapeAt(t0)}};
    const double span = t1 - t0;
    for (const double t : std::get<LevelSetObstacle>(o.shape).frameTimesBetween(t0, t1))
        knots.push_back({span > 0.0 ? (t - t0) / span : 0.0, shapeAt(t)});
    knots.push_back({1.0, shapeAt(t1)});
    return knots;
}

// The distance at a + s·D when the path is there: d and how fast the surface's distance changes
// with s at that point (the part not from moving along the path).
struct SweptDistance {
    DistanceSample d;
    double rate;
};

SweptDistance sweptDistance(const std::vector<SequenceKnot>& knots, const Vec3d& x, double s)
{
    std::size_t i = 0;
    while (i + 2 < knots.size() && s > knots[i + 1].s) ++i;
    const SequenceKnot &a = knots[i], &b = knots[i + 1];
    const double width = b.s - a.s, beta = width > 0.0 ? std::clamp((s - a.s) / width, 0.0, 1.0) : 1.0;
    const DistanceSample da = a.shape.distanceAt(x), db = b.shape.distanceAt(x);
    return {{(1.0 - beta) * da.distance + beta * db.distance, (1.0 - beta) * da.gradient + beta * db.gradient},
            width > 0.0 ? (db.distance - da.distance) / width : 0.0};
}

// enterLevelSet for a shape that changes over the step: the march goes along the path in space
// and time together, each step 0.8 of the distance over how fast the distance can close there
// (the path's own speed and the surface's), so a surface sweeping over a slow particle is met too.
std::optional<Entry> enterLevelSetSequence(const std::vector<SequenceKnot>& knots, double voxel, const Vec3d& a,
                                           const Vec3d& D)
{
    const double L = length(D);
    SweptDistance d = sweptDistance(knots, a, 0.0);
    if (!(d.d.distance > 0.0)) return std::nullopt;
    double s = 0.0;
    for (int k = 0; k < 4096 && s < 1.0; ++k) {
        // Never past the next knot in one step: the surface's rate changes there.
        double next = 1.0;
        for (const SequenceKnot& knot : knots)
            if (knot.s > s) {
                next = knot.s;
                break;
            }
        const double closing = L + 2.0 * std::abs(d.rate);
        const double before = s;
        s = closing > 0.0 ? std::min(next, s + std::max(0.8 * d.d.distance, 0.05 * voxel) / closing) : next;
        d = sweptDistance(knots, a + s * D, s);
        if (d.d.distance < 0.0) {
            double out = before, in = s;
            for (int b = 0; b < 40; ++b) {
                const double mid = 0.5 * (out + in);
                (sweptDistance(knots, a + mid * D, mid).d.distance < 0.0 ? in : out) = mid;
            }
            const Vec3d g = sweptDistance(knots, a + out * D, out).d.gradient;
            const double gl = length(g);
            return Entry{out, gl > 0.0 ? (1.0 / gl) * g : Vec3d{0.0, 0.0, 1.0}};
        }
    }
    return std::nullopt;
}

// Where a particle inside `o`, a box, leaves it: through the nearest face whose exit point is
// outside every other obstacle. The nearest face alone can be one that another obstacle covers —
// the floor of a barn standing on the ground — and pushing through it would trade one obstacle
// for the other forever. Works in the box's rest frame; sets `normal` (world) to the face's.
Vec3d exitFromBox(const BoxObstacle& box, const Obstacle& o, const std::vector<Obstacle>& obstacles, const Vec3d& x,
                  Vec3d& normal)
{
    const Vec3d rest = toRest(o, x);
    const double c[3] = {box.center.x, box.center.y, box.center.z};
    const double h[3] = {box.halfSize.x, box.halfSize.y, box.halfSize.z};
    const double p[3] = {rest.x, rest.y, rest.z};
    double bestDepth = 0.0;
    Vec3d best = x;
    bool found = false, foundFree = false;
    for (int axis = 0; axis < 3; ++axis) {
        for (const double side : {-1.0, 1.0}) {
            const double depth = h[axis] - side * (p[axis] - c[axis]);  // how far inside this face
            double q[3] = {p[0], p[1], p[2]};
            q[axis] = c[axis] + side * (h[axis] + kSkin);
            const Vec3d exit = fromRest(o, Vec3d{q[0], q[1], q[2]});
            bool free = true;
            for (const Obstacle& other : obstacles)
                if (&other != &o && other.contains(exit)) free = false;
            if (found && (foundFree && !free)) continue;
            if (found && foundFree == free && depth >= bestDepth) continue;
            found = true, foundFree = free, bestDepth = depth, best = exit;
            normal = turned(o, Vec3d{axis == 0 ? side : 0.0, axis == 1 ? side : 0.0, axis == 2 ? side : 0.0});
        }
    }
    return best;
}

// A velocity after meeting a surface with outward normal n moving at `surface`: the response
// acts on the velocity relative to the surface's.
Vec3d respond(const CollisionDef& def, const Vec3d& v, const Vec3d& n, const Vec3d& surface)
{
    if (def.response == CollisionResponse::Stick) return surface;
    Vec3d relative = v - surface;
    if (const double vn = dot(relative, n); vn < 0.0) {
        const Vec3d tangential = relative - vn * n;
        relative = (1.0 - def.friction) * tangential + (-def.restitution * vn) * n;
    }
    return surface + relative;
}

// The box a path must reach for an obstacle to be met over the step (the obstacle's bounding
// boxes at both ends, or spheres when it turns, plus a margin above float rounding); the ground's
// reaches down from its plane.
struct Reach {
    float lo[3], hi[3];
};

Reach reachOf(const std::vector<const Obstacle*>& poses)
{
    const Obstacle& end = *poses.back();
    constexpr float inf = std::numeric_limits<float>::infinity();
    Reach r{{inf, inf, inf}, {-inf, -inf, -inf}};
    if (const auto* g = std::get_if<GroundObstacle>(&end.shape)) {
        const float margin = float(1e-3 + 1e-6 * std::abs(g->height));
        for (int a = 0; a < 2; ++a) r.lo[a] = -inf, r.hi[a] = inf;
        r.lo[2] = -inf, r.hi[2] = float(g->height) + margin;
        return r;
    }
    // A level set's solid box is of its voxels at or inside the surface: the surface itself may be
    // up to a voxel beyond.
    const auto* levelSet = std::get_if<LevelSetObstacle>(&end.shape);
    const double voxel = levelSet ? levelSet->voxelSize() : 0.0;
    for (const Obstacle* o : poses) {
        Vec3d centre, half;
        obstacleSweptBox(*o, centre, half);
        if (o->moves() && o->motion.turns()) {
            Vec3d restCentre, restHalf;
            Obstacle rest = *o;
            rest.pose.reset();
            obstacleSweptBox(rest, restCentre, restHalf);
            const double radius = length(restHalf) + length(restCentre - o->motion.restCentre());
            half = radius * Vec3d{1.0, 1.0, 1.0};
        }
        for (int a = 0; a < 3; ++a) {
            const double margin = 1e-3 + voxel + 1e-6 * (std::abs(centre[a]) + half[a]);
            r.lo[a] = std::min(r.lo[a], float(centre[a] - half[a] - margin));
            r.hi[a] = std::max(r.hi[a], float(centre[a] + half[a] + margin));
        }
    }
    return r;
}

bool within(const Reach& r, const Vec3d& x)
{
    return x.x >= r.lo[0] && x.x <= r.hi[0] && x.y >= r.lo[1] && x.y <= r.hi[1] && x.z >= r.lo[2] && x.z <= r.hi[2];
}

// The surface point a path met in obstacle o's rest frame (restAt, restNormal), as it was at
// `time`: where, its outward normal and its velocity. A keyed obstacle needs only its pose then
// (no copy of the obstacle for every hit); a sequence also its shape then, for its surface's motion.
void surfaceAt(const Obstacle& o, double time, const Vec3d& restAt, const Vec3d& restNormal, Vec3d& at, Vec3d& normal,
               Vec3d& velocity)
{
    if (!o.moves()) {
        at = restAt, normal = restNormal, velocity = {0.0, 0.0, 0.0};
        return;
    }
    const auto* levelSet = std::get_if<LevelSetObstacle>(&o.shape);
    if (levelSet && levelSet->isSequence()) {
        const Obstacle then = o.posedAt(time);
        at = fromRest(then, restAt), normal = turned(then, restNormal), velocity = then.velocityAt(at);
        return;
    }
    const RigidState state = o.motion.at(time);
    at = state.place(restAt, o.motion.restCentre());
    normal = state.turn(restNormal);
    velocity = state.velocityAt(at);
}

}  // namespace

std::uint64_t resolveCollisions(const ObstacleStep& step, const CollisionDef& def, bool hasVelocity, ParticleSet& p,
                                std::vector<std::uint8_t>& killed, std::vector<std::uint64_t>& hitsPerObstacle,
                                std::vector<CollisionHit>* hits)
{
    const std::size_t n = p.size();
    killed.assign(n, 0);
    const std::vector<Obstacle>& obstacles = step.end;
    hitsPerObstacle.resize(obstacles.size(), 0);
    if (obstacles.empty() || def.response == CollisionResponse::None) return 0;
    // Most paths are far from every obstacle: a float test of the path's box against each
    // obstacle's reach clears them, and only the rest take the exact double path.
    std::vector<Reach> reach;
    std::vector<Obstacle> rest;  // level sets in their rest pose, for the march
    std::vector<double> voxel(obstacles.size(), 0.0);
    std::vector<std::vector<SequenceKnot>> knots(obstacles.size());  // level-set sequences' shapes over the step
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
        rest.push_back(obstacles[k]);
        rest.back().pose.reset();
        const auto* l = std::get_if<LevelSetObstacle>(&obstacles[k].shape);
        if (l) voxel[k] = l->voxelSize();
        std::vector<const Obstacle*> poses{&step.start[k]};
        std::vector<Obstacle> between;
        if (l && l->isSequence()) {
            knots[k] = sequenceKnots(obstacles[k], step.t0, step.t1);
            // Its reach over every source frame the step passes, where the keys have it then.
            const double span = step.t1 - step.t0;
            for (std::size_t i = 1; i + 1 < knots[k].size(); ++i)
                between.push_back(obstacles[k].posedAt(step.t0 + knots[k][i].s * span));
        }
        for (const Obstacle& o : between) poses.push_back(&o);
        poses.push_back(&obstacles[k]);
        reach.push_back(reachOf(poses));
    }
    constexpr std::size_t kChunk = 1024;
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
    struct ChunkResult {
        std::uint64_t collisions = 0;
        std::vector<std::uint64_t> perObstacle;
        std::vector<CollisionHit> hits;
    };
    std::vector<ChunkResult> results(chunks);
    forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
        ChunkResult& local = results[begin / kChunk];
        local.perObstacle.assign(obstacles.size(), 0);
        // The broad phase, branch-free so that it vectorises: does the path's box meet a reach?
        const std::size_t count = end - begin;
        alignas(64) float pathLo[3][kChunk], pathHi[3][kChunk];
        const float* from[3] = {step.from.x + begin, step.from.y + begin, step.from.z + begin};
        const float* to[3] = {p.px.data() + begin, p.py.data() + begin, p.pz.data() + begin};
        for (int a = 0; a < 3; ++a)
            for (std::size_t k = 0; k < count; ++k) {
                pathLo[a][k] = std::min(from[a][k], to[a][k]);
                pathHi[a][k] = std::max(from[a][k], to[a][k]);
            }
        alignas(8) std::uint8_t near[kChunk + 8] = {};  // zero-padded to whole words
        for (const Reach& r : reach) {
            for (std::size_t k = 0; k < count; ++k) {
                const bool meets = (pathLo[0][k] <= r.hi[0]) & (pathHi[0][k] >= r.lo[0]) & (pathLo[1][k] <= r.hi[1]) &
                                   (pathHi[1][k] >= r.lo[1]) & (pathLo[2][k] <= r.hi[2]) & (pathHi[2][k] >= r.lo[2]);
                near[k] |= std::uint8_t(meets);
            }
        }
        for (std::size_t i = begin; i < end; ++i) {
            if ((i - begin) % 8 == 0) {
                // Most paths are near nothing: skip them eight at a time.
                std::uint64_t word;
                std::memcpy(&word, near + (i - begin), sizeof word);
                if (word == 0) {
                    i += 7;
                    continue;
                }
            }
            if (!near[i - begin]) continue;
            const float f[3] = {step.from.x[i], step.from.y[i], step.from.z[i]};
            const float e[3] = {p.px[i], p.py[i], p.pz[i]};
            const std::size_t c = i - begin;
            const float lo[3] = {pathLo[0][c], pathLo[1][c], pathLo[2][c]};
            const float hi[3] = {pathHi[0][c], pathHi[1][c], pathHi[2][c]};
            const Vec3d x0{f[0], f[1], f[2]};
            Vec3d x{e[0], e[1], e[2]};
            Vec3d v{p.vx[i], p.vy[i], p.vz[i]};
            // The first surface the path meets, over every obstacle, in each one's rest frame.
            std::optional<Entry> first;
            std::size_t met = 0;
            Vec3d restAt{0.0, 0.0, 0.0};
            for (std::size_t k = 0; k < obstacles.size(); ++k) {
                const Reach& r = reach[k];
                if (!(lo[0] <= r.hi[0] && hi[0] >= r.lo[0] && lo[1] <= r.hi[1] && hi[1] >= r.lo[1] &&
                      lo[2] <= r.hi[2] && hi[2] >= r.lo[2]))
                    continue;
                const Vec3d a = toRest(step.start[k], x0), b = toRest(obstacles[k], x), D = b - a;
                std::optional<Entry> entry;
                if (const auto* s = std::get_if<SphereObstacle>(&rest[k].shape)) {
                    entry = enterSphere(*s, a, D);
                } else if (const auto* box = std::get_if<BoxObstacle>(&rest[k].shape)) {
                    entry = enterBox(*box, a, D);
                } else if (const auto* g = std::get_if<GroundObstacle>(&rest[k].shape)) {
                    entry = enterGround(*g, a, D);
                } else if (!knots[k].empty()) {
                    entry = enterLevelSetSequence(knots[k], voxel[k], a, D);
                } else {
                    entry = enterLevelSet(rest[k], voxel[k], a, D);
                }
                if (entry && (!first || entry->s < first->s)) first = entry, met = k, restAt = a + entry->s * D;
            }
            bool hit = false;
            if (first) {
                hit = true;
                ++local.perObstacle[met];
                const double time = step.t0 + first->s * (step.t1 - step.t0);
                const Obstacle& still = obstacles[met];
                Vec3d at, normal, surface;
                surfaceAt(still, time, restAt, first->normal, at, normal, surface);
                if (hits) local.hits.push_back({i, met, at, normal, surface, time});
                if (def.response == CollisionResponse::Kill) {
                    killed[i] = 1;
                } else {
                    // Just outside the point of the surface it met, where that point is now.
                    x = fromRest(still, restAt + kSkin * first->normal);
                    if (hasVelocity) v = respond(def, v, normal, surface);
                }
            }
            // Still inside one (born there, or pushed into a neighbour): out the nearest way.
            // Twice over the obstacles: pushing out of one can push into a neighbour (a pass that
            // moved nothing leaves nothing for the next).
            bool moved = true;
            for (int pass = 0; pass < 2 && moved && !killed[i]; ++pass) {
                moved = false;
                for (std::size_t k = 0; k < obstacles.size() && !killed[i]; ++k) {
                    const Obstacle& o = obstacles[k];
                    if (!within(reach[k], x)) continue;  // beyond its reach it is surely outside
                    // Put a skin outside an analytic surface it met: outside that one by construction.
                    if (pass == 0 && first && k == met && !std::holds_alternative<LevelSetObstacle>(o.shape)) continue;
                    for (int j = 0; j < kProjections; ++j) {
                        if (!o.contains(x)) break;  // the usual answer, without the distance
                        const DistanceSample d = o.distanceAt(x);
                        if (!(d.distance < 0.0)) break;
                        if (!hit) {
                            ++local.perObstacle[k];
                            if (hits) {
                                const double gl = length(d.gradient);
                                local.hits.push_back({i, k, x, gl > 0.0 ? (1.0 / gl) * d.gradient : Vec3d{0, 0, 1},
                                                      o.velocityAt(x), step.t1});
                            }
                        }
                        hit = true, moved = true;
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
                        if (hasVelocity) v = respond(def, v, normal, o.velocityAt(x));
                    }
                }
            }
            if (!hit) continue;
            ++local.collisions;
            if (killed[i]) continue;
            p.px[i] = float(x.x), p.py[i] = float(x.y), p.pz[i] = float(x.z);
            if (hasVelocity) p.vx[i] = float(v.x), p.vy[i] = float(v.y), p.vz[i] = float(v.z);
            if (p.tracksRotation()) {
                // Contact stops a stuck leaf turning and takes friction's share of a bouncing one's spin.
                const float keep = def.response == CollisionResponse::Stick ? 0.0f : float(1.0 - def.friction);
                p.wx[i] *= keep, p.wy[i] *= keep, p.wz[i] *= keep;
            }
        }
    });
    // Chunk by chunk, in order: the totals and the hits' order do not depend on the schedule.
    std::uint64_t collisions = 0;
    for (const ChunkResult& r : results) {
        collisions += r.collisions;
        for (std::size_t k = 0; k < r.perObstacle.size(); ++k) hitsPerObstacle[k] += r.perObstacle[k];
        if (hits) hits->insert(hits->end(), r.hits.begin(), r.hits.end());
    }
    return collisions;
}

}  // namespace windfx
