// windfx presets: list the built-in presets, or print one as TOML to start a new preset from.
#include <cstdio>

#include "core/errors.h"
#include "core/preset_table.h"
#include "engine/cli/commands.h"
#include "engine/scene/builtin_presets.h"

namespace windfx::cli {

int presetsCommand(const PresetsOptions& options)
{
    if (options.name.empty()) {
        for (const BuiltinPreset& p : builtinPresets()) {
            std::printf("%-12s %.*s\n", std::string(p.name).c_str(), static_cast<int>(p.summary.size()),
                        p.summary.data());
        }
        return 0;
    }
    if (const BuiltinPreset* p = findBuiltinPreset(options.name)) {
        std::fwrite(p->toml.data(), 1, p->toml.size(), stdout);
        return 0;
    }
    std::vector<std::string> names;
    for (const BuiltinPreset& p : builtinPresets()) names.emplace_back(p.name);
    const std::string hint = closestMatch(options.name, names);
    throw InputError("unknown preset \"" + options.name + "\"" +
                     (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)") + "; `windfx presets` lists them");
}

}  // namespace windfx::cli
