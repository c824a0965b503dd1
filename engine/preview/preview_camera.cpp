#include "engine/preview/preview_camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

namespace windfx {

namespace {

Vec3d normalized(Vec3d v) { return (1.0 / length(v)) * v; }

// The part of the picture the framed bounds may cover: a margin keeps splats off the edges. In
// perspective the bounds' corners reach the edges, but the particles rarely fill those corners.
constexpr double kFill = 0.85;
constexpr double kPerspectiveFill = 1.0;
// The three-quarter view: azimuth from the −y axis towards −x, and elevation above the ground.
constexpr double kAzimuthDegrees = 32.0;
constexpr double kElevationDegrees = 24.0;
constexpr double kFieldOfViewDegrees = 38.0;
// The ground around the origin that every framing includes, m: emitters usually sit there, and
// the grid then shows the effect's scale and height above the ground.
constexpr double kOriginHalfSize = 1.0;

// The k-th smallest of a column, without reordering it.
double percentile(const std::vector<float>& column, double fraction)
{
    std::vector<float> sorted(column);
    const auto k = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(sorted.size() - 1)));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    return sorted[k];
}

std::array<Vec3d, 8> corners(const PreviewBounds& b)
{
    std::array<Vec3d, 8> c;
    for (int i = 0; i < 8; ++i)
        c[i] = {(i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z};
    return c;
}

Vec3d centreOf(const PreviewBounds& b) { return 0.5 * (b.min + b.max); }

}  // namespace

std::optional<PreviewView> parsePreviewView(std::string_view name)
{
    for (PreviewView v : {PreviewView::Perspective, PreviewView::Front, PreviewView::Side, PreviewView::Top})
        if (previewViewName(v) == name) return v;
    return std::nullopt;
}

std::string_view previewViewName(PreviewView view)
{
    switch (view) {
        case PreviewView::Perspective:
            return "perspective";
        case PreviewView::Front:
            return "front";
        case PreviewView::Side:
            return "side";
        case PreviewView::Top:
            return "top";
    }
    return "perspective";
}

ScreenPoint PreviewCamera::project(Vec3d p) const
{
    const Vec3d o = p - eye;
    const double depth = dot(o, forward);
    const double s = orthographic() ? scale : scale / depth;
    return {0.5 * width + s * dot(o, right), 0.5 * height - s * dot(o, up), depth};
}

void PreviewCamera::ray(double sx, double sy, Vec3d& origin, Vec3d& direction) const
{
    const double u = sx - 0.5 * width, v = 0.5 * height - sy;
    if (orthographic()) {
        origin = eye + (u / scale) * right + (v / scale) * up;
        direction = forward;
    } else {
        origin = eye;
        direction = normalized(forward + (u / scale) * right + (v / scale) * up);
    }
}

std::string PreviewCamera::describe() const
{
    std::ostringstream os;
    os << previewViewName(view) << " camera " << width << "x" << height << " eye " << eye << " forward " << forward
       << " right " << right << " up " << up << (orthographic() ? " px/m " : " focal px ") << scale;
    return os.str();
}

PreviewCamera orthographicCamera(PreviewView view, Vec3d centre, double pixelsPerMetre, int width, int height)
{
    PreviewCamera c;
    c.view = view;
    c.eye = centre;
    c.scale = pixelsPerMetre;
    c.width = width, c.height = height;
    switch (view) {
        case PreviewView::Perspective:  // not orthographic: treated as front
        case PreviewView::Front:
            c.forward = {0, 1, 0}, c.up = {0, 0, 1};
            break;
        case PreviewView::Side:
            c.forward = {-1, 0, 0}, c.up = {0, 0, 1};
            break;
        case PreviewView::Top:
            c.forward = {0, 0, -1}, c.up = {0, 1, 0};
            break;
    }
    if (view == PreviewView::Perspective) c.view = PreviewView::Front;
    c.right = cross(c.forward, c.up);
    return c;
}

PreviewCamera perspectiveCamera(Vec3d eye, Vec3d target, double verticalFovDegrees, int width, int height)
{
    PreviewCamera c;
    c.view = PreviewView::Perspective;
    c.eye = eye;
    c.forward = normalized(target - eye);
    c.right = normalized(cross(c.forward, Vec3d{0, 0, 1}));
    c.up = cross(c.right, c.forward);
    c.scale = 0.5 * height / std::tan(0.5 * verticalFovDegrees * std::numbers::pi / 180.0);
    c.focusDistance = length(target - eye);
    c.width = width, c.height = height;
    return c;
}

PreviewBounds robustBounds(const PreviewPoints& points)
{
    PreviewBounds b{{-kOriginHalfSize, -kOriginHalfSize, 0.0}, {kOriginHalfSize, kOriginHalfSize, 0.0}};
    if (points.empty()) {
        b.max.z = 2.0 * kOriginHalfSize;  // an empty frame still shows some air above the ground
        return b;
    }
    const std::vector<float>* columns[3] = {&points.x, &points.y, &points.z};
    for (int a = 0; a < 3; ++a) {
        b.min[a] = std::min(b.min[a], percentile(*columns[a], 0.01));
        b.max[a] = std::max(b.max[a], percentile(*columns[a], 0.99));
    }
    return b;
}

PreviewCamera framePreview(const PreviewBounds& bounds, PreviewView view, int width, int height)
{
    const Vec3d target = centreOf(bounds);
    if (view != PreviewView::Perspective) {
        // Scale so that the bounds' extent across and up the picture fits its fill fraction.
        PreviewCamera c = orthographicCamera(view, target, 1.0, width, height);
        double across = 0.5, upwards = 0.5;  // m: a point-like effect is not magnified without end
        for (const Vec3d& p : corners(bounds)) {
            across = std::max(across, 2.0 * std::abs(dot(p - target, c.right)));
            upwards = std::max(upwards, 2.0 * std::abs(dot(p - target, c.up)));
        }
        c.scale = kFill * std::min(width / across, height / upwards);
        return c;
    }
    const double az = kAzimuthDegrees * std::numbers::pi / 180.0, el = kElevationDegrees * std::numbers::pi / 180.0;
    const Vec3d towardsEye{-std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el)};
    // Orientation first (at unit distance), then the distance D: a corner at offset o from the
    // target, with components (x_r, y_u, z_f) on right, up and forward, lands inside the fill
    // fraction when |x_r| / (D + z_f) ≤ fill · tan(half the horizontal field), likewise for y_u,
    // so D is the largest of |x_r| / (fill · tan) − z_f over the corners.
    PreviewCamera c = perspectiveCamera(target + towardsEye, target, kFieldOfViewDegrees, width, height);
    const double tanX = kPerspectiveFill * 0.5 * width / c.scale, tanY = kPerspectiveFill * 0.5 * height / c.scale;
    double distance = 1.0;
    for (const Vec3d& p : corners(bounds)) {
        const Vec3d o = p - target;
        const double zf = dot(o, c.forward);
        distance = std::max({distance, std::abs(dot(o, c.right)) / tanX - zf, std::abs(dot(o, c.up)) / tanY - zf});
    }
    return perspectiveCamera(target + distance * towardsEye, target, kFieldOfViewDegrees, width, height);
}

}  // namespace windfx
