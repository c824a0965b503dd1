#pragma once
// A palette (8-bit indexed) image, for the wind slices of the docs (wind_slice.h): one byte per
// pixel, written as a palette PNG by the one PNG writer (png_file.h).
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

    /// Writes the PNG atomically (png_file.h). Throws RuntimeError naming the file.
    void writePng(const std::filesystem::path& path) const;

private:
    int mWidth, mHeight;
    std::vector<std::array<std::uint8_t, 3>> mPalette;
    std::vector<std::uint8_t> mPixels;
};

}  // namespace windfx
