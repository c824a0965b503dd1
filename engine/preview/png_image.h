#pragma once
// A palette (8-bit indexed) image written as PNG with no library: the pixels go into
// uncompressed ("stored") deflate blocks, which any PNG reader accepts. One byte per pixel
// keeps the files small enough for pictures in the docs without pulling in zlib or libpng.
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace windfx {

class IndexedImage {
public:
    IndexedImage(int width, int height);

    int width() const { return mWidth; }
    int height() const { return mHeight; }
    /// Sets palette entry i (up to 256 entries) to an RGB colour.
    void setColour(int index, std::uint8_t r, std::uint8_t g, std::uint8_t b);
    std::uint8_t& at(int x, int y) { return mPixels[static_cast<std::size_t>(y) * mWidth + x]; }
    std::uint8_t at(int x, int y) const { return mPixels[static_cast<std::size_t>(y) * mWidth + x]; }

    /// Writes the PNG (atomically: temporary name, then rename). Throws RuntimeError.
    void writePng(const std::filesystem::path& path) const;

private:
    int mWidth, mHeight;
    std::vector<std::array<std::uint8_t, 3>> mPalette;
    std::vector<std::uint8_t> mPixels;
};

}  // namespace windfx
