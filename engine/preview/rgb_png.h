#pragma once
// True-colour PNG files (8 bits per channel, RGB, no alpha) of an RgbImage, through the one PNG
// writer (png_file.h): the file appears whole or not at all.
#include <filesystem>

#include "engine/preview/rgb_image.h"

namespace windfx {

/// Writes `image` as an RGB PNG. Throws RuntimeError naming the file on any failure; the
/// temporary file is then removed and an existing file at `path` is left untouched.
void writeRgbPng(const std::filesystem::path& path, const RgbImage& image);

}  // namespace windfx
