#include "fields/obstacles.h"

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
    } else if (shape == "box") {
        BoxObstacle b;
        b.center = table.vec3("center", b.center, Range::between(-1e6, 1e6));
        b.halfSize = table.vec3("half_size", b.halfSize, Range{0.0, 1e6, true});
        obstacle.shape = b;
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
    }
    table.finish();
    return obstacle;
}

std::optional<ObstacleKernel> obstacleKernel(const Obstacle& o)
{
    ObstacleKernel k{ObstacleKernel::Shape::Ground, {0, 0, 0}, {0, 0, 0}, 1.0f / float(o.rampDistance())};
    if (const auto* s = std::get_if<SphereObstacle>(&o.shape)) {
        k.shape = ObstacleKernel::Shape::Sphere;
        k.center[0] = float(s->center.x), k.center[1] = float(s->center.y), k.center[2] = float(s->center.z);
        k.size[0] = float(s->radius);
    } else if (const auto* b = std::get_if<BoxObstacle>(&o.shape)) {
        k.shape = ObstacleKernel::Shape::Box;
        k.center[0] = float(b->center.x), k.center[1] = float(b->center.y), k.center[2] = float(b->center.z);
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
        return true;
    }
    if (const auto* b = std::get_if<BoxObstacle>(&o.shape)) {
        centre = b->center;
        halfSize = b->halfSize;
        return true;
    }
    if (const auto* l = std::get_if<LevelSetObstacle>(&o.shape)) {
        Vec3d lo, hi;
        l->surfaceBounds(lo, hi);
        centre = 0.5 * (lo + hi);
        halfSize = 0.5 * (hi - lo);
        return true;
    }
    return false;
}

DistanceSample Obstacle::distanceAt(const Vec3d& x) const
{
    ScalarJetBlock<double> d;
    std::visit(
        [&](const auto& s) {
            s.signedDistance(PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::First, d);
        },
        shape);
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
    if (rampDistance() > influence) os << " (ramp " << rampDistance() << " m, for its size)";
    return os.str();
}

}  // namespace windfx
