#include "engine/cache/density_grid.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/parallel.h"
#include "engine/cache/density_grid_vdb.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

// n particles uniform in the box [lo, hi], pscale uniform in [r0, r1], from a fixed seed.
ParticleSet particlesInBox(std::size_t n, Vec3d lo, Vec3d hi, float r0, float r1, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    ParticleSet p;
    p.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        p.px[i] = float(lo.x + (hi.x - lo.x) * unit(rng));
        p.py[i] = float(lo.y + (hi.y - lo.y) * unit(rng));
        p.pz[i] = float(lo.z + (hi.z - lo.z) * unit(rng));
        p.pscale[i] = float(r0 + (r1 - r0) * unit(rng));
        p.id[i] = std::int64_t(i);
    }
    return p;
}

// The mass the header defines, written out again here: a sphere of radius pscale at density_scale.
double sphereMass(const ParticleSet& p, double scale)
{
    double m = 0.0;
    for (float r : p.pscale) m += scale * 4.0 / 3.0 * std::numbers::pi * double(r) * r * r;
    return m;
}

struct Moments {
    double mass = 0.0;             // Σ ρ h³
    openvdb::Vec3d centroid{0.0};  // Σ ρ x / Σ ρ, world
    double minValue = 0.0, maxValue = 0.0;
    bool finite = true;
};

Moments momentsOf(const openvdb::FloatGrid& grid)
{
    Moments m;
    const double h = grid.voxelSize()[0];
    double sum = 0.0;
    openvdb::Vec3d first(0.0);
    bool any = false;
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const double v = *it;
        m.finite = m.finite && std::isfinite(v);
        if (!any || v < m.minValue) m.minValue = v;
        if (!any || v > m.maxValue) m.maxValue = v;
        any = true;
        sum += v;
        first += v * grid.indexToWorld(it.getCoord());
    }
    m.mass = sum * h * h * h;
    if (sum > 0.0) m.centroid = first / sum;
    return m;
}

CacheOptions withVoxel(double h)
{
    CacheOptions o;
    o.densityVoxelSize = h;
    return o;
}

TEST(DensityGrid, IsAFogVolumeNamedDensityHoldingEveryParticlesMass)
{
    const ParticleSet smoke = particlesInBox(3000, {-1, -0.5, 0}, {1, 0.5, 1}, 0.01f, 0.05f, 11);
    CacheOptions o = withVoxel(0.02);
    o.densityScale = 2.5;
    const auto grid = densityGrid({{&smoke, ParticleKind::Smoke}}, o);
    EXPECT_EQ(grid->getName(), "density");
    EXPECT_EQ(grid->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(grid->background(), 0.0f);
    EXPECT_DOUBLE_EQ(grid->voxelSize()[0], 0.02);
    EXPECT_EQ(grid->metaValue<std::int64_t>("point_count"), 3000);
    const Moments m = momentsOf(*grid);
    EXPECT_TRUE(m.finite);
    EXPECT_GT(m.minValue, 0.0);  // active voxels are the splats' interiors
    const double expected = sphereMass(smoke, 2.5);
    EXPECT_NEAR(m.mass, expected, 2e-5 * expected);
    // Uniform particles in a box: the density's centroid is the box's, to sampling noise.
    EXPECT_NEAR(m.centroid.x(), 0.0, 0.05);
    EXPECT_NEAR(m.centroid.y(), 0.0, 0.03);
    EXPECT_NEAR(m.centroid.z(), 0.5, 0.03);
}

// The integral does not depend on the voxel size (or on where a particle sits in its voxel):
// each splat is normalised over the voxel centres it touches.
TEST(DensityGrid, TheIntegralIsTheSameAtEveryVoxelSize)
{
    const ParticleSet smoke = particlesInBox(500, {0, 0, 0}, {1, 1, 1}, 0.02f, 0.03f, 5);
    const double expected = sphereMass(smoke, 1.0);
    for (double h : {0.005, 0.013, 0.04, 0.1, 0.0 /*automatic*/}) {
        const auto grid = densityGrid({{&smoke, ParticleKind::Smoke}}, withVoxel(h));
        EXPECT_NEAR(momentsOf(*grid).mass, expected, 2e-5 * expected) << "voxel size " << h;
    }
}

// One particle: a cone of radius max(2 pscale, 2h) centred on it, peak at the centre.
TEST(DensityGrid, OneParticleIsAConeOfTwicePscale)
{
    ParticleSet p;
    p.resize(1);
    p.px[0] = 0.3f, p.py[0] = -0.2f, p.pz[0] = 1.0f, p.pscale[0] = 0.1f;
    const double h = 0.02, radius = 0.2;
    const auto grid = densityGrid({{&p, ParticleKind::Smoke}}, withVoxel(h));
    const openvdb::Vec3d centre(0.3f, -0.2f, 1.0f);
    auto coneHeight = [&](const openvdb::Coord& c) {
        const double d = (grid->indexToWorld(c) - centre).length();
        return grid->tree().getValue(c) / (1.0 - d / radius);
    };
    const double reference = coneHeight(openvdb::Coord(15, -10, 50));  // the voxel at the particle
    double peak = 0.0, farthest = 0.0;
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        const double d = (grid->indexToWorld(it.getCoord()) - centre).length();
        farthest = std::max(farthest, d);
        peak = std::max(peak, double(*it));
        // The cone: value ∝ 1 − d/R, so value / (1 − d/R) is the same everywhere.
        if (d < 0.9 * radius) {
            ASSERT_NEAR(coneHeight(it.getCoord()), reference, 1e-4 * reference) << it.getCoord();
        }
    }
    EXPECT_LT(farthest, radius);
    EXPECT_GT(farthest, radius - 1.5 * h);
    // The voxel centres inside the sphere of radius R: about (4/3)π(R/h)³ = 4189 of them (4139
    // lattice points for a sphere centred on one).
    EXPECT_NEAR(double(grid->activeVoxelCount()), 4.0 / 3.0 * std::numbers::pi * 1000.0, 0.02 * 4189.0);
    // Continuous cone of mass m: peak m / (π R³ / 3).
    const double mass = 4.0 / 3.0 * std::numbers::pi * 1e-3;
    EXPECT_NEAR(peak, mass / (std::numbers::pi * radius * radius * radius / 3.0), 0.02 * peak);
}

// Small particles are spread over at least two voxels, never dropped or collapsed to one voxel.
TEST(DensityGrid, SplatsAreAtLeastTwoVoxelsWide)
{
    ParticleSet p;
    p.resize(1);
    p.pscale[0] = 0.001f;
    const auto grid = densityGrid({{&p, ParticleKind::Smoke}}, withVoxel(0.1));
    EXPECT_GT(grid->activeVoxelCount(), 20u);  // the 33 voxel centres inside a sphere of 2 voxels
    EXPECT_NEAR(momentsOf(*grid).mass, sphereMass(p, 1.0), 1e-5 * sphereMass(p, 1.0));
}

TEST(DensityGrid, KindsCountByTheirWeightAndLeavesNever)
{
    const ParticleSet smoke = particlesInBox(800, {0, 0, 0}, {1, 1, 1}, 0.02f, 0.04f, 1);
    const ParticleSet dust = particlesInBox(600, {2, 0, 0}, {3, 1, 1}, 0.01f, 0.03f, 2);
    const ParticleSet leaves = particlesInBox(400, {0, 2, 0}, {1, 3, 1}, 0.05f, 0.08f, 3);
    CacheOptions o = withVoxel(0.03);
    o.densityDustWeight = 0.5;
    const std::vector<DensitySource> all = {
        {&smoke, ParticleKind::Smoke}, {&dust, ParticleKind::Dust}, {&leaves, ParticleKind::Leaves}};
    const auto grid = densityGrid(all, o);
    const double expected = sphereMass(smoke, 1.0) + 0.5 * sphereMass(dust, 1.0);
    EXPECT_NEAR(momentsOf(*grid).mass, expected, 2e-5 * expected);
    EXPECT_EQ(grid->metaValue<std::int64_t>("point_count"), 1400);
    // Nothing where the leaves are.
    const openvdb::CoordBBox leafBox(grid->transform().worldToIndexCellCentered({0, 2, 0}),
                                     grid->transform().worldToIndexCellCentered({1, 3, 1}));
    for (auto it = grid->cbeginValueOn(); it; ++it) ASSERT_FALSE(leafBox.isInside(it.getCoord())) << it.getCoord();

    const auto leavesOnly = densityGrid({{&leaves, ParticleKind::Leaves}}, o);
    EXPECT_EQ(leavesOnly->activeVoxelCount(), 0u);
    EXPECT_EQ(leavesOnly->metaValue<std::int64_t>("point_count"), 0);
    EXPECT_EQ(leavesOnly->getGridClass(), openvdb::GRID_FOG_VOLUME);

    o.densityDustWeight = 0.0;
    const auto noDust = densityGrid({{&dust, ParticleKind::Dust}}, o);
    EXPECT_EQ(noDust->activeVoxelCount(), 0u);
    EXPECT_EQ(densityParticleMass(ParticleKind::Leaves, 0.1, o), 0.0);
    EXPECT_EQ(densityParticleMass(ParticleKind::Dust, 0.1, o), 0.0);
    EXPECT_NEAR(densityParticleMass(ParticleKind::Smoke, 0.1, o), 4.0 / 3.0 * std::numbers::pi * 1e-3, 1e-15);
}

// y-up rasterises the turned positions, (x, y, z) → (x, z, −y): the turn maps the z-up lattice
// onto the y-up one, so the y-up grid is the z-up grid turned, voxel by voxel.
TEST(DensityGrid, YUpIsTheZUpGridTurned)
{
    const ParticleSet smoke = particlesInBox(2000, {-1, 1, 0}, {2, 2, 3}, 0.01f, 0.04f, 9);
    CacheOptions o;  // automatic voxel size: the same in both frames
    const auto zUp = densityGrid({{&smoke, ParticleKind::Smoke}}, o);
    o.upAxis = UpAxis::Y;
    const auto yUp = densityGrid({{&smoke, ParticleKind::Smoke}}, o);
    ASSERT_EQ(zUp->voxelSize(), yUp->voxelSize());
    const Moments mz = momentsOf(*zUp), my = momentsOf(*yUp);
    EXPECT_NEAR(my.mass, mz.mass, 1e-6 * mz.mass);
    const Vec3d turned = toUpAxis(UpAxis::Y, Vec3d{mz.centroid.x(), mz.centroid.y(), mz.centroid.z()});
    EXPECT_NEAR(my.centroid.x(), turned.x, 1e-5);
    EXPECT_NEAR(my.centroid.y(), turned.y, 1e-5);
    EXPECT_NEAR(my.centroid.z(), turned.z, 1e-5);
    EXPECT_NEAR(my.centroid.y(), 1.5, 0.05);  // the height is y now
    EXPECT_NEAR(my.centroid.z(), -1.5, 0.05);
    ASSERT_EQ(zUp->activeVoxelCount(), yUp->activeVoxelCount());
    auto acc = yUp->getConstAccessor();
    for (auto it = zUp->cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord(), t(c.x(), c.z(), -c.y());
        ASSERT_TRUE(acc.isValueOn(t)) << c;
        ASSERT_NEAR(acc.getValue(t), *it, 1e-6f * *it) << c;
    }
}

// Groups are fixed, rasterised serially and summed in order: the same grid on any thread count.
TEST(DensityGrid, IsTheSameOnOneTwoAndSevenThreads)
{
    const ParticleSet smoke = particlesInBox(50000, {0, 0, 0}, {4, 2, 2}, 0.01f, 0.03f, 21);
    const std::vector<DensitySource> sources = {{&smoke, ParticleKind::Smoke}};
    openvdb::FloatGrid::Ptr serial;
    {
        SerialScope scope;
        serial = densityGrid(sources, CacheOptions{});
    }
    for (int threads : {1, 2, 7}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        const auto grid = densityGrid(sources, CacheOptions{});
        ASSERT_EQ(grid->activeVoxelCount(), serial->activeVoxelCount()) << threads << " threads";
        auto acc = grid->getConstAccessor();
        std::size_t differing = 0;
        for (auto it = serial->cbeginValueOn(); it; ++it) differing += acc.getValue(it.getCoord()) != *it;
        EXPECT_EQ(differing, 0u) << threads << " threads";
    }
}

TEST(DensityGrid, TheAutomaticVoxelSizeFollowsPscaleOrTheExtent)
{
    // Small particles spread over 10 m: the extent decides, 10 m / 256 between the percentiles.
    const ParticleSet spread = particlesInBox(4000, {0, 0, 0}, {10, 1, 1}, 0.001f, 0.001f, 4);
    EXPECT_NEAR(densityVoxelSize({{&spread, ParticleKind::Smoke}}, CacheOptions{}), 0.98 * 10.0 / 256.0, 0.002);
    // Big particles in a small box: the median pscale decides.
    const ParticleSet big = particlesInBox(4001, {0, 0, 0}, {1, 1, 1}, 0.05f, 0.15f, 4);
    std::vector<float> sorted(big.pscale.begin(), big.pscale.end());
    std::nth_element(sorted.begin(), sorted.begin() + 2000, sorted.end());
    EXPECT_DOUBLE_EQ(densityVoxelSize({{&big, ParticleKind::Smoke}}, CacheOptions{}), sorted[2000]);
    // A given size wins; nothing to rasterise gives 1 m.
    EXPECT_EQ(densityVoxelSize({{&big, ParticleKind::Smoke}}, withVoxel(0.3)), 0.3);
    EXPECT_EQ(densityVoxelSize({{&big, ParticleKind::Leaves}}, CacheOptions{}), 1.0);
    EXPECT_EQ(densityVoxelSize({}, CacheOptions{}), 1.0);
}

TEST(DensityGrid, RefusesAVoxelSizeFarBelowTheParticles)
{
    const ParticleSet big = particlesInBox(1000, {0, 0, 0}, {1, 1, 1}, 0.5f, 0.5f, 4);
    try {
        densityGrid({{&big, ParticleKind::Smoke}}, withVoxel(0.001));
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("density_voxel_size"), std::string::npos) << e.what();
    }
}

TEST(DensityGrid, SkipsParticlesWithoutSizeOrPosition)
{
    ParticleSet p = particlesInBox(4, {0, 0, 0}, {1, 1, 1}, 0.05f, 0.05f, 6);
    p.pscale[1] = 0.0f;
    p.px[2] = std::numeric_limits<float>::quiet_NaN();
    const auto grid = densityGrid({{&p, ParticleKind::Smoke}}, withVoxel(0.02));
    EXPECT_EQ(grid->metaValue<std::int64_t>("point_count"), 2);
    EXPECT_TRUE(momentsOf(*grid).finite);
    EXPECT_NEAR(momentsOf(*grid).mass, 2.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.05, 3), 1e-8);
}

TEST(DensityGrid, WritesTheGridWithTheFrameMetadata)
{
    openvdb::initialize();
    const ParticleSet smoke = particlesInBox(1000, {0, 0, 0}, {1, 1, 1}, 0.02f, 0.04f, 8);
    CacheOptions o = withVoxel(0.025);
    o.upAxis = UpAxis::Y;
    const fs::path path = fs::temp_directory_path() / ("windfx_density_" + std::to_string(::getpid()) + ".vdb");
    writeDensityFrame(path, {{&smoke, ParticleKind::Smoke}}, FrameMetadata{72, 3.0, 24.0, 5, "smoke", "smoke:4", {}},
                      o);
    EXPECT_FALSE(fs::exists(temporaryPathFor(path)));
    openvdb::io::File file(path.string());
    file.open(false);
    const openvdb::MetaMap::Ptr meta = file.getMetadata();
    EXPECT_EQ(meta->metaValue<std::int64_t>("frame"), 72);
    EXPECT_EQ(meta->metaValue<double>("time"), 3.0);
    EXPECT_EQ(meta->metaValue<double>("fps"), 24.0);
    EXPECT_EQ(meta->metaValue<std::int64_t>("seed"), 5);
    EXPECT_EQ(meta->metaValue<std::string>("preset"), "smoke");
    EXPECT_EQ(meta->metaValue<std::string>("up_axis"), "y");
    EXPECT_EQ(meta->metaValue<std::string>("substeps"), "smoke:4");
    EXPECT_FALSE(meta->metaValue<std::string>("windfx_version").empty());
    const openvdb::GridPtrVecPtr grids = file.getGrids();
    file.close();
    ASSERT_EQ(grids->size(), 1u);
    const auto read = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[0]);
    ASSERT_TRUE(read);
    EXPECT_EQ(read->getName(), "density");
    EXPECT_EQ(read->getGridClass(), openvdb::GRID_FOG_VOLUME);
    const auto memory = densityGrid({{&smoke, ParticleKind::Smoke}}, o);
    ASSERT_EQ(read->activeVoxelCount(), memory->activeVoxelCount());
    auto acc = read->getConstAccessor();
    for (auto it = memory->cbeginValueOn(); it; ++it) ASSERT_EQ(acc.getValue(it.getCoord()), *it);
    fs::remove(path);
}

// Debian's own reader (openvdb-tools) opens the file and sees a fog volume.
TEST(DensityGrid, VdbPrintReadsTheFile)
{
    // scripts/install-deps.sh installs Debian's libopenvdb-tools: a missing tool fails, never skips.
    ASSERT_TRUE(fs::exists("/usr/bin/vdb_print")) << "vdb_print (libopenvdb-tools) is not installed";
    const ParticleSet smoke = particlesInBox(1000, {0, 0, 0}, {1, 1, 1}, 0.02f, 0.04f, 8);
    const fs::path path = fs::temp_directory_path() / ("windfx_density_print_" + std::to_string(::getpid()) + ".vdb");
    writeDensityFrame(path, {{&smoke, ParticleKind::Smoke}}, FrameMetadata{3, 0.125, 24.0, 1, "t", "", {}},
                      CacheOptions{});
    FILE* pipe = ::popen(("/usr/bin/vdb_print -l -m '" + path.string() + "' 2>&1").c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
    const int status = ::pclose(pipe);
    fs::remove(path);
    EXPECT_EQ(status, 0) << out;
    EXPECT_NE(out.find("Name: density"), std::string::npos) << out;
    EXPECT_NE(out.find("class: fog volume"), std::string::npos) << out;
    EXPECT_NE(out.find("point_count: 1000"), std::string::npos) << out;
}

}  // namespace
}  // namespace windfx
