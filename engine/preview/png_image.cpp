#include "engine/preview/png_image.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include "core/errors.h"

namespace windfx {

namespace {

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0)
{
    static const auto table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320U ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    crc = ~crc;
    for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
    return ~crc;
}

void putBigEndian(std::vector<std::uint8_t>& out, std::uint32_t v)
{
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

void writeChunk(std::ofstream& os, const char type[4], const std::vector<std::uint8_t>& data)
{
    std::vector<std::uint8_t> chunk;
    putBigEndian(chunk, static_cast<std::uint32_t>(data.size()));
    chunk.insert(chunk.end(), type, type + 4);
    chunk.insert(chunk.end(), data.begin(), data.end());
    putBigEndian(chunk, crc32(chunk.data() + 4, chunk.size() - 4));
    os.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(chunk.size()));
}

}  // namespace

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
    // Raw scanlines, each led by filter type 0, wrapped in a zlib stream of stored blocks.
    std::vector<std::uint8_t> raw;
    raw.reserve(static_cast<std::size_t>(mHeight) * (mWidth + 1));
    for (int y = 0; y < mHeight; ++y) {
        raw.push_back(0);
        raw.insert(raw.end(), mPixels.begin() + static_cast<std::ptrdiff_t>(y) * mWidth,
                   mPixels.begin() + static_cast<std::ptrdiff_t>(y + 1) * mWidth);
    }
    std::vector<std::uint8_t> z = {0x78, 0x01};
    for (std::size_t offset = 0; offset < raw.size() || offset == 0;) {
        const std::size_t n = std::min<std::size_t>(65535, raw.size() - offset);
        const bool last = offset + n == raw.size();
        z.push_back(last ? 1 : 0);
        z.push_back(static_cast<std::uint8_t>(n & 0xff)), z.push_back(static_cast<std::uint8_t>(n >> 8));
        z.push_back(static_cast<std::uint8_t>(~n & 0xff)), z.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xff));
        z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(offset),
                 raw.begin() + static_cast<std::ptrdiff_t>(offset + n));
        offset += n;
        if (last) break;
    }
    std::uint32_t a = 1, b = 0;  // Adler-32
    for (std::uint8_t v : raw) a = (a + v) % 65521, b = (b + a) % 65521;
    putBigEndian(z, (b << 16) | a);

    std::vector<std::uint8_t> header;
    putBigEndian(header, static_cast<std::uint32_t>(mWidth));
    putBigEndian(header, static_cast<std::uint32_t>(mHeight));
    header.insert(header.end(), {8, 3, 0, 0, 0});  // 8-bit, palette, deflate, adaptive filter, no interlace
    std::vector<std::uint8_t> palette;
    for (const auto& c : mPalette) palette.insert(palette.end(), c.begin(), c.end());

    // A hidden temporary beside the final file (built with a stream: GCC 12 warns falsely,
    // -Wrestrict, on "literal" + string).
    std::ostringstream name;
    name << '.' << path.filename().string() << ".tmp-" << ::getpid();
    const std::filesystem::path temporary = path.parent_path() / name.str();
    {
        std::ofstream os(temporary, std::ios::binary);
        if (!os) throw RuntimeError(path.string() + ": cannot write the image");
        const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
        os.write(reinterpret_cast<const char*>(signature), 8);
        writeChunk(os, "IHDR", header);
        writeChunk(os, "PLTE", palette);
        writeChunk(os, "IDAT", z);
        writeChunk(os, "IEND", {});
        if (!os.flush()) throw RuntimeError(path.string() + ": cannot write the image");
    }
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) throw RuntimeError(path.string() + ": cannot rename the image into place: " + ec.message());
}

}  // namespace windfx
