#include "engine/preview/rgb_png.h"

#include <fcntl.h>
#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/errors.h"

namespace windfx {

namespace {

std::filesystem::path temporaryPngPath(const std::filesystem::path& path)
{
    std::string name = ".";
    name += path.filename().string();
    name += ".tmp-";
    name += std::to_string(::getpid());
    return path.parent_path() / name;
}

// libpng's simplified API reports failures in the image's message instead of longjmp-ing
// through C++ frames, which keeps the error path ordinary.
void writeTo(std::FILE* file, const RgbImage& image, const std::string& name)
{
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = static_cast<png_uint_32>(image.width);
    png.height = static_cast<png_uint_32>(image.height);
    png.format = PNG_FORMAT_RGB;
    const int ok = png_image_write_to_stdio(&png, file, /*convert_to_8bit=*/0, image.pixels.data(),
                                            /*row_stride=*/0, /*colormap=*/nullptr);
    const std::string message = png.message;
    png_image_free(&png);
    if (!ok) throw RuntimeError(name + ": cannot write the PNG: " + message);
}

}  // namespace

void writeRgbPng(const std::filesystem::path& path, const RgbImage& image)
{
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
        throw RuntimeError(path.string() + ": cannot write an empty or inconsistent image");
    }
    const std::filesystem::path temporary = temporaryPngPath(path);
    std::FILE* file = std::fopen(temporary.c_str(), "wb");
    if (!file) throw RuntimeError(path.string() + ": cannot create: " + std::strerror(errno));
    try {
        writeTo(file, image, path.string());
        // The data must be on disk before the rename makes it visible under the final name.
        if (std::fflush(file) != 0 || ::fsync(::fileno(file)) != 0) {
            throw RuntimeError(path.string() + ": write failed: " + std::strerror(errno));
        }
    } catch (...) {
        std::fclose(file);
        std::error_code ignored;
        std::filesystem::remove(temporary, ignored);
        throw;
    }
    if (std::fclose(file) != 0) {
        std::error_code ignored;
        std::filesystem::remove(temporary, ignored);
        throw RuntimeError(path.string() + ": write failed: " + std::strerror(errno));
    }
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) {
        std::filesystem::remove(temporary, ec);
        throw RuntimeError(path.string() + ": cannot rename the finished file into place: " + ec.message());
    }
}

}  // namespace windfx
