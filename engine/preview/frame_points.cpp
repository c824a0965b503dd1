#include "engine/preview/frame_points.h"

#include <string>
#include <vector>

#include "engine/cache/frame_reader.h"

namespace windfx {

namespace {

// The attribute when the frame has it with the expected value type: a `Cd` of another type is
// ignored rather than misread.
const FrameAttribute* attribute(const FrameData& frame, const char* name, const char* type)
{
    const FrameAttribute* a = frame.attribute(name);
    return a && a->type == type ? a : nullptr;
}

}  // namespace

PreviewPoints readFramePoints(const std::filesystem::path& path)
{
    const std::vector<std::string> wanted{"Cd", "pscale", "orient"};
    const FrameData frame = readFrame(path, &wanted);
    const FrameAttribute* colour = attribute(frame, "Cd", "vec3s");
    const FrameAttribute* pscale = attribute(frame, "pscale", "float");
    const FrameAttribute* orient = attribute(frame, "orient", "quats");
    // Kind by group; later groups win, so a point in several is drawn by the most specific look.
    std::vector<std::pair<const FrameGroup*, PreviewKind>> kinds;
    for (const auto& [name, kind] : {std::pair{"dust", PreviewKind::Dust}, std::pair{"smoke", PreviewKind::Smoke},
                                     std::pair{"leaves", PreviewKind::Leaves}}) {
        if (const FrameGroup* g = frame.group(name)) kinds.emplace_back(g, kind);
    }
    const float white[3] = {kDefaultPreviewColour, kDefaultPreviewColour, kDefaultPreviewColour};
    PreviewPoints points;
    points.reserve(frame.count);
    for (std::size_t i = 0; i < frame.count; ++i) {
        PreviewKind kind = PreviewKind::Dust;
        for (const auto& [group, k] : kinds)
            if (group->members[i]) kind = k;
        const float* cd = colour ? &colour->values[3 * i] : white;
        points.push(frame.x[i], frame.y[i], frame.z[i], cd[0], cd[1], cd[2],
                    pscale ? pscale->values[i] : kDefaultPreviewRadius, kind);
        if (orient) {
            const float* q = &orient->values[4 * i];  // x y z w, turned to z up
            float nx, ny, nz;
            discNormal(q[3], q[0], q[1], q[2], nx, ny, nz);
            points.setNormal(points.size() - 1, nx, ny, nz);
        }
    }
    return points;
}

}  // namespace windfx
