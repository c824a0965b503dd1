#include "engine/preview/png_image.h"

#include <gtest/gtest.h>
#include <unistd.h>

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
    EXPECT_EQ(types, (std::vector<std::string>{"IHDR", "PLTE", "IDAT", "IEND"}));
    EXPECT_EQ(plte[15], 10);
    EXPECT_EQ(plte[16], 20);
    EXPECT_EQ(plte[17], 30);
    // Inflate the stored blocks and compare every scanline.
    std::vector<std::uint8_t> raw;
    std::size_t p = 2;
    for (bool last = false; !last;) {
        last = idat[p] & 1;
        ASSERT_EQ(idat[p] >> 1, 0) << "a stored block";
        const std::size_t n = idat[p + 1] | (idat[p + 2] << 8);
        raw.insert(raw.end(), idat.begin() + p + 5, idat.begin() + p + 5 + n);
        p += 5 + n;
    }
    ASSERT_EQ(raw.size(), 11u * 38u);
    for (int y = 0; y < 11; ++y) {
        EXPECT_EQ(raw[y * 38], 0);
        for (int x = 0; x < 37; ++x) ASSERT_EQ(raw[y * 38 + 1 + x], image.at(x, y)) << x << "," << y;
    }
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
