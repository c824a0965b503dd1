#include "engine/cache/file_inspection.h"

#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>
#include <algorithm>

#include "core/errors.h"
#include "engine/cache/vdb_file.h"
#include "engine/cache/vdb_file_check.h"

namespace windfx {

namespace vdbp = openvdb::points;

CacheFileInfo inspectCacheFile(const std::filesystem::path& path)
{
    initializeOpenVdb();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": no such file");
    CacheFileInfo info;
    info.path = path.string();
    info.bytes = std::filesystem::file_size(path, ec);
    checkVdbFileIsWhole(path);
    try {
        openvdb::io::File file(path.string());
        file.open(/*delayLoad=*/false);
        const openvdb::MetaMap::Ptr meta = file.getMetadata();
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it) {
            info.metadata.push_back({it->first, it->second->typeName(), it->second->str()});
        }
        const openvdb::GridPtrVecPtr grids = file.getGrids();
        file.close();
        for (const openvdb::GridBase::Ptr& base : *grids) {
            GridInfo g;
            g.name = base->getName();
            g.type = base->isType<vdbp::PointDataGrid>() ? "PointDataGrid" : base->valueType() + " grid";
            g.voxelSize = base->voxelSize()[0];
            if (auto points = openvdb::gridPtrCast<vdbp::PointDataGrid>(base)) {
                auto leaf = points->tree().cbeginLeaf();
                if (leaf) {
                    const vdbp::AttributeSet::Descriptor& descriptor = leaf->attributeSet().descriptor();
                    for (const auto& [name, pos] : descriptor.map()) {
                        const openvdb::NamePair& type = descriptor.type(pos);
                        g.attributes.push_back({name, type.first, type.second});
                    }
                    std::sort(g.attributes.begin(), g.attributes.end(),
                              [&](const AttributeInfo& a, const AttributeInfo& b) {
                                  return descriptor.find(a.name) < descriptor.find(b.name);
                              });
                    for (const auto& [name, offset] : descriptor.groupMap()) g.groups.push_back(name);
                }
                const openvdb::math::Transform& xform = points->transform();
                for (auto l = points->tree().cbeginLeaf(); l; ++l) {
                    const vdbp::AttributeHandle<openvdb::Vec3f> handle(l->constAttributeArray("P"));
                    for (auto idx = l->beginIndexOn(); idx; ++idx) {
                        const openvdb::Vec3d world =
                            xform.indexToWorld(idx.getCoord().asVec3d() + openvdb::Vec3d(handle.get(*idx)));
                        for (int a = 0; a < 3; ++a) {
                            if (!g.hasBounds || world[a] < g.boundsMin[a]) g.boundsMin[a] = world[a];
                            if (!g.hasBounds || world[a] > g.boundsMax[a]) g.boundsMax[a] = world[a];
                        }
                        g.hasBounds = true;
                        ++g.pointCount;
                    }
                }
            }
            info.grids.push_back(std::move(g));
        }
    } catch (const openvdb::Exception& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    } catch (const std::ios_base::failure& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    }
    return info;
}

}  // namespace windfx
