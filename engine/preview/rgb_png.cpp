#include "engine/preview/rgb_png.h"

#include "core/errors.h"
#include "engine/preview/png_file.h"

namespace windfx {

void writeRgbPng(const std::filesystem::path& path, const RgbImage& image)
{
    if (image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * 3)
        throw RuntimeError(path.string() + ": cannot write an empty or inconsistent image");
    writePngFile(path, PngPixels{image.width, image.height, image.pixels.data(), nullptr, 0});
}

}  // namespace windfx
