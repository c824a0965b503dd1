#pragma once
// A picture of the wind on a plane through the domain: colour for the speed, streamlines of the
// in-plane flow with arrowheads showing its direction, obstacles' cross-sections in grey. Used
// for the pictures in docs/FIELDS.md (examples/field_slice.cpp) and by anything that previews a
// wind.
#include <string>

#include "engine/preview/png_image.h"
#include "fields/wind_field.h"

namespace windfx {

struct WindSliceOptions {
    char plane[3] = "xz";                            // the two world axes across the picture
    double at = 0.0;                                 // m, position on the third axis
    Vec3d min{-5.0, -5.0, 0.0}, max{5.0, 5.0, 5.0};  // m, the domain
    double time = 0.0;                               // s
    int width = 800;                                 // pixels
};

/// Palette: 0–199 speed from 0 to `maxSpeed` (dark blue → yellow), 200 obstacle, 201 stream, 202 arrow.
struct WindSlice {
    IndexedImage image;
    double maxSpeed;  // m/s at the top of the colour scale (98th percentile of the speed)
};

/// Throws InputError for an unknown plane.
WindSlice renderWindSlice(const WindField& wind, const WindSliceOptions& options);

}  // namespace windfx
