#include "field_test_support.h"

#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

namespace windfx::test {

std::filesystem::path writeSphereLevelSet(const std::string& name, double radius, Vec3d center, double voxel)
{
    openvdb::initialize();
    const auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        float(radius), openvdb::Vec3f(float(center.x), float(center.y), float(center.z)), float(voxel), 3.0f);
    grid->setName("surface");
    const auto path = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".vdb");
    openvdb::io::File file(path.string());
    file.write(openvdb::GridCPtrVec{grid});
    file.close();
    return path;
}

void writeSphereLevelSetFile(const std::filesystem::path& path, double radius, Vec3d center, double voxel,
                             const Vec3d* velocity, double velocityVoxel)
{
    openvdb::initialize();
    const auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        float(radius), openvdb::Vec3f(float(center.x), float(center.y), float(center.z)), float(voxel), 3.0f);
    grid->setName("surface");
    openvdb::GridCPtrVec grids{grid};
    if (velocity) {
        const openvdb::Vec3s value(float(velocity->x), float(velocity->y), float(velocity->z));
        auto v = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        v->setName("v");
        v->setTransform(velocityVoxel > 0.0 ? openvdb::math::Transform::createLinearTransform(velocityVoxel)
                                            : grid->transform().copy());
        // Over the level set's band (and a voxel more), in the velocity grid's own voxels.
        const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
        const openvdb::Vec3d lo = grid->indexToWorld(box.min()), hi = grid->indexToWorld(box.max());
        const openvdb::Coord a = v->transform().worldToIndexNodeCentered(lo) - openvdb::Coord(1),
                             b = v->transform().worldToIndexNodeCentered(hi) + openvdb::Coord(1);
        v->denseFill(openvdb::CoordBBox(a, b), value, true);
        grids.push_back(v);
    }
    openvdb::io::File file(path.string());
    file.write(grids);
    file.close();
}

}  // namespace windfx::test
