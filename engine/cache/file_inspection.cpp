#include "engine/cache/file_inspection.h"

#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>
#include <algorithm>

#include "core/errors.h"
#include "core/vdb_file_check.h"
#include "engine/cache/frame_reader.h"
#include "engine/cache/vdb_file.h"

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
    checkVdbFile(path, {"points"});
    try {
        // Headers first (metadata, grids' metadata and transforms, no trees); the points grid is
        // then read by the frame reader, P alone.
        openvdb::io::File file(path.string());
        file.open(/*delayLoad=*/false);
        const openvdb::MetaMap::Ptr meta = file.getMetadata();
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it) {
            info.metadata.push_back({it->first, it->second->typeName(), it->second->str()});
        }
        const openvdb::GridPtrVecPtr grids = file.readAllGridMetadata();
        file.close();
        for (const openvdb::GridBase::Ptr& base : *grids) {
            GridInfo g;
            g.name = base->getName();
            g.type = base->isType<vdbp::PointDataGrid>() ? "PointDataGrid" : base->valueType() + " grid";
            g.voxelSize = base->voxelSize()[0];
            if (base->isType<vdbp::PointDataGrid>() && g.name == "points") {
                const std::vector<std::string> onlyP;
                const FrameData frame = readFrame(path, &onlyP);
                for (const FrameAttribute& a : frame.attributes) g.attributes.push_back({a.name, a.type, a.codec});
                for (const FrameGroup& group : frame.groups) g.groups.push_back(group.name);
                g.pointCount = frame.count;
                for (std::size_t i = 0; i < frame.count; ++i) {
                    const double world[3] = {frame.x[i], frame.y[i], frame.z[i]};
                    for (int k = 0; k < 3; ++k) {
                        if (!g.hasBounds || world[k] < g.boundsMin[k]) g.boundsMin[k] = world[k];
                        if (!g.hasBounds || world[k] > g.boundsMax[k]) g.boundsMax[k] = world[k];
                    }
                    g.hasBounds = true;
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
