#include "engine/preview/frame_points.h"

#include <openvdb/openvdb.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>

#include <memory>
#include <optional>
#include <string>

#include "core/errors.h"
#include "engine/cache/frame_writer.h"
#include "engine/cache/up_axis.h"
#include "engine/cache/vdb_file.h"
#include "engine/cache/vdb_file_check.h"

namespace windfx {

namespace vdbp = openvdb::points;

namespace {

// The attribute's position when the grid has it with the expected value type, else nothing:
// a `Cd` of another type is ignored rather than misread.
std::optional<std::size_t> attribute(const vdbp::AttributeSet::Descriptor& d, const std::string& name,
                                     const std::string& type)
{
    const std::size_t pos = d.find(name);
    if (pos == vdbp::AttributeSet::INVALID_POS || d.type(pos).first != type) return std::nullopt;
    return pos;
}

// The frame's points grid and the up axis it was written in (files without `up_axis`, from other
// tools, are taken as z-up like the engine).
struct FrameGrid {
    vdbp::PointDataGrid::Ptr grid;
    UpAxis upAxis = UpAxis::Z;
};

UpAxis upAxisOf(const openvdb::MetaMap& meta, const std::filesystem::path& path)
{
    const openvdb::Metadata::ConstPtr value = meta["up_axis"];
    if (!value) return UpAxis::Z;
    const std::string axis = value->str();
    if (axis == "z") return UpAxis::Z;
    if (axis == "y") return UpAxis::Y;
    throw InputError(path.string() + ": up_axis metadata \"" + axis + "\" is neither \"z\" nor \"y\"");
}

FrameGrid readPointsGrid(const std::filesystem::path& path)
{
    checkVdbFileIsWhole(path);
    openvdb::io::File file(path.string());
    file.open(/*delayLoad=*/false);
    if (!file.hasGrid("points")) {
        file.close();
        throw InputError(path.string() + ": no grid named \"points\" (not a windfx point cache frame)");
    }
    const openvdb::MetaMap::Ptr meta = file.getMetadata();
    const openvdb::GridBase::Ptr base = file.readGrid("points");
    file.close();
    auto grid = openvdb::gridPtrCast<vdbp::PointDataGrid>(base);
    if (!grid) throw InputError(path.string() + ": the grid \"points\" is not a PointDataGrid");
    return {grid, upAxisOf(*meta, path)};
}

// Positions and orientations are turned back from the file's up axis into the engine's z-up world,
// so a y-up frame previews as the same picture.
void appendLeaf(const vdbp::PointDataTree::LeafNodeType& leaf, const openvdb::math::Transform& xform, UpAxis axis,
                PreviewPoints& out)
{
    const vdbp::AttributeSet::Descriptor& d = leaf.attributeSet().descriptor();
    const auto P = attribute(d, "P", "vec3s");
    if (!P) return;
    const vdbp::AttributeHandle<openvdb::Vec3f> position(leaf.constAttributeArray(*P));
    std::unique_ptr<vdbp::AttributeHandle<openvdb::Vec3f>> colour;
    std::unique_ptr<vdbp::AttributeHandle<float>> pscale;
    std::unique_ptr<vdbp::AttributeHandle<openvdb::math::Quat<float>>> orient;
    if (auto pos = attribute(d, "Cd", "vec3s"))
        colour = std::make_unique<vdbp::AttributeHandle<openvdb::Vec3f>>(leaf.constAttributeArray(*pos));
    if (auto pos = attribute(d, "pscale", "float"))
        pscale = std::make_unique<vdbp::AttributeHandle<float>>(leaf.constAttributeArray(*pos));
    if (auto pos = attribute(d, "orient", "quats"))
        orient = std::make_unique<vdbp::AttributeHandle<openvdb::math::Quat<float>>>(leaf.constAttributeArray(*pos));
    // Kind by group; later groups win, so a point in several is drawn by the most specific look.
    struct KindGroup {
        const char* name;
        PreviewKind kind;
    };
    std::vector<std::pair<vdbp::GroupHandle, PreviewKind>> groups;
    for (const KindGroup& g : {KindGroup{"dust", PreviewKind::Dust}, KindGroup{"smoke", PreviewKind::Smoke},
                               KindGroup{"leaves", PreviewKind::Leaves}}) {
        if (d.hasGroup(g.name)) groups.emplace_back(leaf.groupHandle(g.name), g.kind);
    }
    for (auto idx = leaf.beginIndexOn(); idx; ++idx) {
        const openvdb::Vec3d written =
            xform.indexToWorld(idx.getCoord().asVec3d() + openvdb::Vec3d(position.get(*idx)));
        const Vec3d world = fromUpAxis(axis, Vec3d{written.x(), written.y(), written.z()});
        const openvdb::Vec3f cd = colour ? colour->get(*idx) : openvdb::Vec3f(kDefaultPreviewColour);
        PreviewKind kind = PreviewKind::Dust;
        for (const auto& [handle, k] : groups)
            if (handle.get(*idx)) kind = k;
        out.push(static_cast<float>(world.x), static_cast<float>(world.y), static_cast<float>(world.z), cd.x(), cd.y(),
                 cd.z(), pscale ? pscale->get(*idx) : kDefaultPreviewRadius, kind);
        if (orient) {
            const openvdb::math::Quat<float> stored = orient->get(*idx);
            const Quatf q = fromUpAxis(axis, Quatf{stored.w(), stored.x(), stored.y(), stored.z()});
            float nx, ny, nz;
            discNormal(q.w, q.x, q.y, q.z, nx, ny, nz);
            out.setNormal(out.size() - 1, nx, ny, nz);
        }
    }
}

}  // namespace

PreviewPoints readFramePoints(const std::filesystem::path& path)
{
    initializeOpenVdb();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": no such file");
    PreviewPoints points;
    try {
        const FrameGrid frame = readPointsGrid(path);
        const vdbp::PointDataGrid& grid = *frame.grid;
        points.reserve(static_cast<std::size_t>(vdbp::pointCount(grid.tree())));
        // Leaves in tree order: the same file always gives the same point order.
        for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf)
            appendLeaf(*leaf, grid.transform(), frame.upAxis, points);
    } catch (const openvdb::Exception& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    } catch (const std::ios_base::failure& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    }
    return points;
}

}  // namespace windfx
