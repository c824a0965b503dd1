#pragma once
// The cameras of `windfx preview`: a perspective three-quarter view or an orthographic front,
// side or top view, and the auto-framing that points one at a set of particles. World units
// are metres, z up. Screen coordinates are pixels: x to the right, y down, pixel (i, j) covers
// [i, i + 1) × [j, j + 1), so its centre is (i + 0.5, j + 0.5).
#include <optional>
#include <string>
#include <string_view>

#include "core/vec3.h"
#include "engine/preview/preview_points.h"

namespace windfx {

enum class PreviewView {
    Perspective,  // from a raised point in front and to the left, looking at the particles
    Front,        // orthographic, looking along +y (x to the right, z up)
    Side,         // orthographic, looking along −x (y to the right, z up)
    Top,          // orthographic, looking down −z (x to the right, y up)
};

std::optional<PreviewView> parsePreviewView(std::string_view name);
std::string_view previewViewName(PreviewView view);

struct ScreenPoint {
    double x = 0.0, y = 0.0;  // px
    double depth = 0.0;       // m along the viewing direction; larger is farther
};

struct PreviewCamera {
    PreviewView view = PreviewView::Perspective;
    Vec3d eye;                   // perspective: the eye; orthographic: the world point at the picture's centre
    Vec3d forward, right, up;    // orthonormal, world; forward is the viewing direction
    double scale = 1.0;          // perspective: focal length in px; orthographic: px per metre
    double focusDistance = 1.0;  // m from the eye to the point looked at (perspective)
    int width = 960, height = 540;

    bool orthographic() const { return view != PreviewView::Perspective; }
    ScreenPoint project(Vec3d p) const;
    /// Pixels per metre for a length facing the camera at `depth`.
    double pixelsPerMetre(double depth) const { return orthographic() ? scale : scale / depth; }
    /// The ray through screen point (sx, sy): its origin and unit direction.
    void ray(double sx, double sy, Vec3d& origin, Vec3d& direction) const;
    /// One line, for test failures and debugging.
    std::string describe() const;
};

/// An orthographic `view` (not Perspective) centred on `centre`.
PreviewCamera orthographicCamera(PreviewView view, Vec3d centre, double pixelsPerMetre, int width, int height);

/// A perspective camera at `eye` looking at `target` with z up; `verticalFovDegrees` spans the
/// picture's height.
PreviewCamera perspectiveCamera(Vec3d eye, Vec3d target, double verticalFovDegrees, int width, int height);

/// The region a preview frames: the 1st–99th percentiles of the points on each axis (a few
/// strays do not shrink the effect), united with the ground around the origin.
struct PreviewBounds {
    Vec3d min, max;
};
PreviewBounds robustBounds(const PreviewPoints& points);

/// A camera of the given view that makes `bounds` fill most of the picture.
PreviewCamera framePreview(const PreviewBounds& bounds, PreviewView view, int width, int height);

}  // namespace windfx
