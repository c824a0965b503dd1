#include "engine/preview/png_image.h"

#include "engine/preview/png_file.h"

namespace windfx {

IndexedImage::IndexedImage(int width, int height)
    : mWidth(width), mHeight(height), mPalette(256, {0, 0, 0}), mPixels(static_cast<std::size_t>(width) * height, 0)
{
}

void IndexedImage::setColour(int index, std::uint8_t r, std::uint8_t g, std::uint8_t b)
{
    mPalette.at(static_cast<std::size_t>(index)) = {r, g, b};
}

void IndexedImage::writePng(const std::filesystem::path& path) const
{
    writePngFile(
        path, PngPixels{mWidth, mHeight, mPixels.data(), mPalette.front().data(), static_cast<int>(mPalette.size())});
}

}  // namespace windfx
