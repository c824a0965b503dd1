#pragma once
// Reads the points of one cache frame (.vdb) for a preview: P, Cd and pscale from the
// PointDataGrid named "points", the kind from the groups "smoke", "dust" and "leaves" (points in
// none of them are drawn as dust), and disc normals from `orient` when it is a `quats` attribute.
// A frame written y-up (file metadata up_axis = "y") is turned back into the engine's z-up world
// (up_axis.h), so it previews as the same picture as its z-up twin.
#include <filesystem>

#include "engine/preview/preview_points.h"

namespace windfx {

/// Colour and radius of points whose frame has no Cd or pscale.
inline constexpr float kDefaultPreviewColour = 1.0f;
inline constexpr float kDefaultPreviewRadius = 0.01f;  // m

/// Throws InputError for a missing, unreadable or corrupt file, one without a point grid named
/// "points", or one whose up_axis metadata is neither "z" nor "y".
PreviewPoints readFramePoints(const std::filesystem::path& path);

}  // namespace windfx
