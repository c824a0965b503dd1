#include "fields/obstacles.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/errors.h"
#include "core/preset_table.h"

namespace windfx {

Obstacle parseObstacle(const PresetTable& table, const std::string& presetDirectory)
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
        if (!std::filesystem::is_regular_file(path, ec)) table.fail("file", "no such file: " + path.string());
        const std::string grid = table.string("grid", "");
        try {
            obstacle.shape = LevelSetObstacle(path.string(), grid, obstacle.influence);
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

Obstacle Obstacle::posedAt(double time) const
{
    Obstacle posed = *this;
    if (!moves()) return posed;
    const RigidState state = motion.at(time);
    bool turned = false;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) turned = turned || state.R[a][b] != (a == b ? 1.0 : 0.0);
    posed.pose = ObstaclePose{state, motion.restCentre(), turned};
    return posed;
}

Vec3d Obstacle::velocityAt(const Vec3d& x) const { return pose ? pose->state.velocityAt(x) : Vec3d{0.0, 0.0, 0.0}; }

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

bool obstacleBox(const Obstacle& o, Vec3d& centre, Vec3d& halfSize)
{
    if (const auto* s = std::get_if<SphereObstacle>(&o.shape)) {
        centre = s->center;
        halfSize = s->radius * Vec3d{1.0, 1.0, 1.0};
    } else if (const auto* b = std::get_if<BoxObstacle>(&o.shape)) {
        centre = b->center;
        halfSize = b->halfSize;
    } else if (const auto* l = std::get_if<LevelSetObstacle>(&o.shape)) {
        Vec3d lo, hi;
        l->surfaceBounds(lo, hi);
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

DistanceSample Obstacle::distanceAt(const Vec3d& x) const
{
    ScalarJetBlock<double> d;
    signedDistance(PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::First, d);
    return {d.value[0], {d.grad[0][0], d.grad[1][0], d.grad[2][0]}};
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
            } else {
                os << "level-set obstacle " << s.file() << " (voxel " << s.voxelSize() << " m)";
            }
        },
        shape);
    os << " influence=" << influence << " m";
    if (moves()) os << (motion.turns() ? ", moving and turning" : ", moving");
    if (rampDistance() > influence) os << " (ramp " << rampDistance() << " m, for its size)";
    return os.str();
}

}  // namespace windfx
