#include "engine/preview/point_preview.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/parallel.h"

namespace windfx {

namespace {

// Rows drawn together by one task. Fixed, so a pixel's splat list never depends on threads.
constexpr int kBandRows = 16;
constexpr double kGaussianCutoff = 9.0;  // q = (d/σ)²: beyond 3σ a splat adds nothing visible

enum class Profile : std::uint8_t { Gaussian, Disc };

// One projected splat. Array-of-structures on purpose: the pixel loop reads every field of one
// splat together, in depth order, not a column across splats.
struct Splat {
    float x = 0, y = 0, depth = 0;  // px, px, m
    // The inverse of the splat's screen covariance: q(d) = qa dx² + 2 qb dx dy + qc dy²; a disc's
    // edge is q = 1, a gaussian's alpha is exp(−q/2).
    float qa = 0, qb = 0, qc = 0;
    float extentX = 0, extentY = 0;  // px: half sizes of the box outside which the splat adds nothing
    float r = 0, g = 0, b = 0, opacity = 0;
    Profile profile = Profile::Gaussian;
    bool visible = false;
};

Vec3d normalized(Vec3d v) { return (1.0 / length(v)) * v; }

// The screen offset (px) of a small world offset δ at a point p: the projection's Jacobian.
// Orthographic it is the scale on right and −up; in perspective, with o = p − eye and depth
// d = o·f, differentiating s (o·r) / d gives s ((δ·r) d − (o·r)(δ·f)) / d².
void screenOffset(const PreviewCamera& c, Vec3d p, Vec3d delta, double& dx, double& dy)
{
    if (c.orthographic()) {
        dx = c.scale * dot(delta, c.right), dy = -c.scale * dot(delta, c.up);
        return;
    }
    const Vec3d o = p - c.eye;
    const double d = dot(o, c.forward), df = dot(delta, c.forward);
    dx = c.scale * (dot(delta, c.right) * d - dot(o, c.right) * df) / (d * d);
    dy = -c.scale * (dot(delta, c.up) * d - dot(o, c.up) * df) / (d * d);
}

// Sets the splat's shape from a screen covariance C (px²), which already includes the minimum size.
void setCovariance(Splat& s, double cxx, double cxy, double cyy, double extentInSigmas)
{
    const double det = cxx * cyy - cxy * cxy;
    s.qa = static_cast<float>(cyy / det), s.qb = static_cast<float>(-cxy / det), s.qc = static_cast<float>(cxx / det);
    s.extentX = static_cast<float>(extentInSigmas * std::sqrt(cxx) + 1.0);
    s.extentY = static_cast<float>(extentInSigmas * std::sqrt(cyy) + 1.0);
}

Splat makeSplat(const PreviewPoints& pts, std::size_t i, const PreviewCamera& camera, const PreviewStyle& style)
{
    Splat s;
    const Vec3d p{pts.x[i], pts.y[i], pts.z[i]};
    const ScreenPoint sp = camera.project(p);
    if (!std::isfinite(sp.x) || !std::isfinite(sp.y) || !std::isfinite(pts.radius[i])) return s;
    if (!camera.orthographic() && sp.depth < style.nearDepth) return s;
    s.x = static_cast<float>(sp.x), s.y = static_cast<float>(sp.y), s.depth = static_cast<float>(sp.depth);
    s.r = pts.r[i], s.g = pts.g[i], s.b = pts.b[i];
    const double radius = std::max(0.0f, pts.radius[i]) * camera.pixelsPerMetre(sp.depth);  // px
    const double m2 = double(style.minimumRadius) * style.minimumRadius;
    switch (pts.kind[i]) {
        case PreviewKind::Smoke:
        case PreviewKind::Dust: {
            const bool smoke = pts.kind[i] == PreviewKind::Smoke;
            const double sigma =
                std::max<double>(style.minimumRadius, (smoke ? style.smokeSpread : style.dustSpread) * radius);
            s.profile = Profile::Gaussian;
            s.opacity = smoke ? style.smokeOpacity : style.dustOpacity;
            setCovariance(s, sigma * sigma, 0.0, sigma * sigma, std::sqrt(kGaussianCutoff));
            break;
        }
        case PreviewKind::Leaves: {
            s.profile = Profile::Disc;
            s.opacity = 1.0f;
            const Vec3d n = pts.hasNormals() ? Vec3d{pts.nx[i], pts.ny[i], pts.nz[i]} : Vec3d{};
            if (dot(n, n) < 1e-12) {
                setCovariance(s, radius * radius + m2, 0.0, radius * radius + m2, 1.0);
                break;
            }
            // The disc is {p + R (cos θ a + sin θ b)} with a, b orthonormal across n; its image
            // under the (locally affine) projection is the ellipse A cos θ + B sin θ, whose
            // covariance is A Aᵀ + B Bᵀ. The minimum size keeps an edge-on leaf a visible line.
            const Vec3d unit = normalized(n);
            const Vec3d helper = std::abs(unit.z) < 0.9 ? Vec3d{0, 0, 1} : Vec3d{1, 0, 0};
            const Vec3d a = normalized(cross(unit, helper)), b = cross(unit, a);
            const double worldRadius = std::max(0.0f, pts.radius[i]);
            double ax, ay, bx, by;
            screenOffset(camera, p, worldRadius * a, ax, ay);
            screenOffset(camera, p, worldRadius * b, bx, by);
            setCovariance(s, ax * ax + bx * bx + m2, ax * ay + bx * by, ay * ay + by * by + m2, 1.0);
            break;
        }
    }
    s.visible = s.x + s.extentX >= 0 && s.x - s.extentX <= camera.width && s.y + s.extentY >= 0 &&
                s.y - s.extentY <= camera.height;
    return s;
}

// The plane the grid is drawn on: the ground z = 0, seen from above or in perspective; for the
// front and side views, whose line of sight lies in the ground, the upright plane through the
// picture's centre, so the grid still gives lengths and heights.
struct GridPlane {
    Vec3d normal, point;
    int axisU = 0, axisV = 1;
    bool upright = false;
};

GridPlane gridPlaneOf(const PreviewCamera& c)
{
    switch (c.view) {
        case PreviewView::Front:
            return {{0, 1, 0}, c.eye, 0, 2, true};
        case PreviewView::Side:
            return {{1, 0, 0}, c.eye, 1, 2, true};
        case PreviewView::Perspective:
        case PreviewView::Top:
            break;
    }
    return {{0, 0, 1}, {0, 0, 0}, 0, 1, false};
}

struct PlaneHit {
    double u = 0, v = 0, distance = 0;
};

bool hitPlane(const PreviewCamera& c, const GridPlane& plane, double sx, double sy, PlaneHit& hit)
{
    Vec3d origin, direction;
    c.ray(sx, sy, origin, direction);
    const double facing = dot(direction, plane.normal);
    double t = 0.0;
    if (std::abs(facing) > 1e-12) {
        t = dot(plane.point - origin, plane.normal) / facing;
    } else if (std::abs(dot(plane.point - origin, plane.normal)) > 1e-9) {
        return false;  // parallel to the plane and off it
    }
    if (!c.orthographic() && t <= 0.0) return false;
    const Vec3d at = origin + t * direction;
    hit = {at[plane.axisU], at[plane.axisV], t};
    return true;
}

// How much of a pixel a grid line covers: the pixel's distance to the nearest line of the
// given spacing, in pixels from the coordinate's footprint (m per pixel), against the line's
// half width; lines closer together than a few pixels fade out instead of turning into moiré.
double lineCoverage(double coordinate, double footprint, double spacing, double halfWidth)
{
    if (!(footprint > 0.0)) return 0.0;
    const double distance = std::abs(coordinate - spacing * std::round(coordinate / spacing)) / footprint;
    const double coverage = std::clamp(halfWidth + 0.5 - distance, 0.0, 1.0);
    const double density = std::clamp((spacing / footprint - 3.0) / 5.0, 0.0, 1.0);
    return coverage * density;
}

Vec3f mix(Vec3f a, Vec3f b, float t) { return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t}; }

// The background of one pixel: the gradient, the ground's tint and the grid lines.
Vec3f background(const PreviewCamera& c, const GridPlane& plane, const PreviewStyle& style, int i, int j)
{
    Vec3f colour = mix(style.skyTop, style.skyBottom, static_cast<float>((j + 0.5) / c.height));
    const double sx = i + 0.5, sy = j + 0.5;
    PlaneHit hit, right, down;
    if (!hitPlane(c, plane, sx, sy, hit)) return colour;
    const bool belowGround = plane.upright && hit.v < 0.0;
    if (!plane.upright || belowGround) colour = mix(colour, style.ground, style.groundTint);
    if (!hitPlane(c, plane, sx + 1.0, sy, right) || !hitPlane(c, plane, sx, sy + 1.0, down)) return colour;
    const double footprintU = std::abs(right.u - hit.u) + std::abs(down.u - hit.u);
    const double footprintV = std::abs(right.v - hit.v) + std::abs(down.v - hit.v);
    // Upright planes: no lines underground, except the ground line itself.
    if (belowGround && hit.v < -1.5 * footprintV) return colour;
    const double minor = std::max(lineCoverage(hit.u, footprintU, 1.0, 0.5), lineCoverage(hit.v, footprintV, 1.0, 0.5));
    const double major = std::max(lineCoverage(hit.u, footprintU, 5.0, 0.8), lineCoverage(hit.v, footprintV, 5.0, 0.8));
    double alpha = std::max(minor * style.gridMinorOpacity, major * style.gridMajorOpacity);
    if (!c.orthographic()) {
        const double fade = std::clamp(1.0 - hit.distance / (style.gridFade * c.focusDistance), 0.0, 1.0);
        alpha *= fade * fade;
    }
    return mix(colour, style.gridColour, static_cast<float>(alpha));
}

// Linear to sRGB-encoded bytes through a table: fast, and the same bytes on every machine.
class SrgbEncoder {
public:
    SrgbEncoder()
    {
        for (int k = 0; k < kSize; ++k) {
            const double c = k / double(kSize - 1);
            const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
            mTable[k] = static_cast<std::uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
        }
    }
    std::uint8_t operator()(float c) const
    {
        const float t = std::clamp(c, 0.0f, 1.0f);
        return mTable[static_cast<std::size_t>(t * (kSize - 1) + 0.5f)];
    }

private:
    static constexpr int kSize = 4096;
    std::array<std::uint8_t, kSize> mTable{};
};

// The pixels of rows [row0, row1) a splat's extent covers, inclusive bounds (empty when x1 < x0).
struct PixelRect {
    int x0, x1, y0, y1;
};
PixelRect coveredPixels(const Splat& s, int row0, int row1, int width)
{
    return {std::max(0, static_cast<int>(std::floor(s.x - s.extentX))),
            std::min(width - 1, static_cast<int>(std::floor(s.x + s.extentX))),
            std::max(row0, static_cast<int>(std::floor(s.y - s.extentY))),
            std::min(row1 - 1, static_cast<int>(std::floor(s.y + s.extentY)))};
}

// Adds a gaussian splat's weight exp(−q/2) to each pixel it covers: the plume's optical depth per
// unit of peak alpha, from which smoke is exposed.
void addWeight(const Splat& s, int row0, int row1, int width, std::vector<float>& band)
{
    const auto [x0, x1, y0, y1] = coveredPixels(s, row0, row1, width);
    for (int y = y0; y <= y1; ++y) {
        const float dy = y + 0.5f - s.y;
        float* row = band.data() + static_cast<std::size_t>(y - row0) * width;
        for (int x = x0; x <= x1; ++x) {
            const float dx = x + 0.5f - s.x;
            const float q = s.qa * dx * dx + 2.0f * s.qb * dx * dy + s.qc * dy * dy;
            if (q <= static_cast<float>(kGaussianCutoff)) row[x] += std::exp(-0.5f * q);
        }
    }
}

void drawSplat(const Splat& s, int row0, int row1, int width, std::vector<float>& band)
{
    const auto [x0, x1, y0, y1] = coveredPixels(s, row0, row1, width);
    for (int y = y0; y <= y1; ++y) {
        const float dy = y + 0.5f - s.y;
        float* row = band.data() + static_cast<std::size_t>(y - row0) * width * 3;
        for (int x = x0; x <= x1; ++x) {
            const float dx = x + 0.5f - s.x;
            const float q = s.qa * dx * dx + 2.0f * s.qb * dx * dy + s.qc * dy * dy;
            float alpha;
            if (s.profile == Profile::Gaussian) {
                if (q > static_cast<float>(kGaussianCutoff)) continue;
                alpha = s.opacity * std::exp(-0.5f * q);
            } else {
                // Distance to the edge q = 1 in pixels: (√q − 1) / |∇√q|, with ∇√q = Q d / √q.
                const float root = std::sqrt(q);
                const float gx = s.qa * dx + s.qb * dy, gy = s.qb * dx + s.qc * dy;
                const float gradient = std::sqrt(gx * gx + gy * gy);
                const float edge = gradient > 0.0f ? (root - 1.0f) * root / gradient : -1.0f;
                alpha = s.opacity * std::clamp(0.5f - edge, 0.0f, 1.0f);
                if (alpha <= 0.0f) continue;
            }
            float* px = row + static_cast<std::size_t>(x) * 3;
            // "Over", back to front: C ← α c + (1 − α) C.
            px[0] += alpha * (s.r - px[0]);
            px[1] += alpha * (s.g - px[1]);
            px[2] += alpha * (s.b - px[2]);
        }
    }
}

// Compositing n splats of peak alpha α and weights w_k leaves (1 − α w_1)…(1 − α w_n) ≈ exp(−α τ)
// of the background, with τ = Σ w_k. Choosing α = −ln(1 − A) / τ_p makes the pixel at the p-th
// percentile of τ reach alpha A: dense cores keep gradations instead of clipping to flat white.
void exposeSmoke(std::vector<Splat>& splats, const PreviewPoints& points,
                 const std::vector<std::vector<std::uint32_t>>& bandSplats, int width, int height,
                 const PreviewStyle& style)
{
    bool anySmoke = false;
    for (std::size_t i = 0; i < splats.size() && !anySmoke; ++i)
        anySmoke = splats[i].visible && points.kind[i] == PreviewKind::Smoke;
    if (!anySmoke) return;
    std::vector<float> depth(static_cast<std::size_t>(width) * height, 0.0f);
    forEachChunk(bandSplats.size(), 1, [&](std::size_t begin, std::size_t end) {
        std::vector<float> band;
        for (std::size_t b = begin; b < end; ++b) {
            const int row0 = static_cast<int>(b) * kBandRows, row1 = std::min(height, row0 + kBandRows);
            band.assign(static_cast<std::size_t>(row1 - row0) * width, 0.0f);
            for (std::uint32_t i : bandSplats[b])
                if (points.kind[i] == PreviewKind::Smoke) addWeight(splats[i], row0, row1, width, band);
            std::copy(band.begin(), band.end(), depth.begin() + static_cast<std::ptrdiff_t>(row0) * width);
        }
    });
    std::vector<float> covered;
    for (float t : depth)
        if (t > 0.01f) covered.push_back(t);
    if (covered.empty()) return;
    const auto k = static_cast<std::size_t>(style.smokeDensityPercentile * static_cast<float>(covered.size() - 1));
    std::nth_element(covered.begin(), covered.begin() + static_cast<std::ptrdiff_t>(k), covered.end());
    const float opacity =
        std::min(style.smokeOpacity, -std::log(1.0f - style.smokeDensityAlpha) / std::max(covered[k], 1e-6f));
    for (std::size_t i = 0; i < splats.size(); ++i)
        if (points.kind[i] == PreviewKind::Smoke) splats[i].opacity = opacity;
}

}  // namespace

RgbImage renderPreview(const PreviewPoints& points, const PreviewCamera& camera, const PreviewStyle& style)
{
    const int width = camera.width, height = camera.height;
    RgbImage image(width, height);
    const std::size_t n = points.size();

    std::vector<Splat> splats(n);
    forEachChunk(n, 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) splats[i] = makeSplat(points, i, camera, style);
    });

    // Back to front; equal depths keep the input order, so the order is total and reproducible.
    std::vector<std::uint32_t> order;
    order.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
        if (splats[i].visible) order.push_back(static_cast<std::uint32_t>(i));
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return splats[a].depth != splats[b].depth ? splats[a].depth > splats[b].depth : a < b;
    });

    // Each band of rows gets the splats that touch it, still in depth order.
    const int bands = (height + kBandRows - 1) / kBandRows;
    std::vector<std::vector<std::uint32_t>> bandSplats(static_cast<std::size_t>(bands));
    for (std::uint32_t i : order) {
        const Splat& s = splats[i];
        const int first = std::clamp(static_cast<int>(std::floor(s.y - s.extentY)), 0, height - 1) / kBandRows;
        const int last = std::clamp(static_cast<int>(std::floor(s.y + s.extentY)), 0, height - 1) / kBandRows;
        for (int band = first; band <= last; ++band) bandSplats[static_cast<std::size_t>(band)].push_back(i);
    }

    exposeSmoke(splats, points, bandSplats, width, height, style);

    const GridPlane plane = gridPlaneOf(camera);
    const SrgbEncoder encode;
    forEachChunk(static_cast<std::size_t>(bands), 1, [&](std::size_t begin, std::size_t end) {
        std::vector<float> linear;
        for (std::size_t band = begin; band < end; ++band) {
            const int row0 = static_cast<int>(band) * kBandRows, row1 = std::min(height, row0 + kBandRows);
            linear.assign(static_cast<std::size_t>(row1 - row0) * width * 3, 0.0f);
            for (int y = row0; y < row1; ++y) {
                for (int x = 0; x < width; ++x) {
                    const Vec3f c = background(camera, plane, style, x, y);
                    float* px = linear.data() + (static_cast<std::size_t>(y - row0) * width + x) * 3;
                    px[0] = c.x, px[1] = c.y, px[2] = c.z;
                }
            }
            for (std::uint32_t i : bandSplats[band]) drawSplat(splats[i], row0, row1, width, linear);
            for (std::size_t k = 0; k < linear.size(); ++k) {
                image.pixels[image.offset(0, row0) + k] = encode(linear[k]);
            }
        }
    });
    return image;
}

}  // namespace windfx
