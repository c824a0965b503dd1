#pragma once
// How the cache stores each attribute: the OpenVDB codecs a frame's attributes may use, chosen
// by the preset's [cache] keys (scene.h) and resolved once per frame into a template in
// frame_writer.cpp. docs/CACHE.md lists each codec's measured error and size.
//
// | enum          | preset key       | names                              | attributes          |
// |---------------|------------------|------------------------------------|---------------------|
// | PositionCodec | position_codec   | fixed16 (fxpt16), fixed8, float    | P                   |
// | VectorCodec   | velocity_codec   | float (null), half (trnc)          | v, w, hitnml, hitv  |
// | ColorCodec    | color_codec      | float, half, unit8/unit16 (ufxpt)  | Cd                  |
// | ScalarCodec   | scalar_codec     | float, half                        | age, life, pscale   |
//
// `orient` has no choice: OpenVDB 10 registers no codec for `quats` but the null one; `hitpos`
// and `hittime` are always float (a half's 11 bits would lose centimetres and whole frames).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace windfx {

enum class PositionCodec {
    Fixed16,  // 16-bit fixed point inside the voxel: error ≤ voxel / (2·65535)
    Fixed8,   // 8-bit fixed point inside the voxel: error ≤ voxel / (2·255)
    Float,    // float offset from the voxel centre: error ≤ voxel · 2⁻²⁶ (its rounding)
};

enum class VectorCodec {
    Float,  // exact
    Half,   // IEEE half: relative error ≤ 2⁻¹¹, |x| must stay below 65504
};

enum class ColorCodec {
    Float,   // exact
    Half,    // IEEE half
    Unit8,   // 8-bit fixed point over [0, 1], values clamped to it: error ≤ 1/510
    Unit16,  // 16-bit fixed point over [0, 1], clamped: error ≤ 1/131070
};

enum class ScalarCodec {
    Float,  // exact
    Half,   // IEEE half
};

std::string_view codecName(PositionCodec codec);
std::string_view codecName(VectorCodec codec);
std::string_view codecName(ColorCodec codec);
std::string_view codecName(ScalarCodec codec);

std::optional<PositionCodec> positionCodecFromName(std::string_view name);
std::optional<VectorCodec> vectorCodecFromName(std::string_view name);
std::optional<ColorCodec> colorCodecFromName(std::string_view name);
std::optional<ScalarCodec> scalarCodecFromName(std::string_view name);

/// Every preset name of a codec family, in declaration order (for PresetTable::choice).
std::vector<std::string> positionCodecNames();
std::vector<std::string> vectorCodecNames();
std::vector<std::string> colorCodecNames();
std::vector<std::string> scalarCodecNames();

}  // namespace windfx
