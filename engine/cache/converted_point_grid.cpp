// The frame's point grid built whole by OpenVDB's converters (point_grids.h).
#include <openvdb/points/PointAttribute.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointGroup.h>
#include <openvdb/tools/PointIndexGrid.h>

#include <algorithm>

#include "engine/cache/point_grids.h"

namespace windfx {

namespace vdbp = openvdb::points;

double roundingShift(PositionCodec codec, double voxelSize)
{
    switch (codec) {
        case PositionCodec::Fixed16:
            return 0.5 * voxelSize / 65535.0;
        case PositionCodec::Fixed8:
            return 0.5 * voxelSize / 255.0;
        case PositionCodec::Float:
            return 0.0;
    }
    return 0.0;
}

// vdb_print lists grid metadata but not point attributes: record them, with the point count,
// as grid metadata so `vdb_print -l` shows what the grid holds.
void describePointGrid(vdbp::PointDataGrid& grid, std::size_t count, const std::string* groupNames)
{
    std::string attributes;
    if (auto leaf = grid.tree().cbeginLeaf()) {
        const vdbp::AttributeSet::Descriptor& descriptor = leaf->attributeSet().descriptor();
        std::vector<std::string> byPosition(descriptor.size());
        for (const auto& [name, pos] : descriptor.map())
            if (descriptor.type(pos) != vdbp::GroupAttributeArray::attributeType())
                byPosition[pos] = name + ":" + descriptor.type(pos).first;
        for (const std::string& a : byPosition)
            if (!a.empty()) attributes += (attributes.empty() ? "" : " ") + a;
    } else {
        attributes = "P:vec3s v:vec3s id:int64 age:float life:float pscale:float Cd:vec3s";
    }
    grid.insertMeta("point_attributes", openvdb::StringMetadata(attributes));
    grid.insertMeta("point_count", openvdb::Int64Metadata(static_cast<std::int64_t>(count)));
    if (groupNames) grid.insertMeta("point_groups", openvdb::StringMetadata(*groupNames));
}

namespace {

// Membership is given in the order the points were handed to OpenVDB: set by set.
std::string addGroups(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index,
                      const FrameNumbering& parts, const FrameGroups& groups)
{
    const std::size_t n = pointCount(parts);
    std::string names;
    auto add = [&](const std::string& name, const std::vector<short>& membership) {
        vdbp::appendGroup(grid.tree(), name);
        vdbp::setGroup(grid.tree(), index.tree(), membership, name);
        names += (names.empty() ? "" : " ") + name;
    };
    std::vector<short> membership(n);
    // Sets of one name (a kind's cohorts) make one group.
    std::vector<std::string> setNames;
    for (std::size_t s = 0; s < parts.size() && s < groups.setNames.size(); ++s)
        if (std::find(setNames.begin(), setNames.end(), groups.setNames[s]) == setNames.end())
            setNames.push_back(groups.setNames[s]);
    for (const std::string& name : setNames) {
        std::fill(membership.begin(), membership.end(), short(0));
        for (std::size_t s = 0; s < parts.size() && s < groups.setNames.size(); ++s)
            if (groups.setNames[s] == name)
                std::fill(membership.begin() + parts.begin(s), membership.begin() + parts[s].end, short(1));
        add(name, membership);
    }
    for (std::size_t e = 0; e < groups.emitterNames.size(); ++e) {
        std::size_t at = 0;
        for (const FramePart& part : parts)
            for (std::int64_t id : part.set->id) membership[at++] = emitterOfId(id) == e ? 1 : 0;
        add(groups.emitterNames[e], membership);
    }
    return names;
}

}  // namespace

vdbp::PointDataGrid::Ptr convertedPointGrid(const FrameNumbering& parts, const CacheOptions& options,
                                            const FrameGroups* groups, const openvdb::math::Transform& transform,
                                            const ColumnsWritten& read)
{
    ColumnsAnnouncer announce(read);
    const auto positions = positionsOf(parts, options.upAxis);
    const ShiftedPositions shifted(positions, roundingShift(options.positionCodec, transform.voxelSize()[0]));
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(shifted, transform);
    auto grid = withPositionArray(options.positionCodec, [&](auto* array) {
        using Codec = typename std::remove_pointer_t<decltype(array)>::Codec;
        return vdbp::createPointDataGrid<Codec, vdbp::PointDataGrid>(*index, shifted, transform);
    });
    grid->setName("points");
    announce.through(FrameColumns::Positions);
    forEachFrameAttribute(parts, options, [&](const char* name, auto* array, const auto& values, auto columns) {
        using Array = std::remove_pointer_t<decltype(array)>;
        vdbp::appendAttribute<typename Array::ValueType, typename Array::Codec>(grid->tree(), name);
        vdbp::populateAttribute(grid->tree(), index->tree(), name, values);
        if (columns) announce.through(*columns);
    });
    announce.through(FrameColumns::Hits);
    const std::string groupNames = groups ? addGroups(*grid, *index, parts, *groups) : std::string();
    describePointGrid(*grid, positions.size(), groups ? &groupNames : nullptr);
    announce.through(FrameColumns::Emitters);
    return grid;
}

}  // namespace windfx
