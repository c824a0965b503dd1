#pragma once
// True-colour PNG files through libpng (8 bits per channel, RGB, no alpha). The file appears
// whole or not at all: it is written under a hidden temporary name in the destination folder,
// flushed to disk and renamed, so a failure never leaves a partial picture behind.
#include <filesystem>

#include "engine/preview/rgb_image.h"

namespace windfx {

/// Writes `image` as an RGB PNG. Throws RuntimeError naming the file on any failure; the
/// temporary file is then removed and an existing file at `path` is left untouched.
void writeRgbPng(const std::filesystem::path& path, const RgbImage& image);

}  // namespace windfx
