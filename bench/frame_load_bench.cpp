// Issue 9: how long a frame takes to load, whole or as a sharded run's parts — what decides
// whether `mpirun` leaves merged frames or parts by default (docs/SCALING.md). A load is what a
// pipeline does with a frame: open each file, read the `points` grid fully (no delayed loading)
// and decode every P and id, as a renderer or Houdini would.
//
//   frame_load_bench REPS FILE... [-- FILE...]
//
// Each group of files (split by "--") is one frame; the groups are loaded in turn, REPS times,
// interleaved, and each group's median seconds and points per second are printed.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

double loadSeconds(const std::vector<std::string>& files, std::size_t& points, double& checksum)
{
    const auto start = std::chrono::steady_clock::now();
    points = 0;
    for (const std::string& path : files) {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/false);
        auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
        file.close();
        for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
            openvdb::points::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P"));
            openvdb::points::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
            for (auto index = leaf->beginIndexOn(); index; ++index) {
                const openvdb::Vec3d world = grid->transform().indexToWorld(index.getCoord().asVec3d() + P.get(*index));
                checksum += world.x() + double(id.get(*index) & 1);
                ++points;
            }
        }
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: frame_load_bench REPS FILE... [-- FILE...]\n");
        return 2;
    }
    openvdb::initialize();
    const int reps = std::max(1, std::atoi(argv[1]));
    std::vector<std::vector<std::string>> groups(1);
    for (int a = 2; a < argc; ++a) {
        if (std::string(argv[a]) == "--")
            groups.emplace_back();
        else
            groups.back().push_back(argv[a]);
    }
    std::vector<std::vector<double>> seconds(groups.size());
    std::vector<std::size_t> points(groups.size());
    double checksum = 0.0;
    for (int r = 0; r < reps; ++r)
        for (std::size_t g = 0; g < groups.size(); ++g)
            seconds[g].push_back(loadSeconds(groups[g], points[g], checksum));
    for (std::size_t g = 0; g < groups.size(); ++g) {
        std::sort(seconds[g].begin(), seconds[g].end());
        const double median = seconds[g][seconds[g].size() / 2];
        std::printf("group %zu: %zu file(s), %zu points, median %.4f s, %.2f M points/s (first file %s)\n", g,
                    groups[g].size(), points[g], median, points[g] / median / 1e6, groups[g].front().c_str());
    }
    std::printf("(checksum %g)\n", checksum);
    return 0;
}
