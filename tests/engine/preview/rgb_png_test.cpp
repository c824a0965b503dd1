#include "engine/preview/rgb_png.h"

#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <cstring>
#include <fstream>

#include "core/errors.h"

namespace windfx {
namespace {

// Decodes with libpng's own reader, independently of the writer's code.
RgbImage decode(const std::filesystem::path& path)
{
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str())) {
        ADD_FAILURE() << path << ": " << png.message;
        return {};
    }
    EXPECT_EQ(png.format & PNG_FORMAT_FLAG_ALPHA, 0u) << "no alpha channel is stored";
    EXPECT_NE(png.format & PNG_FORMAT_FLAG_COLOR, 0u) << "true colour";
    png.format = PNG_FORMAT_RGB;
    RgbImage image(static_cast<int>(png.width), static_cast<int>(png.height));
    EXPECT_TRUE(png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) << png.message;
    return image;
}

std::filesystem::path scratch(const std::string& name)
{
    return std::filesystem::temp_directory_path() / ("windfx_rgb_png_" + std::to_string(::getpid()) + "_" + name);
}

TEST(RgbPng, PixelsRoundTripThroughLibpng)
{
    RgbImage image(37, 11);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const std::size_t o = image.offset(x, y);
            image.pixels[o] = static_cast<std::uint8_t>(x * 7), image.pixels[o + 1] = static_cast<std::uint8_t>(y * 23);
            image.pixels[o + 2] = static_cast<std::uint8_t>((x * y) % 256);
        }
    }
    const auto path = scratch("roundtrip.png");
    writeRgbPng(path, image);
    const RgbImage read = decode(path);
    EXPECT_EQ(read.width, 37);
    EXPECT_EQ(read.height, 11);
    EXPECT_EQ(read.at(5, 3), (std::array<std::uint8_t, 3>{35, 69, 15}));
    EXPECT_TRUE(read.pixels == image.pixels);
    std::filesystem::remove(path);
}

TEST(RgbPng, AFailedWriteLeavesNothingBehind)
{
    // A "folder" that is a file: nothing can be written under it, and nothing is left behind.
    const auto file = scratch("not_a_folder");
    std::ofstream(file) << "x";
    EXPECT_THROW(writeRgbPng(file / "a.png", RgbImage(4, 4)), RuntimeError);
    EXPECT_TRUE(std::filesystem::is_regular_file(file));
    std::filesystem::remove(file);

    // An inconsistent image is refused before any file is created, and an existing picture stays.
    const auto path = scratch("kept.png");
    writeRgbPng(path, RgbImage(3, 2));
    RgbImage broken(4, 4);
    broken.pixels.resize(5);
    EXPECT_THROW(writeRgbPng(path, broken), RuntimeError);
    EXPECT_EQ(decode(path).width, 3);
    std::filesystem::remove(path);
}

}  // namespace
}  // namespace windfx
