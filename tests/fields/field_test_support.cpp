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

}  // namespace windfx::test
