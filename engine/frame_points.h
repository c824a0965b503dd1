#pragma once
// Reads the points of one cache frame (.vdb) for a preview: P, Cd and pscale from the
// PointDataGrid named "points", the kind from the groups "smoke", "dust" and "leaves" (points in
// none of them are drawn as dust), and disc normals from `orient` when it is a `quats` attribute.
#include <filesystem>

#include "engine/preview_points.h"

namespace windfx {

/// Colour and radius of points whose frame has no Cd or pscale.
inline constexpr float kDefaultPreviewColour = 1.0f;
inline constexpr float kDefaultPreviewRadius = 0.01f;  // m

/// Throws InputError for a missing, unreadable or corrupt file, or one without a point grid
/// named "points".
PreviewPoints readFramePoints(const std::filesystem::path& path);

}  // namespace windfx
