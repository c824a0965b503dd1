#include "emitters/emitter_shape.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <type_traits>

#include "core/preset_table.h"

namespace windfx {

namespace {

Vec3d normalised(Vec3d v) { return (1.0 / length(v)) * v; }

// Two unit vectors completing the unit n to a right-handed orthonormal basis.
void basisAround(Vec3d n, Vec3d& a, Vec3d& b)
{
    const Vec3d helper = std::abs(n.x) < 0.9 ? Vec3d{1.0, 0.0, 0.0} : Vec3d{0.0, 1.0, 0.0};
    a = normalised(cross(n, helper));
    b = cross(n, a);
}

constexpr Vec3d none{0.0, 0.0, 0.0};  // the normal of a shape without one

}  // namespace

const std::vector<std::string>& emitterShapeNames()
{
    static const std::vector<std::string> names{"point", "sphere", "box", "disc", "line", "level_set"};
    return names;
}

std::string emitterShapeName(const EmitterShape& shape) { return emitterShapeNames()[shape.index()]; }

EmitterShape parseEmitterShape(const PresetTable& table, const std::string& presetDirectory)
{
    const std::string name = table.choice("shape", "sphere", emitterShapeNames());
    const Range coordinate = Range::between(-1e6, 1e6);
    if (name == "point") return PointShape{table.vec3("center", {}, coordinate)};
    if (name == "sphere") {
        SphereShape s;
        s.center = table.vec3("center", s.center, coordinate);
        s.radius = table.number("radius", s.radius, Range::above(0.0));
        s.surface = table.boolean("surface", s.surface);
        return s;
    }
    if (name == "box") {
        BoxShape s;
        s.center = table.vec3("center", s.center, coordinate);
        s.halfSize = table.vec3("half_size", s.halfSize, Range::between(0.0, 1e6));
        return s;
    }
    if (name == "disc") {
        DiscShape s;
        s.center = table.vec3("center", s.center, coordinate);
        s.radius = table.number("radius", s.radius, Range::above(0.0));
        const Vec3d n = table.vec3("normal", s.normal, coordinate);
        if (!(length(n) > 0.0)) table.fail("normal", "expected a non-zero vector");
        s.normal = normalised(n);
        return s;
    }
    if (name == "level_set") {
        const std::string file = table.string("file", "");
        if (file.empty()) table.fail("file", "a level_set emitter needs file = \"path/to/level_set.vdb\"");
        std::filesystem::path path(file);
        if (path.is_relative() && !presetDirectory.empty()) path = std::filesystem::path(presetDirectory) / path;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) table.fail("file", "no such file: " + path.string());
        const std::string grid = table.string("grid", "");
        const double offset = table.number("offset", 0.0, coordinate);
        try {
            return LevelSetShape(path.string(), grid, offset);
        } catch (const LevelSetShape::Error& e) {
            table.fail(e.key(), e.what());
        }
    }
    LineShape s;
    s.start = table.vec3("start", s.start, coordinate);
    s.end = table.vec3("end", s.end, coordinate);
    return s;
}

Vec3d shapeRestCentre(const EmitterShape& shape)
{
    return std::visit(
        [](const auto& s) -> Vec3d {
            using Shape = std::decay_t<decltype(s)>;
            if constexpr (std::is_same_v<Shape, LineShape>) {
                return 0.5 * (s.start + s.end);
            } else if constexpr (std::is_same_v<Shape, LevelSetShape>) {
                return s.boundsCentre();
            } else {
                return s.center;
            }
        },
        shape);
}

bool shapeHasNormal(const EmitterShape& shape)
{
    return std::holds_alternative<SphereShape>(shape) || std::holds_alternative<DiscShape>(shape) ||
           std::holds_alternative<LevelSetShape>(shape);
}

Vec3d uniformDirection(CounterRng& rng)
{
    const double cosTheta = rng.uniform(-1.0, 1.0);
    const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
    const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
    return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}

Vec3d directionInCone(Vec3d axis, double halfAngle, CounterRng& rng)
{
    // Solid angle is uniform in cos α: cos α uniform in [cos θ, 1], the azimuth uniform.
    const double cosAlpha = rng.uniform(std::cos(halfAngle), 1.0);
    const double sinAlpha = std::sqrt(std::max(0.0, 1.0 - cosAlpha * cosAlpha));
    const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
    Vec3d a, b;
    basisAround(axis, a, b);
    return cosAlpha * axis + (sinAlpha * std::cos(phi)) * a + (sinAlpha * std::sin(phi)) * b;
}

std::uint64_t shapeDrawCount(const EmitterShape& shape)
{
    struct Count {
        std::uint64_t operator()(const PointShape&) const { return 0; }
        std::uint64_t operator()(const SphereShape& s) const { return s.surface ? 2 : 3; }
        std::uint64_t operator()(const BoxShape&) const { return 3; }
        std::uint64_t operator()(const DiscShape&) const { return 2; }
        std::uint64_t operator()(const LineShape&) const { return 1; }
        std::uint64_t operator()(const LevelSetShape&) const { return 3; }
    };
    return std::visit(Count{}, shape);
}

ShapeSample sampleShapeWithNormal(const EmitterShape& shape, CounterRng& rng)
{
    struct Sampler {
        CounterRng& rng;
        ShapeSample operator()(const PointShape& s) const { return {s.center, none}; }
        ShapeSample operator()(const SphereShape& s) const
        {
            // Volume grows as r³: the radius is the cube root of a uniform number. The normal is
            // radial, away from the centre, inside the ball too.
            const double r = s.surface ? s.radius : s.radius * std::cbrt(rng.uniform());
            const Vec3d n = uniformDirection(rng);
            return {s.center + r * n, n};
        }
        ShapeSample operator()(const BoxShape& s) const
        {
            const double x = rng.uniform(-1.0, 1.0), y = rng.uniform(-1.0, 1.0), z = rng.uniform(-1.0, 1.0);
            return {s.center + Vec3d{x * s.halfSize.x, y * s.halfSize.y, z * s.halfSize.z}, none};
        }
        ShapeSample operator()(const DiscShape& s) const
        {
            // Area grows as r²: the radius is the square root of a uniform number.
            Vec3d a, b;
            basisAround(s.normal, a, b);
            const double r = s.radius * std::sqrt(rng.uniform()), phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
            return {s.center + (r * std::cos(phi)) * a + (r * std::sin(phi)) * b, s.normal};
        }
        ShapeSample operator()(const LineShape& s) const { return {s.start + rng.uniform() * (s.end - s.start), none}; }
        ShapeSample operator()(const LevelSetShape& s) const { return s.sample(rng); }
    };
    return std::visit(Sampler{rng}, shape);
}

}  // namespace windfx
