#pragma once
// A quick picture of particles: splats coloured by Cd and sized by the projected radius,
// composited back to front over a background gradient and a ground grid for scale. Each kind
// has its own look: smoke soft, faint gaussians that build up into a plume; dust small dense
// grains; leaves opaque flat discs, seen as ellipses when they carry a normal.
//
// Deterministic: the splats are sorted by depth with the point index breaking ties, and every
// pixel composites its splats in that order, whichever thread draws its band of rows; so the
// same points and camera give the same bytes at any thread count.
#include "core/vec3.h"
#include "engine/preview/preview_camera.h"
#include "engine/preview/preview_points.h"
#include "engine/preview/rgb_image.h"

namespace windfx {

/// The look of a preview. Colours are linear RGB; sizes in pixels unless noted.
struct PreviewStyle {
    // Smoke is exposed automatically: one splat's peak alpha is chosen so that the pixel at the
    // `smokeDensityPercentile` of the plume's summed splat weights reaches `smokeDensityAlpha`,
    // so a dense plume keeps its inner structure and a thin one still shows; at most smokeOpacity.
    float smokeDensityAlpha = 0.75f;
    float smokeDensityPercentile = 0.95f;
    float smokeOpacity = 0.3f;
    float smokeSpread = 2.0f;    // gaussian σ of a smoke splat / its projected radius
    float dustOpacity = 0.8f;    // peak alpha of one dust grain
    float dustSpread = 0.8f;     // gaussian σ of a dust grain / its projected radius
    float minimumRadius = 0.5f;  // px: every splat is at least about one pixel across
    float nearDepth = 0.05f;     // m: perspective splats closer to the eye are not drawn

    Vec3f skyTop{0.018f, 0.022f, 0.032f};   // background at the top of the picture
    Vec3f skyBottom{0.075f, 0.08f, 0.09f};  // and at the bottom
    Vec3f ground{0.035f, 0.033f, 0.03f};    // tint of the ground (under the horizon, below z = 0)
    float groundTint = 0.5f;                // how much of the ground colour the background takes
    Vec3f gridColour{0.5f, 0.52f, 0.55f};
    float gridMinorOpacity = 0.18f;  // 1 m lines
    float gridMajorOpacity = 0.4f;   // every 5 m
    float gridFade = 2.5f;           // perspective: the grid has faded out at this many times the focus distance
};

/// Renders `points` through `camera` into a camera.width × camera.height sRGB picture.
RgbImage renderPreview(const PreviewPoints& points, const PreviewCamera& camera, const PreviewStyle& style = {});

}  // namespace windfx
