#include "engine/scene/builtin_presets.h"

#include <cstddef>

namespace windfx {

namespace detail {
extern const BuiltinPreset kBuiltinPresets[];
extern const std::size_t kBuiltinPresetCount;
}  // namespace detail

std::span<const BuiltinPreset> builtinPresets() { return {detail::kBuiltinPresets, detail::kBuiltinPresetCount}; }

const BuiltinPreset* findBuiltinPreset(std::string_view name)
{
    for (const BuiltinPreset& p : builtinPresets())
        if (p.name == name) return &p;
    return nullptr;
}

}  // namespace windfx
