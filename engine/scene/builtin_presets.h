#pragma once
// The built-in presets: the files of examples/presets/, embedded in the binary at build time
// (cmake/EmbedPresets.cmake), so `windfx run smoke` works from any directory.
#include <span>
#include <string_view>

namespace windfx {

struct BuiltinPreset {
    std::string_view name;     // file stem, e.g. "smoke"
    std::string_view summary;  // the file's first comment line
    std::string_view toml;     // the whole file
};

std::span<const BuiltinPreset> builtinPresets();
const BuiltinPreset* findBuiltinPreset(std::string_view name);

}  // namespace windfx
