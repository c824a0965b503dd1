#include "fields/obstacles.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/errors.h"
#include "core/frame_pattern.h"
#include "core/preset_table.h"

namespace windfx {

namespace {

const LevelSetObstacle* sequenceOf(const Obstacle& o)
{
    const auto* l = std::get_if<LevelSetObstacle>(&o.shape);
    return l && l->isSequence() ? l : nullptr;
}

// A `file` whose name holds a run of '#': the frames on disk, every one from the first found to
// the last present, each shown at (f − frame_offset) / source_fps.
LevelSetSequenceDef parseSequence(const PresetTable& table, const std::string& pattern, double fps)
{
    const std::string name = std::filesystem::path(pattern).filename().string();
    if (findFrameRun(name).count != 1)
        table.fail("file", pattern + ": a sequence's file name needs exactly one run of '#' for the frame number");
    if (std::filesystem::path(pattern).parent_path().string().find('#') != std::string::npos)
        table.fail("file", pattern + ": the run of '#' must be in the file name, not a folder");
    LevelSetSequenceDef def;
    def.pattern = pattern;
    def.fps = table.number("source_fps", fps, Range{0.0, 1000.0, true});
    def.offset = table.number("frame_offset", 0.0, Range::between(-1e9, 1e9));
    const std::vector<std::int64_t> frames = framesOnDisk(pattern);
    if (frames.empty()) table.fail("file", "no file matches " + pattern + " (the run of '#' is the frame number)");
    def.first = frames.front(), def.last = frames.back();
    for (std::size_t i = 1; i < frames.size(); ++i) {
        if (frames[i] == frames[i - 1] + 1) continue;
        table.fail("file", frameFile(pattern, frames[i - 1] + 1) + ": no such file, a gap in the sequence " +
                               frameFile(pattern, def.first) + " … " + frameFile(pattern, def.last));
    }
    return def;
}

}  // namespace

Obstacle parseObstacle(const PresetTable& table, const std::string& presetDirectory, double fps)
{
    Obstacle obstacle;
    const std::string shape = table.choice("shape", "sphere", {"sphere", "box", "ground", "level_set"});
    obstacle.influence = table.number("influence", obstacle.influence, Range{0.0, 1e6, true});
    if (shape == "sphere") {
        SphereObstacle s;
        s.center = table.vec3("center", s.center, Range::between(-1e6, 1e6));
        s.radius = table.number("radius", s.radius, Range{0.0, 1e6, true});
        obstacle.shape = s;
        obstacle.motion = parseMotionTrack(table, s.center);
    } else if (shape == "box") {
        BoxObstacle b;
        b.center = table.vec3("center", b.center, Range::between(-1e6, 1e6));
        b.halfSize = table.vec3("half_size", b.halfSize, Range{0.0, 1e6, true});
        obstacle.shape = b;
        obstacle.motion = parseMotionTrack(table, b.center);
    } else if (shape == "ground") {
        GroundObstacle g;
        g.height = table.number("height", g.height, Range::between(-1e6, 1e6));
        obstacle.shape = g;
    } else {
        const std::string file = table.string("file", "");
        if (file.empty()) table.fail("file", "a level_set obstacle needs file = \"path/to/level_set.vdb\"");
        std::filesystem::path path(file);
        if (path.is_relative() && !presetDirectory.empty()) path = std::filesystem::path(presetDirectory) / path;
        std::error_code ec;
        const bool sequence = isFramePattern(path.string());
        if (!sequence && !std::filesystem::is_regular_file(path, ec))
            table.fail("file", "no such file: " + path.string());
        const std::optional<LevelSetSequenceDef> def =
            sequence ? std::optional(parseSequence(table, path.string(), fps)) : std::nullopt;
        const std::string grid = table.string("grid", "");
        try {
            obstacle.shape = def ? LevelSetObstacle(*def, grid, obstacle.influence)
                                 : LevelSetObstacle(path.string(), grid, obstacle.influence);
        } catch (const InputError& e) {
            // The loader names the .vdb file; say where in the preset it was asked for.
            table.fail(grid.empty() ? "file" : "grid", e.what());
        }
        Vec3d lo, hi;
        std::get<LevelSetObstacle>(obstacle.shape).surfaceBounds(lo, hi);
        obstacle.motion = parseMotionTrack(table, 0.5 * (lo + hi));
    }
    table.finish();
    return obstacle;
}

bool Obstacle::moves() const { return motion.moves() || sequenceOf(*this); }

double Obstacle::startTime() const
{
    if (motion.moves()) return motion.firstKey();
    if (const LevelSetObstacle* l = sequenceOf(*this))
        return (double(l->sequence()->first) - l->sequence()->offset) / l->sequence()->fps;
    return 0.0;
}

Obstacle Obstacle::posedAt(double time) const
{
    Obstacle posed = *this;
    if (!moves()) return posed;
    if (const LevelSetObstacle* l = sequenceOf(*this)) posed.shape = l->at(time);
    const RigidState state = motion.at(time);
    bool turned = false;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) turned = turned || state.R[a][b] != (a == b ? 1.0 : 0.0);
    posed.pose = ObstaclePose{state, motion.restCentre(), turned};
    return posed;
}

Vec3d Obstacle::velocityAt(const Vec3d& x) const
{
    if (!pose) return {0.0, 0.0, 0.0};
    const RigidState& s = pose->state;
    const LevelSetObstacle* l = sequenceOf(*this);
    if (!l) return s.velocityAt(x);
    // The surface's own motion in the frame the keys move, carried by them.
    return s.velocityAt(x) + s.turn(l->surfaceVelocity(s.toRest(x, pose->restCentre)));
}

RigidState Obstacle::carriedMotion() const
{
    if (!pose) return RigidState{{0.0, 0.0, 0.0}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
    const RigidState& s = pose->state;
    const LevelSetObstacle* l = sequenceOf(*this);
    if (!l) return s;
    // The fit V_f + ω_f × (x₀ − c_f) in the rest frame is, in the world, R V_f + R ω_f × (x − place(c_f)),
    // added to the keyed V + ω × (x − c); written about the solid's box centre o.
    const LevelSetObstacle::RigidFit fit = l->fitRigidMotion();
    Vec3d lo, hi;
    l->surfaceBounds(lo, hi);
    RigidState carried = s;
    carried.centre = s.place(0.5 * (lo + hi), pose->restCentre);
    const Vec3d spin = s.turn(fit.spin);
    carried.velocity = s.velocityAt(carried.centre) + s.turn(fit.velocity) +
                       cross(spin, carried.centre - s.place(fit.centre, pose->restCentre));
    carried.spin = s.spin + spin;
    return carried;
}

namespace {

// A rest-pose point where the pose puts it.
Vec3d placed(const Obstacle& o, const Vec3d& rest)
{
    return o.pose ? o.pose->state.place(rest, o.pose->restCentre) : rest;
}

}  // namespace

std::optional<ObstacleKernel> obstacleKernel(const Obstacle& o)
{
    ObstacleKernel k{ObstacleKernel::Shape::Ground, {0, 0, 0}, {0, 0, 0}, 1.0f / float(o.rampDistance())};
    if (const auto* s = std::get_if<SphereObstacle>(&o.shape)) {
        const Vec3d c = placed(o, s->center);
        k.shape = ObstacleKernel::Shape::Sphere;
        k.center[0] = float(c.x), k.center[1] = float(c.y), k.center[2] = float(c.z);
        k.size[0] = float(s->radius);
    } else if (const auto* b = std::get_if<BoxObstacle>(&o.shape)) {
        if (o.pose && o.pose->turned) return std::nullopt;  // the kernel's boxes are axis-aligned
        const Vec3d c = placed(o, b->center);
        k.shape = ObstacleKernel::Shape::Box;
        k.center[0] = float(c.x), k.center[1] = float(c.y), k.center[2] = float(c.z);
        k.size[0] = float(b->halfSize.x), k.size[1] = float(b->halfSize.y), k.size[2] = float(b->halfSize.z);
    } else if (const auto* g = std::get_if<GroundObstacle>(&o.shape)) {
        k.center[2] = float(g->height);
    } else {
        return std::nullopt;
    }
    return k;
}

namespace {

bool boxOf(const Obstacle& o, Vec3d& centre, Vec3d& halfSize, bool swept)
{
    if (const auto* s = std::get_if<SphereObstacle>(&o.shape)) {
        centre = s->center;
        halfSize = s->radius * Vec3d{1.0, 1.0, 1.0};
    } else if (const auto* b = std::get_if<BoxObstacle>(&o.shape)) {
        centre = b->center;
        halfSize = b->halfSize;
    } else if (const auto* l = std::get_if<LevelSetObstacle>(&o.shape)) {
        Vec3d lo, hi;
        swept ? l->sweptSurfaceBounds(lo, hi) : l->surfaceBounds(lo, hi);
        centre = 0.5 * (lo + hi);
        halfSize = 0.5 * (hi - lo);
    } else {
        return false;
    }
    if (!o.pose) return true;
    // The turned box's own bounding box: half extents Σ_b |R_ab| h_b.
    const Vec3d rest = halfSize;
    centre = placed(o, centre);
    if (o.pose->turned && !std::holds_alternative<SphereObstacle>(o.shape)) {
        for (int a = 0; a < 3; ++a) {
            halfSize[a] = 0.0;
            for (int b = 0; b < 3; ++b) halfSize[a] += std::abs(o.pose->state.R[a][b]) * rest[b];
        }
    }
    return true;
}

}  // namespace

bool obstacleBox(const Obstacle& o, Vec3d& centre, Vec3d& halfSize) { return boxOf(o, centre, halfSize, false); }

bool obstacleSweptBox(const Obstacle& o, Vec3d& centre, Vec3d& halfSize) { return boxOf(o, centre, halfSize, true); }

DistanceSample Obstacle::distanceAt(const Vec3d& x) const
{
    // Spheres, boxes and the ground directly (collisions ask this for every particle near one);
    // level sets through the block code.
    const Vec3d y = pose ? pose->state.toRest(x, pose->restCentre) : x;
    auto world = [&](double distance, const Vec3d& gradient) {
        return DistanceSample{distance, pose && pose->turned ? pose->state.turn(gradient) : gradient};
    };
    if (const auto* s = std::get_if<SphereObstacle>(&shape)) {
        // As SphereObstacle::signedDistance rounds it.
        const double r[3] = {y.x - s->center.x, y.y - s->center.y, y.z - s->center.z};
        const double l = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        const double safe = l > 0.0 ? l : 1.0;
        return world(l - s->radius, {r[0] / safe, r[1] / safe, r[2] / safe});
    }
    if (const auto* g = std::get_if<GroundObstacle>(&shape)) return {x.z - g->height, {0.0, 0.0, 1.0}};
    if (const auto* b = std::get_if<BoxObstacle>(&shape)) {
        double d;
        Vec3d n;
        double q[3], sign[3];
        for (int a = 0; a < 3; ++a) {
            const double c = y[a] - b->center[a];
            sign[a] = c < 0.0 ? -1.0 : 1.0;
            q[a] = std::abs(c) - b->halfSize[a];
        }
        if (q[0] > 0.0 || q[1] > 0.0 || q[2] > 0.0) {
            // The C² outside distance (obstacles.h), rounded as BoxObstacle::signedDistance does.
            double qp[3], q4 = 0.0;
            for (int a = 0; a < 3; ++a) qp[a] = q[a] > 0.0 ? q[a] : 0.0;
            for (int a = 0; a < 3; ++a) q4 += qp[a] * qp[a] * qp[a] * qp[a];
            d = std::sqrt(std::sqrt(q4));
            const double inv = 1.0 / d, inv3 = inv * inv * inv;
            for (int a = 0; a < 3; ++a) n[a] = sign[a] * qp[a] * qp[a] * qp[a] * inv3;
        } else {
            int m = 0;
            for (int a = 1; a < 3; ++a)
                if (q[a] > q[m]) m = a;
            d = q[m];
            for (int a = 0; a < 3; ++a) n[a] = a == m ? sign[a] : 0.0;
        }
        return world(d, n);
    }
    ScalarJetBlock<double> d;
    signedDistance(PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::First, d);
    return {d.value[0], {d.grad[0][0], d.grad[1][0], d.grad[2][0]}};
}

bool Obstacle::contains(const Vec3d& x) const
{
    const Vec3d y = pose ? pose->state.toRest(x, pose->restCentre) : x;
    if (const auto* s = std::get_if<SphereObstacle>(&shape)) {
        const double r[3] = {y.x - s->center.x, y.y - s->center.y, y.z - s->center.z};
        return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) - s->radius < 0.0;
    }
    if (const auto* g = std::get_if<GroundObstacle>(&shape)) return x.z - g->height < 0.0;
    if (const auto* b = std::get_if<BoxObstacle>(&shape)) {
        // distanceAt's inside branch (every q ≤ 0) gives max q; its outside one a positive or zero distance.
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside = inside && std::abs(y[a] - b->center[a]) - b->halfSize[a] < 0.0;
        return inside;
    }
    return distanceAt(x).distance < 0.0;
}

std::string Obstacle::describe() const
{
    std::ostringstream os;
    std::visit(
        [&](const auto& s) {
            using S = std::decay_t<decltype(s)>;
            if constexpr (std::is_same_v<S, SphereObstacle>) {
                os << "sphere obstacle center=" << s.center << " radius=" << s.radius << " m";
            } else if constexpr (std::is_same_v<S, BoxObstacle>) {
                os << "box obstacle center=" << s.center << " half_size=" << s.halfSize << " m";
            } else if constexpr (std::is_same_v<S, GroundObstacle>) {
                os << "ground plane z=" << s.height << " m";
            } else if (const LevelSetSequenceDef* q = s.sequence()) {
                os << "level-set sequence " << s.file() << " frames " << q->first << "–" << q->last << " at " << q->fps
                   << " fps (frame " << q->offset << " at t = 0; voxel " << s.voxelSize() << " m)";
            } else {
                os << "level-set obstacle " << s.file() << " (voxel " << s.voxelSize() << " m)";
            }
        },
        shape);
    os << " influence=" << influence << " m";
    if (motion.moves()) os << (motion.turns() ? ", moving and turning" : ", moving");
    if (rampDistance() > influence) os << " (ramp " << rampDistance() << " m, for its size)";
    return os.str();
}

}  // namespace windfx
