#include "engine/preview/png_image.h"

#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include <fstream>
#include <iterator>

#include "core/errors.h"
#include "engine/preview/wind_slice.h"

namespace windfx {
namespace {

std::uint32_t bigEndian(const std::vector<std::uint8_t>& b, std::size_t at)
{
    return (std::uint32_t(b[at]) << 24) | (std::uint32_t(b[at + 1]) << 16) | (std::uint32_t(b[at + 2]) << 8) |
           b[at + 3];
}

// Bit-by-bit CRC-32 (the PNG polynomial), independent of the writer's table-driven one.
std::uint32_t referenceCrc(const std::uint8_t* data, std::size_t n)
{
    std::uint32_t crc = 0xffffffffU;
    for (std::size_t i = 0; i < n; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320U & (0U - (crc & 1U)));
    }
    return ~crc;
}

TEST(PngImage, WritesValidChunksWhosePixelsReadBack)
{
    IndexedImage image(37, 11);
    image.setColour(5, 10, 20, 30);
    for (int y = 0; y < 11; ++y)
        for (int x = 0; x < 37; ++x) image.at(x, y) = static_cast<std::uint8_t>((x * 7 + y * 3) % 256);
    const auto path = std::filesystem::temp_directory_path() / ("windfx_png_" + std::to_string(::getpid()) + ".png");
    image.writePng(path);
    std::ifstream in(path, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove(path);
    ASSERT_GT(bytes.size(), 8u);
    EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 8),
              (std::vector<std::uint8_t>{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}));
    std::vector<std::uint8_t> idat, plte;
    std::size_t at = 8;
    std::vector<std::string> types;
    while (at + 12 <= bytes.size()) {
        const std::uint32_t length = bigEndian(bytes, at);
        const std::string type(bytes.begin() + at + 4, bytes.begin() + at + 8);
        types.push_back(type);
        ASSERT_EQ(bigEndian(bytes, at + 8 + length), referenceCrc(&bytes[at + 4], length + 4)) << type;
        if (type == "IHDR") {
            EXPECT_EQ(bigEndian(bytes, at + 8), 37u);
            EXPECT_EQ(bigEndian(bytes, at + 12), 11u);
        }
        if (type == "IDAT") idat.assign(bytes.begin() + at + 8, bytes.begin() + at + 8 + length);
        if (type == "PLTE") plte.assign(bytes.begin() + at + 8, bytes.begin() + at + 8 + length);
        at += 12 + length;
    }
    ASSERT_GE(types.size(), 4u);
    EXPECT_EQ(types.front(), "IHDR");
    EXPECT_EQ(types.back(), "IEND");
    EXPECT_NE(std::find(types.begin(), types.end(), "PLTE"), types.end());
    EXPECT_NE(std::find(types.begin(), types.end(), "IDAT"), types.end());
    EXPECT_EQ(plte[15], 10);
    EXPECT_EQ(plte[16], 20);
    EXPECT_EQ(plte[17], 30);
    // libpng's own reader, as true colour: every pixel is its index's palette colour.
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    ASSERT_TRUE(png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) << png.message;
    EXPECT_NE(png.format & PNG_FORMAT_FLAG_COLORMAP, 0u) << "a palette PNG";
    png.format = PNG_FORMAT_RGB;
    std::vector<std::uint8_t> rgb(37 * 11 * 3);
    ASSERT_TRUE(png_image_finish_read(&png, nullptr, rgb.data(), 0, nullptr)) << png.message;
    for (int y = 0; y < 11; ++y) {
        for (int x = 0; x < 37; ++x) {
            const std::size_t i = image.at(x, y), o = (std::size_t(y) * 37 + x) * 3;
            ASSERT_EQ(rgb[o], plte[3 * i]) << x << "," << y;
            ASSERT_EQ(rgb[o + 1], plte[3 * i + 1]) << x << "," << y;
            ASSERT_EQ(rgb[o + 2], plte[3 * i + 2]) << x << "," << y;
        }
    }
}

TEST(PngImage, AFailedWriteLeavesNothingBehind)
{
    // A "folder" that is a file: nothing can be written under it.
    const auto file =
        std::filesystem::temp_directory_path() / ("windfx_png_not_a_folder_" + std::to_string(::getpid()));
    std::ofstream(file) << "x";
    EXPECT_THROW(IndexedImage(4, 4).writePng(file / "a.png"), RuntimeError);
    EXPECT_TRUE(std::filesystem::is_regular_file(file));
    std::filesystem::remove(file);
    EXPECT_THROW(IndexedImage(0, 4).writePng(std::filesystem::temp_directory_path() / "windfx_empty.png"),
                 RuntimeError);
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::temp_directory_path() / "windfx_empty.png"));
}

TEST(WindSlice, ObstaclesAreGreyAndTheScaleCoversTheFlowRoundThem)
{
    const WindField wind({WindTerm{UniformFlow(UniformFlowDef{{2.0, 0.0, 0.0}}), TimeWindow{}, std::nullopt}},
                         {Obstacle{SphereObstacle{{0.0, 0.0, 2.5}, 1.0}, 0.5}});
    WindSliceOptions o;
    o.width = 200;
    const WindSlice slice = renderWindSlice(wind, o);
    EXPECT_EQ(slice.image.width(), 200);
    EXPECT_EQ(slice.image.height(), 100);  // the xz extent of the default domain is 10 × 5
    // The sphere's centre pixel is grey; a far corner is the free stream's colour.
    EXPECT_EQ(slice.image.at(100, 50), 200);
    const std::uint8_t corner = slice.image.at(1, 98);
    EXPECT_LT(corner, 200);
    // The top of the colour scale is the flow speeding round the sphere: above the free 2 m/s,
    // below the (15/8)·(R/2d0)·U = 3.75 m/s the ramp gives at its surface.
    EXPECT_GT(slice.maxSpeed, 2.0);
    EXPECT_LT(slice.maxSpeed, 3.8);
    WindSliceOptions bad;
    bad.plane[0] = 'x', bad.plane[1] = 'x';
    EXPECT_THROW(renderWindSlice(wind, bad), InputError);
}

}  // namespace
}  // namespace windfx
