#include "emitters/level_set_shape.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/errors.h"
#include "core/preset_table.h"
#include "emitters/emitter.h"

namespace windfx {
namespace {

const Vec3d kCenter{0.3, -0.2, 0.8};
constexpr double kRadius = 1.0, kVoxel = 0.05;

std::filesystem::path tempPath(const std::string& name)
{
    return std::filesystem::temp_directory_path() / ("windfx_" + name + "_" + std::to_string(::getpid()) + ".vdb");
}

void writeGrids(const std::filesystem::path& path, const openvdb::GridCPtrVec& grids)
{
    openvdb::io::File file(path.string());
    file.write(grids);
    file.close();
}

openvdb::FloatGrid::Ptr sphereGrid(const std::string& name)
{
    openvdb::initialize();
    auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        float(kRadius), openvdb::Vec3f(float(kCenter.x), float(kCenter.y), float(kCenter.z)), float(kVoxel), 3.0f);
    grid->setName(name);
    return grid;
}

// One file for the whole suite: a fog grid first (so "the first float grid" must skip nothing
// that is float), then the sphere "ball", then a vector grid.
class LevelSetShapeTest : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        openvdb::initialize();
        auto fog = openvdb::FloatGrid::create(0.0f);
        fog->setName("density");
        fog->setGridClass(openvdb::GRID_FOG_VOLUME);
        fog->tree().setValue(openvdb::Coord(0, 0, 0), 1.0f);
        auto vel = openvdb::Vec3SGrid::create();
        vel->setName("vel");
        vel->tree().setValue(openvdb::Coord(0, 0, 0), openvdb::Vec3s(1, 0, 0));
        sPath = new std::filesystem::path(tempPath("emitter_ball"));
        writeGrids(*sPath, {sphereGrid("ball"), fog, vel});
        sOnly = new std::filesystem::path(tempPath("emitter_only_ball"));
        writeGrids(*sOnly, {sphereGrid("ball")});
    }
    static void TearDownTestSuite()
    {
        std::filesystem::remove(*sPath), std::filesystem::remove(*sOnly);
        delete sPath, delete sOnly;
    }
    static std::filesystem::path* sPath;  // ball, density (fog), vel
    static std::filesystem::path* sOnly;  // ball alone
};
std::filesystem::path* LevelSetShapeTest::sPath = nullptr;
std::filesystem::path* LevelSetShapeTest::sOnly = nullptr;

constexpr int kSamples = 40000;

std::vector<ShapeSample> samples(const LevelSetShape& shape, int n = kSamples)
{
    std::vector<ShapeSample> out;
    for (int k = 0; k < n; ++k) {
        CounterRng rng(7, 1, static_cast<std::uint64_t>(k));
        out.push_back(shape.sample(rng));
    }
    return out;
}

// Pearson's χ² of counts against equal expected counts.
double chiSquareUniform(const std::vector<int>& counts)
{
    double total = 0, chi2 = 0;
    for (int c : counts) total += c;
    const double expected = total / static_cast<double>(counts.size());
    for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
    return chi2;
}

// χ² with 19 degrees of freedom exceeds 43.8 with probability 0.001.
constexpr double kChi2Bound19 = 43.8;

TEST_F(LevelSetShapeTest, BirthsLieOnTheSphereWithinAFractionOfAVoxel)
{
    const LevelSetShape shape(sOnly->string(), "", 0.0);
    EXPECT_EQ(shape.gridName(), "ball");
    EXPECT_NEAR(shape.voxelSize(), kVoxel, 1e-8);  // stored as float
    // The mesh's area is the sphere's to within the chords' sag.
    EXPECT_NEAR(shape.area(), 4 * std::numbers::pi * kRadius * kRadius, 0.01 * 4 * std::numbers::pi)
        << shape.describe();
    double worst = 0;
    for (const ShapeSample& s : samples(shape))
        worst = std::max(worst, std::abs(length(s.position - kCenter) - kRadius));
    std::cout << "worst |r - R| = " << worst << " m = " << worst / kVoxel << " voxel over " << kSamples << " births\n";
    EXPECT_LT(worst, 0.05 * kVoxel);
}

TEST_F(LevelSetShapeTest, BirthsAreUniformByArea)
{
    const LevelSetShape shape(sPath->string(), "ball", 0.0);
    // Archimedes: the height of a uniform point on a sphere is uniform on [−R, R].
    std::vector<int> bins(20, 0);
    int upper = 0, east = 0;
    for (const ShapeSample& s : samples(shape)) {
        const Vec3d d = s.position - kCenter;
        const int b = static_cast<int>(std::floor((d.z / kRadius + 1.0) * 10.0));
        ++bins[std::clamp(b, 0, 19)];
        upper += d.z > 0, east += d.x > 0;
    }
    const double chi2 = chiSquareUniform(bins);
    std::cout << "z histogram chi2 = " << chi2 << " (19 dof), upper hemisphere " << upper << ", east " << east << " of "
              << kSamples << "\n";
    EXPECT_LT(chi2, kChi2Bound19);
    // Each hemisphere holds half, within 4 σ = 4 · ½ / √N.
    const double sigma = 0.5 / std::sqrt(double(kSamples));
    EXPECT_NEAR(upper / double(kSamples), 0.5, 4 * sigma);
    EXPECT_NEAR(east / double(kSamples), 0.5, 4 * sigma);
}

TEST_F(LevelSetShapeTest, TheOffsetGrowsTheRadiusByIt)
{
    // 0.025 m is inside the file's three-voxel band; 0.1 m and more need it widened on load.
    for (const double offset : {0.025, 0.1, 0.3, -0.2}) {
        const LevelSetShape shape(sOnly->string(), "", offset);
        double worst = 0, meanZ = 0;
        for (const ShapeSample& s : samples(shape, 10000)) {
            worst = std::max(worst, std::abs(length(s.position - kCenter) - (kRadius + offset)));
            meanZ += (s.position.z - kCenter.z) / 10000;
        }
        std::cout << "offset " << offset << ": worst |r - (R + offset)| = " << worst / kVoxel << " voxel\n";
        // Past the file's band the distance is rebuilt from a mesh of the zero surface, which
        // costs a little accuracy (measured: 0.04–0.10 voxel).
        EXPECT_LT(worst, 0.15 * kVoxel) << "offset " << offset;
        EXPECT_NEAR(meanZ, 0.0, 0.03) << "offset " << offset;
    }
}

TEST_F(LevelSetShapeTest, NormalsPointOutward)
{
    const LevelSetShape shape(sOnly->string(), "", 0.05);
    double worst = 1.0;
    for (const ShapeSample& s : samples(shape, 10000)) {
        const Vec3d radial = s.position - kCenter;
        ASSERT_NEAR(length(s.normal), 1.0, 1e-12);
        worst = std::min(worst, dot(s.normal, radial) / length(radial));
    }
    std::cout << "worst normal . radial = " << worst << "\n";
    EXPECT_GT(worst, 0.999);
}

TEST_F(LevelSetShapeTest, DirectionNormalLaunchesAlongTheOutwardNormal)
{
    PresetDocument doc("shape = \"level_set\"\nfile = \"" + sOnly->filename().string() +
                           "\"\ndirection = \"normal\"\nspeed = 2\nrate = 3000\n",
                       "n.toml");
    const EmitterDef def = parseEmitterDef(doc.root(), sOnly->parent_path().string());
    ASSERT_TRUE(def.alongNormal);
    Emitter emitter(def, 0, 5);
    Births births;
    emitter.emit(0.0, 1.0, births);
    ASSERT_EQ(births.size(), 3000u);
    double worst = 1.0;
    for (std::size_t i = 0; i < births.size(); ++i) {
        const Vec3d p{births.px[i], births.py[i], births.pz[i]}, v{births.vx[i], births.vy[i], births.vz[i]};
        ASSERT_NEAR(length(v), 2.0, 1e-5);
        worst = std::min(worst, dot(v, p - kCenter) / (2.0 * kRadius));
    }
    EXPECT_GT(worst, 0.998);
}

// A level set draws the numbers it says, so its births' pscale and colour are found again from
// their ids (ParticleAppearance), as every analytic shape's are (particle_appearance_test.cpp).
TEST_F(LevelSetShapeTest, BirthsPscaleAndColourAreFoundAgainFromTheirIds)
{
    PresetDocument doc("shape = \"level_set\"\nfile = \"" + sOnly->filename().string() +
                           "\"\ndirection = \"normal\"\nspeed = 2\ncone_angle = 20\nrate = 3000\n"
                           "pscale_spread = 0.5\ncolor = [0.2, 0.4, 0.8]\ncolor_spread = 0.5\n",
                       "n.toml");
    const EmitterDef def = parseEmitterDef(doc.root(), sOnly->parent_path().string());
    EXPECT_EQ(shapeDrawCount(def.shape), 3u);
    const ParticleAppearance appearance = particleAppearance({&def, &def}, 5);
    Emitter emitter(def, 1, 5);
    Births births;
    emitter.emit(0.0, 0.5, births);
    ASSERT_EQ(births.size(), 1500u);
    for (std::size_t i = 0; i < births.size(); ++i) {
        ASSERT_EQ(appearance.pscale(births.id[i]), births.pscale[i]) << i;
        const Vec3f c = appearance.colour(births.id[i]);
        ASSERT_TRUE(c.x == births.cr[i] && c.y == births.cg[i] && c.z == births.cb[i]) << i;
    }
}

// A moving level set moves and turns about the centre of its surface's bounding box: the ball
// keyed to (5, 0, 2) and turned keeps its births on the sphere round there, launched outward.
TEST_F(LevelSetShapeTest, AMovingLevelSetCarriesItsSurfaceAboutItsBoundsCentre)
{
    const LevelSetShape shape(sOnly->string(), "", 0.0);
    EXPECT_LT(length(shape.boundsCentre() - kCenter), 0.5 * kVoxel);
    PresetDocument doc("shape = \"level_set\"\nfile = \"" + sOnly->filename().string() +
                           "\"\ndirection = \"normal\"\nspeed = 2\nrate = 3000\ncenter_keys = [[0, [5, 0, 2]]]\n"
                           "rotation_keys = [[0, [1, 1, 0], 60]]\n",
                       "m.toml");
    const EmitterDef def = parseEmitterDef(doc.root(), sOnly->parent_path().string());
    Emitter emitter(def, 0, 5);
    Births births;
    emitter.emit(0.0, 1.0, births);
    ASSERT_EQ(births.size(), 3000u);
    EXPECT_EQ(def.motion.restCentre(), shape.boundsCentre());
    // Where the ball's own centre went: the bounds centre is at (5, 0, 2), the ball's centre a
    // fraction of a voxel from it, turned.
    const Vec3d centre = def.motion.at(0.5).place(kCenter, def.motion.restCentre());
    EXPECT_LT(length(centre - Vec3d{5.0, 0.0, 2.0}), 0.5 * kVoxel);
    for (std::size_t i = 0; i < births.size(); ++i) {
        const Vec3d p{births.px[i], births.py[i], births.pz[i]}, v{births.vx[i], births.vy[i], births.vz[i]};
        ASSERT_NEAR(length(p - centre), kRadius, 0.05 * kVoxel + 1e-5) << i;
        ASSERT_GT(dot(v, p - centre) / (2.0 * kRadius), 0.998) << i;
    }
}

TEST_F(LevelSetShapeTest, BirthsAreIdenticalWhateverTheThreadCount)
{
    auto birthsWith = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        PresetDocument doc("shape = \"level_set\"\nfile = \"" + sPath->string() +
                               "\"\ngrid = \"ball\"\noffset = 0.2\ndirection = \"normal\"\nspeed = 1\n"
                               "cone_angle = 15\nrate = 5000\nlifetime_spread = 0.5\ncolor_spread = 0.3\n",
                           "t.toml");
        Emitter emitter(parseEmitterDef(doc.root()), 3, 17);
        Births births;
        for (int i = 0; i < 10; ++i) emitter.emit(i * 0.1, (i + 1) * 0.1, births);
        return births;
    };
    const Births one = birthsWith(1), two = birthsWith(2);
    ASSERT_EQ(one.size(), 5000u);
    ASSERT_EQ(two.size(), one.size());
    auto same = [](const auto& a, const auto& b) {
        return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0;
    };
    EXPECT_TRUE(same(one.px, two.px) && same(one.py, two.py) && same(one.pz, two.pz));
    EXPECT_TRUE(same(one.vx, two.vx) && same(one.vy, two.vy) && same(one.vz, two.vz));
    EXPECT_TRUE(same(one.birthTime, two.birthTime) && same(one.life, two.life) && same(one.pscale, two.pscale));
    EXPECT_TRUE(same(one.cr, two.cr) && same(one.cg, two.cg) && same(one.cb, two.cb));
    EXPECT_TRUE(same(one.id, two.id));
}

std::string errorOf(const std::string& toml, const std::string& directory = "")
{
    try {
        PresetDocument doc(toml, "e.toml");
        parseEmitterDef(doc.root(), directory);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST_F(LevelSetShapeTest, PresetErrorsNameTheFileLineAndKey)
{
    const std::string file = sPath->string(), only = sOnly->string();
    EXPECT_EQ(errorOf("shape = \"level_set\"\n"),
              "e.toml:1:1: file: a level_set emitter needs file = \"path/to/level_set.vdb\"");
    EXPECT_EQ(errorOf("shape = \"level_set\"\nfile = \"missing.vdb\"\n", "/no/such/dir"),
              "e.toml:2:8: file: no such file: /no/such/dir/missing.vdb");
    EXPECT_EQ(errorOf("shape = \"level_set\"\nfile = \"" + file + "\"\ngrid = \"rock\"\n"),
              "e.toml:3:8: grid: " + file + ": no grid \"rock\" in the file");
    EXPECT_EQ(
        errorOf("shape = \"level_set\"\nfile = \"" + file + "\"\ngrid = \"density\"\n"),
        "e.toml:3:8: grid: " + file +
            ": grid \"density\" is not a level set (its class is fog volume); the emitter needs a signed distance");
    EXPECT_EQ(errorOf("shape = \"level_set\"\nfile = \"" + file + "\"\ngrid = \"vel\"\n"),
              "e.toml:3:8: grid: " + file + ": grid \"vel\" is a vec3s grid, not a float level set");
    EXPECT_EQ(errorOf("shape = \"level_set\"\nfile = \"" + only + "\"\noffset = -1.5\n"),
              "e.toml:3:10: offset: " + only + ": the isosurface phi = -1.500000 of grid \"ball\" is empty");
    EXPECT_EQ(errorOf("shape = \"level_set\"\nfile = \"" + only + "\"\ncenter = [0, 0, 0]\n"),
              "e.toml:3:1: center: unknown key");
    EXPECT_EQ(errorOf("shape = \"box\"\ndirection = \"normal\"\n"),
              "e.toml:2:13: direction: \"normal\" needs a shape with a surface normal (sphere, disc, level_set), not "
              "\"box\"");
    EXPECT_EQ(errorOf("shape = \"disc\"\ndirection = \"up\"\n"),
              "e.toml:2:13: direction: expected [x, y, z] or \"normal\", got \"up\"");
    // A file that is not a .vdb at all.
    const auto text = std::filesystem::temp_directory_path() / ("windfx_not_vdb_" + std::to_string(::getpid()));
    std::ofstream(text) << "not a vdb\n";
    const std::string message = errorOf("shape = \"level_set\"\nfile = \"" + text.string() + "\"\n");
    EXPECT_EQ(message.rfind("e.toml:2:8: file: " + text.string() + ": cannot read the level set", 0), 0u) << message;
    std::filesystem::remove(text);
}

}  // namespace
}  // namespace windfx
