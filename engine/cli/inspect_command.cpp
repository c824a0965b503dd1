// windfx inspect: what a cache file holds — grids, point counts, attributes with their codecs,
// groups, bounds and file metadata — as text or JSON.
#include <cstdio>

#include "engine/cli/commands.h"
#include "engine/cli/json_writer.h"
#include "engine/vdb_cache.h"

namespace windfx::cli {

namespace {

void printText(const CacheFileInfo& info)
{
    std::printf("%s (%ju bytes)\n", info.path.c_str(), info.bytes);
    std::printf("metadata:\n");
    for (const MetadataEntry& m : info.metadata) {
        std::printf("  %-16s %-8s %s\n", m.name.c_str(), m.type.c_str(), m.value.c_str());
    }
    for (const GridInfo& g : info.grids) {
        std::printf("grid \"%s\" (%s), voxel size %g m", g.name.c_str(), g.type.c_str(), g.voxelSize);
        if (g.type == "PointDataGrid") std::printf(", %ju points", static_cast<std::uintmax_t>(g.pointCount));
        std::printf("\n");
        for (const AttributeInfo& a : g.attributes) {
            std::printf("  attribute %-8s %-8s codec %s\n", a.name.c_str(), a.type.c_str(), a.codec.c_str());
        }
        for (const std::string& group : g.groups) std::printf("  group %s\n", group.c_str());
        if (g.hasBounds) {
            std::printf("  bounds (%g, %g, %g) .. (%g, %g, %g) m\n", g.boundsMin[0], g.boundsMin[1], g.boundsMin[2],
                        g.boundsMax[0], g.boundsMax[1], g.boundsMax[2]);
        }
    }
}

void printJson(const CacheFileInfo& info)
{
    JsonWriter j;
    j.beginObject().key("path").value(info.path).key("bytes").value(static_cast<std::uint64_t>(info.bytes));
    j.key("metadata").beginObject();
    for (const MetadataEntry& m : info.metadata)
        j.key(m.name).beginObject().key("type").value(m.type).key("value").value(m.value).endObject();
    j.endObject().key("grids").beginArray();
    for (const GridInfo& g : info.grids) {
        j.beginObject().key("name").value(g.name).key("type").value(g.type).key("voxel_size").value(g.voxelSize);
        j.key("points").value(g.pointCount).key("attributes").beginArray();
        for (const AttributeInfo& a : g.attributes) {
            j.beginObject().key("name").value(a.name).key("type").value(a.type).key("codec").value(a.codec).endObject();
        }
        j.endArray().key("groups").beginArray();
        for (const std::string& group : g.groups) j.value(group);
        j.endArray();
        if (g.hasBounds) {
            j.key("bounds").beginObject().key("min").beginArray();
            for (double v : g.boundsMin) j.value(v);
            j.endArray().key("max").beginArray();
            for (double v : g.boundsMax) j.value(v);
            j.endArray().endObject();
        }
        j.endObject();
    }
    j.endArray().endObject();
    std::printf("%s\n", j.str().c_str());
}

}  // namespace

int inspectCommand(const InspectOptions& options)
{
    const CacheFileInfo info = inspectCacheFile(options.file);
    options.json ? printJson(info) : printText(info);
    return 0;
}

}  // namespace windfx::cli
