#include "engine/cache/cache_codecs.h"

#include <array>
#include <cstddef>

namespace windfx {

namespace {

// Each family's names in declaration order, so a codec's name is names[int(codec)].
constexpr std::array<std::string_view, 3> kPositionNames{"fixed16", "fixed8", "float"};
constexpr std::array<std::string_view, 2> kVectorNames{"float", "half"};
constexpr std::array<std::string_view, 4> kColorNames{"float", "half", "unit8", "unit16"};
constexpr std::array<std::string_view, 2> kScalarNames{"float", "half"};

template <class Codec, std::size_t N>
std::optional<Codec> fromName(const std::array<std::string_view, N>& names, std::string_view name)
{
    for (std::size_t i = 0; i < N; ++i)
        if (names[i] == name) return static_cast<Codec>(i);
    return std::nullopt;
}

template <std::size_t N>
std::vector<std::string> allNames(const std::array<std::string_view, N>& names)
{
    return {names.begin(), names.end()};
}

}  // namespace

std::string_view codecName(PositionCodec codec) { return kPositionNames.at(std::size_t(codec)); }
std::string_view codecName(VectorCodec codec) { return kVectorNames.at(std::size_t(codec)); }
std::string_view codecName(ColorCodec codec) { return kColorNames.at(std::size_t(codec)); }
std::string_view codecName(ScalarCodec codec) { return kScalarNames.at(std::size_t(codec)); }

std::optional<PositionCodec> positionCodecFromName(std::string_view name)
{
    return fromName<PositionCodec>(kPositionNames, name);
}
std::optional<VectorCodec> vectorCodecFromName(std::string_view name)
{
    return fromName<VectorCodec>(kVectorNames, name);
}
std::optional<ColorCodec> colorCodecFromName(std::string_view name) { return fromName<ColorCodec>(kColorNames, name); }
std::optional<ScalarCodec> scalarCodecFromName(std::string_view name)
{
    return fromName<ScalarCodec>(kScalarNames, name);
}

std::vector<std::string> positionCodecNames() { return allNames(kPositionNames); }
std::vector<std::string> vectorCodecNames() { return allNames(kVectorNames); }
std::vector<std::string> colorCodecNames() { return allNames(kColorNames); }
std::vector<std::string> scalarCodecNames() { return allNames(kScalarNames); }

}  // namespace windfx
