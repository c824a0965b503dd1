#pragma once
// An 8-bit true-colour picture in memory: rows top to bottom, three bytes (R, G, B) per pixel,
// sRGB-encoded as they will be stored. What the preview renderer makes and rgb_png.h writes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace windfx {

struct RgbImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> pixels;  // width * height * 3 bytes, row-major, top row first

    RgbImage() = default;
    RgbImage(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h * 3, 0) {}

    std::size_t offset(int x, int y) const { return (static_cast<std::size_t>(y) * width + x) * 3; }
    std::array<std::uint8_t, 3> at(int x, int y) const
    {
        const std::size_t o = offset(x, y);
        return {pixels[o], pixels[o + 1], pixels[o + 2]};
    }
};

}  // namespace windfx
