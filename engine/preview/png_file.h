#pragma once
// The one PNG writer: true colour (8-bit RGB) or palette (8-bit indices into up to 256 RGB
// colours) encoded by libpng's simplified API into memory, then written atomically
// (core/atomic_file.h: a hidden temporary in the destination folder, fsync, rename), so a picture
// appears whole or not at all and a failed write leaves neither a partial file nor a temporary.
#include <cstdint>
#include <filesystem>

namespace windfx {

struct PngPixels {
    int width = 0, height = 0;
    const std::uint8_t* pixels = nullptr;   // rows top to bottom: RGB triples, or palette indices
    const std::uint8_t* palette = nullptr;  // RGB triples; null for a true-colour picture
    int paletteSize = 0;                    // 1..256 entries when `palette` is given
};

/// Throws RuntimeError naming the file when the picture is empty or inconsistent (before any file
/// is created) or cannot be encoded or written (an existing file at `path` is then left as it was).
void writePngFile(const std::filesystem::path& path, const PngPixels& picture);

}  // namespace windfx
