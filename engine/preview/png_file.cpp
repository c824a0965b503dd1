#include "engine/preview/png_file.h"

#include <png.h>

#include <cstring>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace windfx {

void writePngFile(const std::filesystem::path& path, const PngPixels& picture)
{
    const bool indexed = picture.palette != nullptr;
    if (picture.width <= 0 || picture.height <= 0 || !picture.pixels ||
        (indexed && (picture.paletteSize < 1 || picture.paletteSize > 256))) {
        throw RuntimeError(path.string() + ": cannot write an empty or inconsistent image");
    }
    // libpng's simplified API reports failures in the image's message instead of longjmp-ing
    // through C++ frames, which keeps the error path ordinary.
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = static_cast<png_uint_32>(picture.width);
    png.height = static_cast<png_uint_32>(picture.height);
    png.format = indexed ? PNG_FORMAT_RGB_COLORMAP : PNG_FORMAT_RGB;
    if (indexed) png.colormap_entries = static_cast<png_uint_32>(picture.paletteSize);
    png_alloc_size_t size = 0;
    auto encode = [&](void* memory) {
        const int ok = png_image_write_to_memory(&png, memory, &size, /*convert_to_8_bit=*/0, picture.pixels,
                                                 /*row_stride=*/0, picture.palette);
        if (!ok) {
            const std::string message = png.message;
            png_image_free(&png);
            throw RuntimeError(path.string() + ": cannot write the PNG: " + message);
        }
    };
    encode(nullptr);  // the size first
    std::vector<unsigned char> bytes(size);
    encode(bytes.data());
    png_image_free(&png);
    writeFileAtomically(path, [&](std::ostream& os) {
        os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(size));
    });
}

}  // namespace windfx
