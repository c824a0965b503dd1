#include "engine/cache/frame_writer.h"
#include "engine/cache/file_inspection.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointGroup.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "emitters/counter_rng.h"
#include "engine/cache/up_axis.h"
#include "engine/scene/scene.h"
#include "engine/sim/particles/orientation.h"
#include "engine/sim/simulation.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

class VdbCache : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_vdb_cache_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    fs::path mDir;
};

ParticleSet simulatedParticles()
{
    SceneDef scene = loadScene("smoke");
    scene.simulation.emitters[0].def.rate = 5000.0;
    Simulation sim(std::move(scene.simulation));
    for (int f = 0; f < 12; ++f) sim.advanceFrame();
    return sim.particles(ParticleKind::Smoke);
}

struct ReadPoint {
    openvdb::Vec3f P, v;
    float age, life, pscale;
    openvdb::Vec3f Cd;
};

// Reads a frame back with OpenVDB's own API, keyed by id.
std::map<std::int64_t, ReadPoint> readBack(const fs::path& path, double& voxelSize, openvdb::MetaMap::Ptr& meta)
{
    openvdb::io::File file(path.string());
    file.open(false);
    meta = file.getMetadata();
    auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
    file.close();
    voxelSize = grid->voxelSize()[0];
    std::map<std::int64_t, ReadPoint> points;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        openvdb::points::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P")),
            v(leaf->constAttributeArray("v")), Cd(leaf->constAttributeArray("Cd"));
        openvdb::points::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        openvdb::points::AttributeHandle<float> age(leaf->constAttributeArray("age")),
            life(leaf->constAttributeArray("life")), pscale(leaf->constAttributeArray("pscale"));
        for (auto index = leaf->beginIndexOn(); index; ++index) {
            const openvdb::Vec3d world = grid->transform().indexToWorld(index.getCoord().asVec3d() + P.get(*index));
            const bool inserted =
                points
                    .emplace(id.get(*index), ReadPoint{openvdb::Vec3f(world), v.get(*index), age.get(*index),
                                                       life.get(*index), pscale.get(*index), Cd.get(*index)})
                    .second;
            EXPECT_TRUE(inserted) << "duplicate id " << id.get(*index);
        }
    }
    return points;
}

TEST_F(VdbCache, RoundTripsThroughOpenVdbWithinThePositionCodecTolerance)
{
    const ParticleSet particles = simulatedParticles();
    ASSERT_GT(particles.size(), 1000u);
    const fs::path path = mDir / "smoke.0012.vdb";
    writeFrame(path, particles, FrameMetadata{12, 0.5, 24.0, 77, "smoke", "", {}}, CacheOptions{});

    double voxelSize = 0;
    openvdb::MetaMap::Ptr meta;
    const auto points = readBack(path, voxelSize, meta);
    ASSERT_EQ(points.size(), particles.size());
    // 16-bit fixed point inside a voxel: at most half a step of voxel/65535, plus float rounding.
    const double tolerance = voxelSize / 65535.0 + 1e-6 * 4.0;
    double worst = 0;
    for (std::size_t i = 0; i < particles.size(); ++i) {
        const auto it = points.find(particles.id[i]);
        ASSERT_NE(it, points.end()) << "id " << particles.id[i] << " missing";
        const ReadPoint& r = it->second;
        const double error = std::max({std::abs(r.P.x() - particles.px[i]), std::abs(r.P.y() - particles.py[i]),
                                       std::abs(r.P.z() - particles.pz[i])});
        worst = std::max(worst, error);
        ASSERT_LE(error, tolerance) << "id " << particles.id[i];
        ASSERT_EQ(r.v, openvdb::Vec3f(particles.vx[i], particles.vy[i], particles.vz[i]));
        ASSERT_EQ(r.age, particles.age[i]);
        ASSERT_EQ(r.life, particles.life[i]);
        ASSERT_EQ(r.pscale, particles.pscaleAt(i));
        const Vec3f colour = particles.colourAt(i);
        ASSERT_EQ(r.Cd, openvdb::Vec3f(colour.x, colour.y, colour.z));
    }
    EXPECT_GT(worst, 0.0);  // the codec really quantises: a lossless path would make this test vacuous

    EXPECT_EQ(meta->metaValue<std::int64_t>("frame"), 12);
    EXPECT_EQ(meta->metaValue<double>("time"), 0.5);
    EXPECT_EQ(meta->metaValue<double>("fps"), 24.0);
    EXPECT_EQ(meta->metaValue<std::int64_t>("seed"), 77);
    EXPECT_EQ(meta->metaValue<std::string>("preset"), "smoke");
    EXPECT_EQ(meta->metaValue<std::string>("up_axis"), "z");
    EXPECT_FALSE(meta->metaValue<std::string>("windfx_version").empty());
}

TEST_F(VdbCache, GroupsHoldEachKindAndEachEmitter)
{
    // The courtyard's smoke (emitter 0) and dust (emitter 1), written as two sets.
    SceneDef scene = loadScene("courtyard");
    for (EmitterEntry& e : scene.simulation.emitters) e.def.rate = 2000.0;
    Simulation sim(std::move(scene.simulation));
    for (int f = 0; f < 6; ++f) sim.advanceFrame();
    const FrameGroups groups{{"smoke", "dust"}, {"chimney", "devil_dust"}};
    const fs::path path = mDir / "g.0006.vdb";
    const SimulationState state = sim.captureState();
    writeFrame(path, state.particleSets(), FrameMetadata{}, CacheOptions{}, &groups);

    std::map<std::string, std::int64_t> ownerOf;  // each id's kind from the simulation
    for (const PopulationState& p : state.populations)
        for (std::int64_t id : p.particles.id) ownerOf[std::to_string(id)] = p.kind == ParticleKind::Dust;
    ASSERT_GT(sim.particles(ParticleKind::Dust).size(), 100u);
    ASSERT_GT(sim.particles(ParticleKind::Smoke).size(), 100u);

    openvdb::io::File file(path.string());
    file.open(false);
    auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
    file.close();
    EXPECT_EQ(grid->metaValue<std::string>("point_groups"), "smoke dust chimney devil_dust");
    std::size_t counted = 0;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        openvdb::points::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        const auto smoke = leaf->groupHandle("smoke"), dust = leaf->groupHandle("dust");
        const auto chimney = leaf->groupHandle("chimney"), devil = leaf->groupHandle("devil_dust");
        for (auto index = leaf->beginIndexOn(); index; ++index, ++counted) {
            const bool isDust = ownerOf.at(std::to_string(id.get(*index))) == 1;
            ASSERT_EQ(dust.get(*index), isDust);
            ASSERT_EQ(smoke.get(*index), !isDust);
            // Emitter 0 is the chimney (smoke), emitter 1 the devil's dust: id = emitter << 40 | index.
            ASSERT_EQ(devil.get(*index), (id.get(*index) >> 40) == 1);
            ASSERT_EQ(chimney.get(*index), (id.get(*index) >> 40) == 0);
        }
    }
    EXPECT_EQ(counted, sim.particleCount());
}

// vdb_print -l shows grid metadata, not point attributes: the grid carries both as metadata.
TEST_F(VdbCache, GridMetadataListsTheAttributesAndCountForVdbPrint)
{
    const ParticleSet particles = simulatedParticles();
    const fs::path path = mDir / "m.0001.vdb";
    writeFrame(path, particles, FrameMetadata{}, CacheOptions{});
    openvdb::io::File file(path.string());
    file.open(false);
    const openvdb::GridBase::Ptr grid = file.readGrid("points");
    file.close();
    EXPECT_EQ(grid->metaValue<std::string>("point_attributes"),
              "P:vec3s v:vec3s id:int64 age:float life:float pscale:float Cd:vec3s");
    EXPECT_EQ(grid->metaValue<std::int64_t>("point_count"), static_cast<std::int64_t>(particles.size()));
}

TEST_F(VdbCache, LeavesOnlyTheFinishedFrameInTheFolder)
{
    writeFrame(mDir / "a.0001.vdb", simulatedParticles(), FrameMetadata{1, 1 / 24.0, 24.0, 1, "a", "", {}},
               CacheOptions{});
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(mDir)) names.push_back(entry.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"a.0001.vdb"});
}

TEST_F(VdbCache, WritesAnEmptyFrame)
{
    const fs::path path = mDir / "empty.0001.vdb";
    writeFrame(path, ParticleSet{}, FrameMetadata{1, 1 / 24.0, 24.0, 1, "empty", "", {}}, CacheOptions{});
    const CacheFileInfo info = inspectCacheFile(path);
    ASSERT_EQ(info.grids.size(), 1u);
    EXPECT_EQ(info.grids[0].name, "points");
    EXPECT_EQ(info.grids[0].pointCount, 0u);
}

TEST_F(VdbCache, InspectReportsPointsAttributesAndBounds)
{
    const ParticleSet particles = simulatedParticles();
    const fs::path path = mDir / "s.0001.vdb";
    writeFrame(path, particles, FrameMetadata{1, 1 / 24.0, 24.0, 1, "s", "", {}}, CacheOptions{0.05, 8});
    const CacheFileInfo info = inspectCacheFile(path);
    ASSERT_EQ(info.grids.size(), 1u);
    const GridInfo& g = info.grids[0];
    EXPECT_EQ(g.type, "PointDataGrid");
    EXPECT_EQ(g.pointCount, particles.size());
    EXPECT_DOUBLE_EQ(g.voxelSize, 0.05);
    std::vector<std::string> names;
    for (const AttributeInfo& a : g.attributes) names.push_back(a.name + ":" + a.type + ":" + a.codec);
    EXPECT_EQ(names, (std::vector<std::string>{"P:vec3s:fxpt16", "v:vec3s:null", "id:int64:null", "age:float:null",
                                               "life:float:null", "pscale:float:null", "Cd:vec3s:null"}));
    const float minX = *std::min_element(particles.px.begin(), particles.px.end());
    const float maxZ = *std::max_element(particles.pz.begin(), particles.pz.end());
    EXPECT_NEAR(g.boundsMin[0], minX, 1e-5);
    EXPECT_NEAR(g.boundsMax[2], maxZ, 1e-5);
}

TEST_F(VdbCache, AutomaticVoxelSizeTracksTheDensity)
{
    const ParticleSet particles = simulatedParticles();
    const double coarse = chooseVoxelSize(particles, CacheOptions{0.0, 64});
    const double fine = chooseVoxelSize(particles, CacheOptions{0.0, 1});
    EXPECT_GT(coarse, fine);
    EXPECT_EQ(chooseVoxelSize(particles, CacheOptions{0.25, 8}), 0.25);
}

// A frame of 10⁶ points chooses its voxel size from every 30th point, scaled by ∛30: that must
// stay close to OpenVDB's choice over all the points, on a plume whose density varies 100-fold.
TEST_F(VdbCache, TheSampledVoxelSizeMatchesTheFullChoice)
{
    const std::size_t n = 1000000;
    ParticleSet particles;
    particles.resize(n);
    CounterRng rng(3, 0, 0);
    std::vector<openvdb::Vec3f> all(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double s = 12.0 * std::pow(rng.uniform(), 1.5), width = 0.3 + 0.15 * s;
        auto normal = [&] { return std::sqrt(-2.0 * std::log1p(-rng.uniform())) * std::cos(6.283185 * rng.uniform()); };
        particles.px[i] = float(s), particles.py[i] = float(width * normal());
        particles.pz[i] = float(2.5 + 0.025 * s * s + width * normal());
        all[i] = {particles.px[i], particles.py[i], particles.pz[i]};
        particles.id[i] = static_cast<std::int64_t>(i);  // the sample is chosen by id
    }
    const double full =
        openvdb::points::computeVoxelSize(openvdb::points::PointAttributeVector<openvdb::Vec3f>(all), 8);
    const double sampled = chooseVoxelSize(particles, CacheOptions{0.0, 8});
    EXPECT_NEAR(sampled / full, 1.0, 0.06) << "full " << full << " m, sampled " << sampled << " m";
    EXPECT_NE(sampled, full) << "a sample, not the full computation";
    // The same points in another order get the same size: the sample is a set of ids.
    ParticleSet reversed = particles;
    for (std::size_t i = 0; i < n; ++i) {
        reversed.px[i] = particles.px[n - 1 - i], reversed.py[i] = particles.py[n - 1 - i];
        reversed.pz[i] = particles.pz[n - 1 - i], reversed.id[i] = particles.id[n - 1 - i];
    }
    EXPECT_EQ(chooseVoxelSize(reversed, CacheOptions{0.0, 8}), sampled);
    // Rounded to a power of two for exact positions.
    CacheOptions exact{0.0, 8};
    exact.exactPositions = true;
    const double rounded = chooseVoxelSize(particles, exact);
    EXPECT_EQ(rounded, std::exp2(std::round(std::log2(sampled))));
    EXPECT_LE(std::abs(std::log2(rounded / sampled)), 0.5);
}

// A sharded run's part files: with power-of-two voxels and the float codec, P's offset in its voxel
// keeps every bit, so every P reads back exactly: near the origin, far from it, on voxel faces.
TEST_F(VdbCache, ExactPositionsReadBackBitForBit)
{
    ParticleSet particles = simulatedParticles();
    const std::size_t n = particles.size();
    ASSERT_GT(n, 1000u);
    // (−0 reads back as +0, the same point: the one exception, which no codec after it can tell.)
    const float awkward[][3] = {{0.0f, 1e-38f, 1e-30f},
                                {1e-7f, -3e-9f, 2.5e-3f},
                                {-1234.567f, 0.1f, 9999.99f},
                                {0.125f, -0.25f, 0.5f},
                                {std::nextafter(0.5f, 1.0f), 3.0f, -7.75f}};
    particles.resize(n + std::size(awkward));
    for (std::size_t k = 0; k < std::size(awkward); ++k) {
        particles.px[n + k] = awkward[k][0], particles.py[n + k] = awkward[k][1], particles.pz[n + k] = awkward[k][2];
        particles.id[n + k] = static_cast<std::int64_t>(1) << 50 | static_cast<std::int64_t>(k);
    }
    CacheOptions options;
    options.positionCodec = PositionCodec::Float;
    options.exactPositions = true;
    const fs::path path = mDir / "exact.0001.vdb";
    writeFrame(path, particles, FrameMetadata{}, options);
    double voxel = 0.0;
    openvdb::MetaMap::Ptr meta;
    const auto points = readBack(path, voxel, meta);
    ASSERT_EQ(points.size(), particles.size());
    EXPECT_EQ(voxel, std::exp2(std::round(std::log2(voxel))));
    std::size_t differ = 0;
    for (std::size_t i = 0; i < particles.size(); ++i) {
        const openvdb::Vec3f& P = points.at(particles.id[i]).P;
        const float want[3] = {particles.px[i], particles.py[i], particles.pz[i]}, got[3] = {P[0], P[1], P[2]};
        differ += std::memcmp(want, got, sizeof want) != 0;
    }
    EXPECT_EQ(differ, 0u) << "of " << particles.size() << " at voxel " << voxel << " m";
    // Without the power of two the same codec is not exact (which is why parts round the voxel).
    options.exactPositions = false;
    options.voxelSize = 0.1;
    writeFrame(path, particles, FrameMetadata{}, options);
    const auto inexact = readBack(path, voxel, meta);
    differ = 0;
    for (std::size_t i = 0; i < particles.size(); ++i) differ += inexact.at(particles.id[i]).P[0] != particles.px[i];
    EXPECT_GT(differ, 0u);
}

TEST_F(VdbCache, CorruptOrMissingFilesAreInputErrors)
{
    const fs::path junk = mDir / "junk.vdb";
    std::ofstream(junk) << "this is not a vdb file";
    EXPECT_THROW(inspectCacheFile(junk), InputError);
    EXPECT_THROW(inspectCacheFile(mDir / "missing.vdb"), InputError);

    // A truncated real frame is rejected too.
    const fs::path good = mDir / "good.vdb";
    writeFrame(good, simulatedParticles(), FrameMetadata{}, CacheOptions{});
    const auto size = fs::file_size(good);
    fs::resize_file(good, size / 2);
    EXPECT_THROW(inspectCacheFile(good), InputError);
}

TEST_F(VdbCache, OutputFolderChecksRejectAFileInThePath)
{
    const fs::path file = mDir / "plain_file";
    std::ofstream(file) << "x";
    EXPECT_THROW(checkOutputDirectory(file), InputError);
    EXPECT_THROW(checkOutputDirectory(file / "sub"), InputError);
    EXPECT_NO_THROW(checkOutputDirectory(mDir / "new" / "deeper"));
    EXPECT_TRUE(fs::is_directory(mDir / "new" / "deeper"));
    EXPECT_TRUE(fs::is_empty(mDir / "new" / "deeper"));  // the write probe is gone
}

}  // namespace
}  // namespace windfx

namespace windfx {
namespace {

TEST_F(VdbCache, LeavesCarryTheirOrientationAndSpinAsQuatsAndVec3s)
{
    // Smoke and leaves in one frame: every leaf's orient and w exactly, identity and zero for smoke.
    SceneDef scene = loadScene("leaves");
    scene.simulation.emitters.push_back(loadScene("smoke").simulation.emitters[0]);
    scene.simulation.emitters.back().def.name = "plume";
    scene.simulation.emitters.back().def.rate = 2000.0;
    Simulation sim(std::move(scene.simulation));
    for (int f = 0; f < 30; ++f) sim.advanceFrame();
    const ParticleSet& leaves = sim.particles(ParticleKind::Leaves);
    ASSERT_GT(leaves.size(), 50u);
    ASSERT_GT(sim.particles(ParticleKind::Smoke).size(), 100u);
    const fs::path path = mDir / "leaves.0030.vdb";
    writeFrame(path, sim.captureState().particleSets(), FrameMetadata{}, CacheOptions{});

    openvdb::io::File file(path.string());
    file.open(false);
    auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
    file.close();
    std::map<std::int64_t, std::pair<openvdb::math::Quat<float>, openvdb::Vec3f>> read;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        const auto& descriptor = leaf->attributeSet().descriptor();
        ASSERT_EQ(descriptor.type(descriptor.find("orient")).first, "quats");
        ASSERT_EQ(descriptor.type(descriptor.find("w")).first, "vec3s");
        openvdb::points::AttributeHandle<openvdb::math::Quat<float>> orient(leaf->constAttributeArray("orient"));
        openvdb::points::AttributeHandle<openvdb::Vec3f> w(leaf->constAttributeArray("w"));
        openvdb::points::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        for (auto index = leaf->beginIndexOn(); index; ++index)
            read[id.get(*index)] = {orient.get(*index), w.get(*index)};
    }
    ASSERT_EQ(read.size(), sim.particleCount());
    double largestTurn = 0.0;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
        const auto& [q, w] = read.at(leaves.id[i]);
        EXPECT_EQ(q.x(), leaves.qx[i]);
        EXPECT_EQ(q.y(), leaves.qy[i]);
        EXPECT_EQ(q.z(), leaves.qz[i]);
        EXPECT_EQ(q.w(), leaves.qw[i]);
        EXPECT_EQ(w, openvdb::Vec3f(leaves.wx[i], leaves.wy[i], leaves.wz[i]));
        EXPECT_NEAR(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w(), 1.0, 1e-5);
        largestTurn = std::max(largestTurn, double(std::abs(q.x())));
    }
    EXPECT_GT(largestTurn, 0.1);  // the leaves really are turned
    for (std::int64_t id : sim.particles(ParticleKind::Smoke).id) {
        const auto& [q, w] = read.at(id);
        EXPECT_EQ(q, openvdb::math::Quat<float>(0.0f, 0.0f, 0.0f, 1.0f));
        EXPECT_EQ(w, openvdb::Vec3f(0.0f));
    }
}

}  // namespace
}  // namespace windfx

// ---- Codecs and the up axis ------------------------------------------------------------------
//
// Every attribute under every codec, read back through OpenVDB's own reader and matched by id,
// against the bounds cache_codecs.h documents (derived in frame_writer.cpp). Each lossy codec must
// also come close to its bound, so a codec silently left out would fail.

namespace windfx {
namespace {

// Float slack on a half-step bound: the codecs' own float arithmetic (s·(2ᵇ − 1) and the
// decode's division) moves a level by at most a few 2⁻⁹ of a step.
constexpr double kStepSlack = 1.0 / 128.0;
constexpr double kHalfRelative = 0x1p-11;  // half's 10-bit significand, rounded to nearest
constexpr double kHalfAbsolute = 0x1p-25;  // half of the subnormal spacing 2⁻²⁴ below 2⁻¹⁴

// Particles that exercise every codec: positions over the default domain, velocities and spins
// with magnitudes from 10⁻⁷ (half's subnormals) to 10² m/s and both signs, colours over [0, 1],
// ages, lives and sizes as emitters give them, and, when the set turns, orientations uniform
// over SO(3). Ids are (stream, index), as the engine packs them.
ParticleSet codecParticles(std::size_t n, bool turns, std::uint32_t stream)
{
    ParticleSet set(false, turns);
    set.resize(n);
    auto signedMagnitude = [](CounterRng& rng) {
        const double m = std::pow(10.0, rng.uniform(-7.0, 2.0));
        return static_cast<float>(rng.uniform() < 0.5 ? -m : m);
    };
    for (std::size_t i = 0; i < n; ++i) {
        CounterRng rng(/*seed=*/11, stream, i);
        set.px[i] = float(rng.uniform(-10.0, 10.0)), set.py[i] = float(rng.uniform(-10.0, 10.0));
        set.pz[i] = float(rng.uniform(0.0, 10.0));
        set.vx[i] = signedMagnitude(rng), set.vy[i] = signedMagnitude(rng), set.vz[i] = signedMagnitude(rng);
        set.cr[i] = float(rng.uniform()), set.cg[i] = float(rng.uniform()), set.cb[i] = float(rng.uniform());
        set.life[i] = float(rng.uniform(1.0, 8.0));
        set.age[i] = float(rng.uniform(0.0, set.life[i]));
        set.pscale[i] = float(rng.uniform(0.002, 0.1));
        set.id[i] = std::int64_t(stream) << 40 | std::int64_t(i);
        if (turns) {
            const Quatf q = uniformOrientation(rng.uniform(), rng.uniform(), rng.uniform());
            set.qw[i] = q.w, set.qx[i] = q.x, set.qy[i] = q.y, set.qz[i] = q.z;
            set.wx[i] = signedMagnitude(rng), set.wy[i] = signedMagnitude(rng), set.wz[i] = signedMagnitude(rng);
        }
    }
    return set;
}

struct ReadAttributes {
    openvdb::Vec3d P;  // world, in double: no rounding added by the reader
    openvdb::Vec3f v, w, Cd;
    openvdb::math::Quat<float> orient;
    float age = 0, life = 0, pscale = 0;
};

struct ReadFrame {
    std::map<std::int64_t, ReadAttributes> points;
    std::map<std::string, std::string> codecs;  // attribute → OpenVDB codec name
    double voxelSize = 0.0;
    openvdb::MetaMap::Ptr meta;
};

ReadFrame readFrame(const fs::path& path)
{
    namespace vdbp = openvdb::points;
    ReadFrame frame;
    openvdb::io::File file(path.string());
    file.open(false);
    frame.meta = file.getMetadata();
    auto grid = openvdb::gridPtrCast<vdbp::PointDataGrid>(file.readGrid("points"));
    file.close();
    frame.voxelSize = grid->voxelSize()[0];
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        const vdbp::AttributeSet::Descriptor& d = leaf->attributeSet().descriptor();
        for (const auto& [name, pos] : d.map()) frame.codecs[name] = d.type(pos).second;
        const bool turns = d.find("orient") != vdbp::AttributeSet::INVALID_POS;
        vdbp::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P")), v(leaf->constAttributeArray("v")),
            Cd(leaf->constAttributeArray("Cd"));
        vdbp::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        vdbp::AttributeHandle<float> age(leaf->constAttributeArray("age")), life(leaf->constAttributeArray("life")),
            pscale(leaf->constAttributeArray("pscale"));
        std::unique_ptr<vdbp::AttributeHandle<openvdb::Vec3f>> w;
        std::unique_ptr<vdbp::AttributeHandle<openvdb::math::Quat<float>>> orient;
        if (turns) {
            w = std::make_unique<vdbp::AttributeHandle<openvdb::Vec3f>>(leaf->constAttributeArray("w"));
            orient = std::make_unique<vdbp::AttributeHandle<openvdb::math::Quat<float>>>(
                leaf->constAttributeArray("orient"));
        }
        for (auto index = leaf->beginIndexOn(); index; ++index) {
            ReadAttributes r;
            r.P = grid->transform().indexToWorld(index.getCoord().asVec3d() + openvdb::Vec3d(P.get(*index)));
            r.v = v.get(*index), r.Cd = Cd.get(*index);
            r.age = age.get(*index), r.life = life.get(*index), r.pscale = pscale.get(*index);
            if (turns) r.w = w->get(*index), r.orient = orient->get(*index);
            EXPECT_TRUE(frame.points.emplace(id.get(*index), r).second) << "duplicate id " << id.get(*index);
        }
    }
    return frame;
}

/// The worst error of one attribute, as a fraction of its bound (an exact codec's bound is 0:
/// any error makes the fraction infinite).
struct ErrorTally {
    double worstError = 0.0;  // in the attribute's unit
    double worstFraction = 0.0;
    std::int64_t worstId = -1;

    void add(double original, double read, double bound, std::int64_t id)
    {
        const double error = std::abs(read - original);
        const double fraction = bound > 0.0 ? error / bound : (error > 0.0 ? HUGE_VAL : 0.0);
        if (fraction > worstFraction || (fraction == worstFraction && error > worstError))
            worstError = error, worstFraction = fraction, worstId = id;
    }
};

double positionBound(PositionCodec codec, double voxelSize)
{
    switch (codec) {
        case PositionCodec::Fixed16:
            return voxelSize * (0.5 + kStepSlack) / 65535.0;
        case PositionCodec::Fixed8:
            return voxelSize * (0.5 + kStepSlack) / 255.0;
        case PositionCodec::Float:
            // The float offset's rounding, half an ulp of |offset| ≤ ½ voxel, plus the reader's
            // double arithmetic.
            return voxelSize * 0x1p-26 * (1.0 + 1e-5);
    }
    return 0.0;
}

double halfBound(bool half, double x) { return half ? std::max(std::abs(x) * kHalfRelative, kHalfAbsolute) : 0.0; }

double colourBound(ColorCodec codec, double c)
{
    switch (codec) {
        case ColorCodec::Float:
            return 0.0;
        case ColorCodec::Half:
            return halfBound(true, c);
        case ColorCodec::Unit8:
            return (0.5 + kStepSlack) / 255.0;
        case ColorCodec::Unit16:
            return (0.5 + kStepSlack) / 65535.0;
    }
    return 0.0;
}

std::string expectedCodec(PositionCodec c)
{
    return c == PositionCodec::Fixed16 ? "fxpt16" : c == PositionCodec::Fixed8 ? "fxpt8" : "null";
}
std::string expectedCodec(ColorCodec c)
{
    return c == ColorCodec::Half     ? "trnc"
           : c == ColorCodec::Unit8  ? "ufxpt8"
           : c == ColorCodec::Unit16 ? "ufxpt16"
                                     : "null";
}

struct CodecCase {
    std::string name;
    CacheOptions options;
};

std::ostream& operator<<(std::ostream& out, const CodecCase& c) { return out << c.name; }

CodecCase codecCase(PositionCodec p, VectorCodec v, ColorCodec c, ScalarCodec s)
{
    const CacheOptions options{
        .voxelSize = 0.1, .positionCodec = p, .velocityCodec = v, .colorCodec = c, .scalarCodec = s};
    return {std::string(codecName(p)) + "_" + std::string(codecName(v)) + "_" + std::string(codecName(c)) + "_" +
                std::string(codecName(s)),
            options};
}

class VdbCacheCodecs : public ::testing::TestWithParam<CodecCase> {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_vdb_codecs_test_" + std::to_string(::getpid()) + "_" +
                                            std::to_string(std::hash<std::string>{}(GetParam().name)));
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    fs::path mDir;
};

TEST_P(VdbCacheCodecs, EveryAttributeRoundTripsWithinItsCodecsBound)
{
    const CacheOptions& options = GetParam().options;
    const ParticleSet leaves = codecParticles(6000, /*turns=*/true, 1), smoke = codecParticles(4000, false, 2);
    const fs::path path = mDir / "codecs.0001.vdb";
    writeFrame(path, std::vector<const ParticleSet*>{&leaves, &smoke}, FrameMetadata{}, options);
    const ReadFrame frame = readFrame(path);
    ASSERT_EQ(frame.points.size(), leaves.size() + smoke.size());
    ASSERT_EQ(frame.voxelSize, 0.1);

    const bool halfVectors = options.velocityCodec == VectorCodec::Half;
    const bool halfScalars = options.scalarCodec == ScalarCodec::Half;
    const std::string vectorCodec = halfVectors ? "trnc" : "null", scalarCodec = halfScalars ? "trnc" : "null";
    EXPECT_EQ(frame.codecs, (std::map<std::string, std::string>{{"P", expectedCodec(options.positionCodec)},
                                                                {"v", vectorCodec},
                                                                {"w", vectorCodec},
                                                                {"Cd", expectedCodec(options.colorCodec)},
                                                                {"age", scalarCodec},
                                                                {"life", scalarCodec},
                                                                {"pscale", scalarCodec},
                                                                {"id", "null"},
                                                                {"orient", "null"}}));

    // Half's values below 2⁻¹⁴ are subnormal, with an absolute bound: tallied apart, so the
    // relative bound of the normal range is measured on its own.
    std::map<std::string, ErrorTally> tally;
    const auto key = [](const char* name, bool half, float x) {
        return std::string(name) + (half && std::abs(x) < 0x1p-14f ? " subnormal" : "");
    };
    const double pBound = positionBound(options.positionCodec, frame.voxelSize);
    for (const ParticleSet* set : {&leaves, &smoke}) {
        for (std::size_t i = 0; i < set->size(); ++i) {
            const std::int64_t id = set->id[i];
            const auto it = frame.points.find(id);
            ASSERT_NE(it, frame.points.end()) << "id " << id << " missing";
            const ReadAttributes& r = it->second;
            const float P[3] = {set->px[i], set->py[i], set->pz[i]}, v[3] = {set->vx[i], set->vy[i], set->vz[i]};
            const float Cd[3] = {set->cr[i], set->cg[i], set->cb[i]};
            for (int a = 0; a < 3; ++a) {
                tally["P"].add(P[a], r.P[a], pBound, id);
                tally[key("v", halfVectors, v[a])].add(v[a], r.v[a], halfBound(halfVectors, v[a]), id);
                tally[key("Cd", options.colorCodec == ColorCodec::Half, Cd[a])].add(
                    Cd[a], r.Cd[a], colourBound(options.colorCodec, Cd[a]), id);
            }
            tally["age"].add(set->age[i], r.age, halfBound(halfScalars, set->age[i]), id);
            tally["life"].add(set->life[i], r.life, halfBound(halfScalars, set->life[i]), id);
            tally["pscale"].add(set->pscale[i], r.pscale, halfBound(halfScalars, set->pscale[i]), id);
            const float q[4] = {set->tracksRotation() ? set->qx[i] : 0.0f, set->tracksRotation() ? set->qy[i] : 0.0f,
                                set->tracksRotation() ? set->qz[i] : 0.0f, set->tracksRotation() ? set->qw[i] : 1.0f};
            const float w[3] = {set->tracksRotation() ? set->wx[i] : 0.0f, set->tracksRotation() ? set->wy[i] : 0.0f,
                                set->tracksRotation() ? set->wz[i] : 0.0f};
            for (int a = 0; a < 4; ++a) tally["orient"].add(q[a], r.orient[a], 0.0, id);
            for (int a = 0; a < 3; ++a)
                tally[key("w", halfVectors, w[a])].add(w[a], r.w[a], halfBound(halfVectors, w[a]), id);
        }
    }
    for (const auto& [name, t] : tally) {
        std::cout << "[ codec    ] " << GetParam().name << " " << name << ": worst error " << t.worstError << " = "
                  << t.worstFraction << " of the bound (id " << t.worstId << ")\n";
        EXPECT_LE(t.worstFraction, 1.0) << name << ": error " << t.worstError << " at id " << t.worstId;
    }
    // Lossy codecs come close to their bounds (random inputs fill the rounding interval): a
    // codec that was not applied would leave these at 0.
    const auto nearBound = [&](const std::string& name, bool lossy) {
        if (lossy) {
            EXPECT_GT(tally[name].worstFraction, 0.8) << name << " looks lossless";
        } else {
            EXPECT_EQ(tally[name].worstError, 0.0) << name << " should be exact";
        }
    };
    if (options.positionCodec != PositionCodec::Float) nearBound("P", true);
    nearBound("v", halfVectors);
    nearBound("w", halfVectors);
    if (halfVectors) nearBound("v subnormal", true), nearBound("w subnormal", true);
    nearBound("Cd", options.colorCodec != ColorCodec::Float);
    nearBound("age", halfScalars);
    nearBound("life", halfScalars);
    nearBound("pscale", halfScalars);
    nearBound("orient", false);
}

// Every codec of every family appears in some case; the first is the default.
INSTANTIATE_TEST_SUITE_P(
    Codecs, VdbCacheCodecs,
    ::testing::Values(codecCase(PositionCodec::Fixed16, VectorCodec::Float, ColorCodec::Float, ScalarCodec::Float),
                      codecCase(PositionCodec::Fixed8, VectorCodec::Half, ColorCodec::Half, ScalarCodec::Half),
                      codecCase(PositionCodec::Float, VectorCodec::Float, ColorCodec::Unit8, ScalarCodec::Half),
                      codecCase(PositionCodec::Fixed16, VectorCodec::Half, ColorCodec::Unit16, ScalarCodec::Float)),
    [](const ::testing::TestParamInfo<CodecCase>& info) { return info.param.name; });

// The background writer frees its copy's columns as writeFrame announces them: the frame must be
// the one written from whole sets, and every announced column must really be done with (freeing
// it early would read freed memory, which the sanitizer build catches).
TEST_F(VdbCache, FreeingColumnsAsTheyAreWrittenGivesTheSameFrame)
{
    const ParticleSet smoke = codecParticles(3000, false, 1), leaves = codecParticles(2000, true, 2);
    FrameGroups groups{{"smoke", "leaves"}, {"e0", "chimney", "tree"}};
    const fs::path whole = mDir / "whole.vdb", freed = mDir / "freed.vdb";
    writeFrame(whole, {&smoke, &leaves}, FrameMetadata{}, CacheOptions{}, &groups);
    ParticleSet copies[2] = {smoke, leaves};
    std::vector<FrameColumns> announced;
    writeFrame(freed, {&copies[0], &copies[1]}, FrameMetadata{}, CacheOptions{}, &groups, [&](FrameColumns c) {
        announced.push_back(c);
        for (ParticleSet& p : copies) releaseFrameColumns(p, c);
    });
    EXPECT_TRUE(copies[0].px.empty() && copies[1].qw.empty() && copies[1].id.empty()) << "really freed";
    EXPECT_EQ(announced.size(), 8u) << "every group of columns, once";
    EXPECT_EQ(announced.back(), FrameColumns::Emitters);
    const ReadFrame a = readFrame(whole), b = readFrame(freed);
    ASSERT_EQ(a.points.size(), 5000u);
    ASSERT_EQ(b.points.size(), a.points.size());
    EXPECT_EQ(a.voxelSize, b.voxelSize);
    for (const auto& [id, pa] : a.points) {
        const ReadAttributes& pb = b.points.at(id);
        ASSERT_EQ(pa.P, pb.P) << id;
        ASSERT_EQ(pa.v, pb.v) << id;
        ASSERT_EQ(pa.Cd, pb.Cd) << id;
        ASSERT_EQ(pa.w, pb.w) << id;
        ASSERT_EQ(pa.orient, pb.orient) << id;
        ASSERT_EQ(pa.age, pb.age) << id;
        ASSERT_EQ(pa.life, pb.life) << id;
        ASSERT_EQ(pa.pscale, pb.pscale) << id;
    }
    const CacheFileInfo info = inspectCacheFile(freed);
    ASSERT_EQ(info.grids.size(), 1u);
    EXPECT_EQ(info.grids[0].groups, (std::vector<std::string>{"chimney", "e0", "leaves", "smoke", "tree"}));
}

TEST_F(VdbCache, DefaultCacheOptionsAreTheDocumentedCodecs)
{
    const CacheOptions options;
    EXPECT_EQ(options.positionCodec, PositionCodec::Fixed16);
    EXPECT_EQ(options.velocityCodec, VectorCodec::Float);
    EXPECT_EQ(options.colorCodec, ColorCodec::Float);
    EXPECT_EQ(options.scalarCodec, ScalarCodec::Float);
    EXPECT_EQ(options.upAxis, UpAxis::Z);
}

// Unit-range colours are clamped to [0, 1] (NaN to 0) and rounded to the nearest level.
TEST_F(VdbCache, UnitRangeColoursAreClampedAndRoundedToTheNearestLevel)
{
    ParticleSet set;
    set.resize(6);
    const float red[6] = {-0.5f, 1.7f, 1000.0f, std::nanf(""), 0.5f / 255.0f * 0.98f, 1.5f / 255.0f * 1.01f};
    for (std::size_t i = 0; i < 6; ++i) {
        set.px[i] = float(i), set.id[i] = std::int64_t(i), set.cr[i] = red[i], set.cg[i] = 1.0f, set.cb[i] = 0.0f;
    }
    const float expected[6] = {0.0f, 1.0f, 1.0f, 0.0f, 0.0f, 2.0f / 255.0f};
    for (ColorCodec codec : {ColorCodec::Unit8, ColorCodec::Unit16}) {
        const fs::path path = mDir / ("clamp." + std::string(codecName(codec)) + ".vdb");
        writeFrame(path, set, FrameMetadata{}, CacheOptions{.voxelSize = 1.0, .colorCodec = codec});
        const ReadFrame frame = readFrame(path);
        for (std::size_t i = 0; i < 4; ++i) {
            EXPECT_EQ(frame.points.at(std::int64_t(i)).Cd, openvdb::Vec3f(expected[i], 1.0f, 0.0f))
                << codecName(codec) << " red " << red[i];
        }
        if (codec == ColorCodec::Unit8) {  // just below and just above half a level: the nearest level
            for (std::size_t i = 4; i < 6; ++i)
                EXPECT_FLOAT_EQ(frame.points.at(std::int64_t(i)).Cd.x(), expected[i]) << "red " << red[i];
        }
    }
}

// The same particles written z-up and y-up: the y-up frame turned back with fromUpAxis is the
// z-up frame to codec precision, vectors turn exactly, orientations turn with them, and what is
// up in the engine (+z) is up in the file (+y).
TEST_F(VdbCache, AYUpFrameIsTheZUpFrameTurned)
{
    const ParticleSet leaves = codecParticles(3000, true, 1), smoke = codecParticles(2000, false, 2);
    const CacheOptions zUp{.voxelSize = 0.1};
    CacheOptions yUp = zUp;
    yUp.upAxis = UpAxis::Y;
    writeFrame(mDir / "z.vdb", std::vector<const ParticleSet*>{&leaves, &smoke}, FrameMetadata{}, zUp);
    writeFrame(mDir / "y.vdb", std::vector<const ParticleSet*>{&leaves, &smoke}, FrameMetadata{}, yUp);
    const ReadFrame z = readFrame(mDir / "z.vdb"), y = readFrame(mDir / "y.vdb");
    EXPECT_EQ(z.meta->metaValue<std::string>("up_axis"), "z");
    EXPECT_EQ(y.meta->metaValue<std::string>("up_axis"), "y");
    ASSERT_EQ(y.points.size(), z.points.size());

    const double bound = positionBound(PositionCodec::Fixed16, 0.1);
    double worstTurned = 0.0, worstNormal = 0.0, worstQuat = 0.0;
    for (const ParticleSet* set : {&leaves, &smoke}) {
        for (std::size_t i = 0; i < set->size(); ++i) {
            const ReadAttributes &ry = y.points.at(set->id[i]), &rz = z.points.at(set->id[i]);
            const Vec3d back = fromUpAxis(UpAxis::Y, Vec3d{ry.P.x(), ry.P.y(), ry.P.z()});
            const Vec3d original{set->px[i], set->py[i], set->pz[i]};
            for (int a = 0; a < 3; ++a) {
                ASSERT_LE(std::abs(back[a] - original[a]), bound) << "id " << set->id[i] << " axis " << a;
                worstTurned = std::max(worstTurned, std::abs(back[a] - rz.P[a]));
            }
            // Vectors: a permutation and a sign, exact in float.
            ASSERT_EQ(ry.v, openvdb::Vec3f(set->vx[i], set->vz[i], -set->vy[i])) << "id " << set->id[i];
            if (!set->tracksRotation()) {
                // The engine's identity, turned: an unturned body's z is up (+y) in the file.
                const Quatf still = toUpAxis(UpAxis::Y, Quatf{});
                EXPECT_EQ(ry.orient, openvdb::math::Quat<float>(still.x, still.y, still.z, still.w));
                const Vec3f up = bodyNormal(Quatf{ry.orient.w(), ry.orient.x(), ry.orient.y(), ry.orient.z()});
                EXPECT_NEAR(up.y, 1.0f, 1e-6f);
                EXPECT_EQ(rz.orient, openvdb::math::Quat<float>(0.0f, 0.0f, 0.0f, 1.0f)) << "z-up: the identity";
                EXPECT_EQ(ry.w, openvdb::Vec3f(0.0f));
                continue;
            }
            ASSERT_EQ(ry.w, openvdb::Vec3f(set->wx[i], set->wz[i], -set->wy[i])) << "id " << set->id[i];
            const Quatf q{set->qw[i], set->qx[i], set->qy[i], set->qz[i]};
            const Quatf written{ry.orient.w(), ry.orient.x(), ry.orient.y(), ry.orient.z()};
            const Quatf unturned = fromUpAxis(UpAxis::Y, written);
            worstQuat = std::max({worstQuat, double(std::abs(unturned.w - q.w)), double(std::abs(unturned.x - q.x)),
                                  double(std::abs(unturned.y - q.y)), double(std::abs(unturned.z - q.z))});
            // The written orientation turns the body normal into the written frame's normal.
            const Vec3f n = bodyNormal(written), expected = toUpAxis(UpAxis::Y, bodyNormal(q));
            worstNormal = std::max({worstNormal, double(std::abs(n.x - expected.x)), double(std::abs(n.y - expected.y)),
                                    double(std::abs(n.z - expected.z))});
        }
    }
    EXPECT_LE(worstTurned, 2.0 * bound);  // both files quantise the same point to ≤ bound
    EXPECT_LE(worstQuat, 4e-7);
    EXPECT_LE(worstNormal, 1e-6);
    std::cout << "[ up axis  ] worst |fromUpAxis(P_y) - P_z| " << worstTurned << " m, quaternion " << worstQuat
              << ", body normal " << worstNormal << "\n";
}

TEST_F(VdbCache, UpInTheEngineIsPlusYInAYUpFile)
{
    ParticleSet set;
    set.resize(3);
    const float z[3] = {1.0f, 3.0f, 1.0f}, y[3] = {0.0f, 0.0f, 5.0f};
    for (std::size_t i = 0; i < 3; ++i) {
        set.px[i] = 0.0f, set.py[i] = y[i], set.pz[i] = z[i], set.id[i] = std::int64_t(i);
        set.vx[i] = 0.0f, set.vy[i] = 0.0f, set.vz[i] = -9.81f;  // falling
    }
    writeFrame(mDir / "up.vdb", set, FrameMetadata{}, CacheOptions{.voxelSize = 0.5, .upAxis = UpAxis::Y});
    const ReadFrame frame = readFrame(mDir / "up.vdb");
    const auto& low = frame.points.at(0).P;
    const auto& high = frame.points.at(1).P;
    const auto& north = frame.points.at(2).P;
    const double tolerance = positionBound(PositionCodec::Fixed16, 0.5);
    EXPECT_NEAR(high.y() - low.y(), 2.0, 2 * tolerance) << "2 m higher in z-up is 2 m higher along +y";
    EXPECT_NEAR(low.y(), 1.0, tolerance);
    EXPECT_NEAR(low.z(), 0.0, tolerance);
    EXPECT_NEAR(north.z(), -5.0, tolerance) << "+y of the engine is −z of a y-up file";
    EXPECT_EQ(frame.points.at(0).v, openvdb::Vec3f(0.0f, -9.81f, 0.0f)) << "falling is along −y";
}

// RLIMIT_FSIZE stops a frame part-way (SIGXFSZ is ignored by reportFileSizeLimitAsError): the
// writer must say so naming the file, keep the old frame and leave no temporary.
TEST_F(VdbCache, AFileSizeLimitIsAClearErrorAndTheOldFrameSurvives)
{
    const fs::path frame = mDir / "f.0001.vdb";
    std::ofstream(frame) << "old frame";
    std::fflush(nullptr);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        reportFileSizeLimitAsError();
        const rlimit limit{200000, 200000};
        ::setrlimit(RLIMIT_FSIZE, &limit);
        ParticleSet particles;
        particles.resize(100000);
        for (std::size_t i = 0; i < particles.size(); ++i) {
            particles.px[i] = 0.001f * float(i), particles.pz[i] = std::sin(float(i));
            particles.vx[i] = std::cos(float(i)), particles.id[i] = std::int64_t(i), particles.life[i] = 1.0f;
        }
        int failures = 0;
        try {
            writeFrame(frame, particles, FrameMetadata{}, CacheOptions{});
        } catch (const RuntimeError& e) {
            const std::string m = e.what();
            failures += m.find(frame.string()) != std::string::npos && m.find("File too large") != std::string::npos;
        }
        ::_exit(failures == 1 ? 0 : 1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << "the child was killed (SIGXFSZ?) instead of reporting the limit";
    EXPECT_EQ(WEXITSTATUS(status), 0) << "the write must fail with a message naming the file and EFBIG";
    std::ifstream in(frame);
    const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(old, "old frame");
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(mDir)) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, (std::vector<std::string>{"f.0001.vdb"})) << "no temporaries left";
}

}  // namespace
}  // namespace windfx
