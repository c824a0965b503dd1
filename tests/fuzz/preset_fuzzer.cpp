// libFuzzer target for the preset parser and validator (built by the `fuzz` CMake preset with
// clang; run by scripts/fuzz-presets.sh). An input that breaks the contract of
// preset_input_check.h aborts, so libFuzzer keeps it as a crash; sanitizers catch the rest.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "tests/fuzz/preset_input_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view input(reinterpret_cast<const char*>(data), size);
    if (const auto violation = windfx::fuzz::checkPresetInput(input).violation) {
        std::fprintf(stderr, "preset contract broken: %s\n", violation->c_str());
        std::abort();
    }
    return 0;
}
