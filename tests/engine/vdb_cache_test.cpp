#include "engine/vdb_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointGroup.h>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/errors.h"
#include "engine/simulation.h"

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
    scene.emitters[0].def.rate = 5000.0;
    Simulation sim(std::move(scene));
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
    writeFrame(path, particles, FrameMetadata{12, 0.5, 24.0, 77, "smoke", ""}, CacheOptions{});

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
        ASSERT_EQ(r.pscale, particles.pscale[i]);
        ASSERT_EQ(r.Cd, openvdb::Vec3f(particles.cr[i], particles.cg[i], particles.cb[i]));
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
    for (EmitterEntry& e : scene.emitters) e.def.rate = 2000.0;
    Simulation sim(std::move(scene));
    for (int f = 0; f < 6; ++f) sim.advanceFrame();
    const FrameGroups groups{{"smoke", "dust"}, {"chimney", "devil_dust"}};
    const fs::path path = mDir / "g.0006.vdb";
    writeFrame(path, sim.particleSets(), FrameMetadata{}, CacheOptions{}, &groups);

    std::map<std::string, std::int64_t> ownerOf;  // each id's kind from the simulation
    for (const Population& p : sim.populations())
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
    writeFrame(mDir / "a.0001.vdb", simulatedParticles(), FrameMetadata{1, 1 / 24.0, 24.0, 1, "a", ""}, CacheOptions{});
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(mDir)) names.push_back(entry.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"a.0001.vdb"});
}

TEST_F(VdbCache, WritesAnEmptyFrame)
{
    const fs::path path = mDir / "empty.0001.vdb";
    writeFrame(path, ParticleSet{}, FrameMetadata{1, 1 / 24.0, 24.0, 1, "empty", ""}, CacheOptions{});
    const CacheFileInfo info = inspectCacheFile(path);
    ASSERT_EQ(info.grids.size(), 1u);
    EXPECT_EQ(info.grids[0].name, "points");
    EXPECT_EQ(info.grids[0].pointCount, 0u);
}

TEST_F(VdbCache, InspectReportsPointsAttributesAndBounds)
{
    const ParticleSet particles = simulatedParticles();
    const fs::path path = mDir / "s.0001.vdb";
    writeFrame(path, particles, FrameMetadata{1, 1 / 24.0, 24.0, 1, "s", ""}, CacheOptions{0.05, 8});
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
    scene.emitters.push_back(loadScene("smoke").emitters[0]);
    scene.emitters.back().def.name = "plume";
    scene.emitters.back().def.rate = 2000.0;
    Simulation sim(std::move(scene));
    for (int f = 0; f < 30; ++f) sim.advanceFrame();
    const ParticleSet& leaves = sim.particles(ParticleKind::Leaves);
    ASSERT_GT(leaves.size(), 50u);
    ASSERT_GT(sim.particles(ParticleKind::Smoke).size(), 100u);
    const fs::path path = mDir / "leaves.0030.vdb";
    writeFrame(path, sim.particleSets(), FrameMetadata{}, CacheOptions{});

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
