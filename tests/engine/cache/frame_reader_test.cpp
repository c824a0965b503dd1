// readFrame is writeFrame's inverse: what a set of particles was written as comes back, column by
// column and by id, exactly for lossless codecs, turned back to z up from a y-up frame, with the
// metadata writeFrame was given. The expectations come from the particles written, and from
// OpenVDB's own reading of the same file.
#include "engine/cache/frame_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/errors.h"
#include "core/vdb_file_check.h"
#include "emitters/counter_rng.h"
#include "engine/cache/frame_layout_reader.h"
#include "engine/cache/frame_writer.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

class FrameReader : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_frame_reader_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    fs::path mDir;
};

// n particles of emitter `emitter` with every column filled from a counter RNG; turning sets
// carry a unit quaternion and a spin.
ParticleSet madeUp(std::size_t n, std::uint16_t emitter, bool turns, std::uint64_t seed)
{
    ParticleSet p(false, turns);
    p.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        CounterRng r(seed, emitter, i);
        auto u = [&](double lo, double hi) { return static_cast<float>(lo + (hi - lo) * r.uniform()); };
        p.px[i] = u(-5, 5), p.py[i] = u(-5, 5), p.pz[i] = u(0, 8);
        p.vx[i] = u(-3, 3), p.vy[i] = u(-3, 3), p.vz[i] = u(-3, 3);
        p.id[i] = static_cast<std::int64_t>((std::uint64_t(emitter) << 40) | i);
        p.age[i] = u(0, 2), p.life[i] = u(2, 4), p.pscale[i] = u(0.01, 0.1);
        p.cr[i] = u(0, 1), p.cg[i] = u(0, 1), p.cb[i] = u(0, 1);
        if (turns) {
            float q[4] = {u(-1, 1), u(-1, 1), u(-1, 1), u(-1, 1)};
            const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
            p.qw[i] = q[0] / norm, p.qx[i] = q[1] / norm, p.qy[i] = q[2] / norm, p.qz[i] = q[3] / norm;
            p.wx[i] = u(-9, 9), p.wy[i] = u(-9, 9), p.wz[i] = u(-9, 9);
        }
    }
    return p;
}

CacheOptions lossless(UpAxis axis)
{
    CacheOptions o;
    o.positionCodec = PositionCodec::Float;
    o.exactPositions = true;  // a power-of-two voxel: P reads back bit for bit
    o.upAxis = axis;
    return o;
}

TEST_F(FrameReader, GivesBackEveryColumnOfWhatWasWrittenByIdAndTheMetadata)
{
    for (UpAxis axis : {UpAxis::Z, UpAxis::Y}) {
        SCOPED_TRACE(std::string("up axis ") + std::string(upAxisName(axis)));
        const ParticleSet smoke = madeUp(3000, 0, false, 7), leaves = madeUp(700, 1, true, 7);
        const FrameGroups groups{{"smoke", "leaves"}, {"chimney", "tree"}};
        const FrameMetadata meta{36, 1.5, 24.0, 99, "storm", "smoke:4 leaves:6", {{"note", "a test"}}};
        const fs::path path = mDir / "f.0036.vdb";
        writeFrame(path, {&smoke, &leaves}, meta, lossless(axis), &groups);

        const FrameData frame = readFrame(path);
        ASSERT_EQ(frame.count, smoke.size() + leaves.size());
        EXPECT_EQ(frame.fileUpAxis, upAxisName(axis));
        EXPECT_EQ(frame.frame.frame, 36);
        EXPECT_EQ(frame.frame.time, 1.5);
        EXPECT_EQ(frame.frame.fps, 24.0);
        EXPECT_EQ(frame.frame.seed, 99u);
        EXPECT_EQ(frame.frame.preset, "storm");
        EXPECT_EQ(frame.frame.substeps, "smoke:4 leaves:6");
        EXPECT_EQ(frame.frame.extra, meta.extra);
        ASSERT_NE(frame.metadataEntry("windfx_version"), nullptr);

        const FrameAttribute* v = frame.attribute("v");
        const FrameAttribute* id = frame.attribute("id");
        const FrameAttribute* age = frame.attribute("age");
        const FrameAttribute* life = frame.attribute("life");
        const FrameAttribute* pscale = frame.attribute("pscale");
        const FrameAttribute* Cd = frame.attribute("Cd");
        const FrameAttribute* orient = frame.attribute("orient");
        const FrameAttribute* w = frame.attribute("w");
        ASSERT_TRUE(v && id && age && life && pscale && Cd && orient && w);
        EXPECT_EQ(v->type, "vec3s");
        EXPECT_EQ(id->type, "int64");
        EXPECT_EQ(orient->type, "quats");
        EXPECT_EQ(orient->width, 4);
        ASSERT_NE(frame.attribute("P"), nullptr);
        EXPECT_TRUE(frame.attribute("P")->values.empty()) << "P's values are x, y, z";
        const FrameGroup *smokeGroup = frame.group("smoke"), *leavesGroup = frame.group("leaves");
        const FrameGroup *chimney = frame.group("chimney"), *tree = frame.group("tree");
        ASSERT_TRUE(smokeGroup && leavesGroup && chimney && tree);

        std::map<std::int64_t, std::size_t> at;
        for (std::size_t n = 0; n < frame.count; ++n) EXPECT_TRUE(at.emplace(id->integers[n], n).second);
        auto check = [&](const ParticleSet& p, const FrameGroup* kind, const FrameGroup* emitter) {
            for (std::size_t i = 0; i < p.size(); ++i) {
                const auto it = at.find(p.id[i]);
                ASSERT_NE(it, at.end()) << "id " << p.id[i];
                const std::size_t n = it->second;
                ASSERT_EQ(frame.x[n], p.px[i]) << "id " << p.id[i];
                ASSERT_EQ(frame.y[n], p.py[i]);
                ASSERT_EQ(frame.z[n], p.pz[i]);
                ASSERT_EQ(v->values[3 * n], p.vx[i]);
                ASSERT_EQ(v->values[3 * n + 1], p.vy[i]);
                ASSERT_EQ(v->values[3 * n + 2], p.vz[i]);
                ASSERT_EQ(age->values[n], p.age[i]);
                ASSERT_EQ(life->values[n], p.life[i]);
                ASSERT_EQ(pscale->values[n], p.pscale[i]);
                ASSERT_EQ(Cd->values[3 * n], p.cr[i]);
                ASSERT_EQ(Cd->values[3 * n + 2], p.cb[i]);
                ASSERT_EQ(kind->members[n], 1);
                ASSERT_EQ(emitter->members[n], 1);
                if (p.tracksRotation()) {
                    // The y-up turn of a quaternion is a product with cos 45°: back within rounding.
                    const float* q = &orient->values[4 * n];
                    ASSERT_NEAR(q[3], p.qw[i], 1e-6f);
                    ASSERT_NEAR(q[0], p.qx[i], 1e-6f);
                    ASSERT_NEAR(q[1], p.qy[i], 1e-6f);
                    ASSERT_NEAR(q[2], p.qz[i], 1e-6f);
                    ASSERT_EQ(w->values[3 * n], p.wx[i]);
                    ASSERT_EQ(w->values[3 * n + 1], p.wy[i]);
                    ASSERT_EQ(w->values[3 * n + 2], p.wz[i]);
                } else {
                    ASSERT_NEAR(orient->values[4 * n + 3], 1.0f, 1e-6f) << "the identity for kinds that do not turn";
                }
            }
        };
        check(smoke, smokeGroup, chimney);
        check(leaves, leavesGroup, tree);
        std::size_t inSmoke = 0;
        for (std::uint8_t m : smokeGroup->members) inSmoke += m;
        EXPECT_EQ(inSmoke, smoke.size());
    }
}

// The points come in the file's own order, as OpenVDB iterates them.
TEST_F(FrameReader, ReadsPointsInOpenVdbsOrder)
{
    openvdb::initialize();
    const ParticleSet p = madeUp(5000, 2, false, 3);
    const fs::path path = mDir / "f.0001.vdb";
    writeFrame(path, p, FrameMetadata{1, 0.0, 24.0, 1, "t", "", {}}, CacheOptions{});
    const FrameData frame = readFrame(path);
    openvdb::io::File file(path.string());
    file.open(false);
    const auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
    file.close();
    std::size_t n = 0;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::points::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        const openvdb::points::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P"));
        for (auto idx = leaf->beginIndexOn(); idx; ++idx, ++n) {
            ASSERT_LT(n, frame.count);
            ASSERT_EQ(frame.attribute("id")->integers[n], id.get(*idx));
            const openvdb::Vec3d world = grid->transform().indexToWorld(idx.getCoord().asVec3d() + P.get(*idx));
            ASSERT_EQ(frame.x[n], static_cast<float>(world.x()));
        }
    }
    EXPECT_EQ(n, frame.count);
    EXPECT_EQ(frame.voxelSize, grid->voxelSize()[0]);
}

TEST_F(FrameReader, ReadsOnlyTheAttributesAskedFor)
{
    const ParticleSet p = madeUp(100, 0, false, 1);
    const fs::path path = mDir / "f.0001.vdb";
    writeFrame(path, p, FrameMetadata{}, CacheOptions{});
    const std::vector<std::string> only{"age"};
    const FrameData frame = readFrame(path, &only);
    EXPECT_EQ(frame.x.size(), 100u);
    EXPECT_EQ(frame.attribute("age")->values.size(), 100u);
    EXPECT_TRUE(frame.attribute("v")->values.empty());
    EXPECT_TRUE(frame.attribute("id")->integers.empty());
}

TEST_F(FrameReader, RefusesWhatIsNoPointFrameWithTheFileNamed)
{
    auto message = [](const fs::path& path) {
        try {
            readFrame(path);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    const fs::path missing = mDir / "missing.vdb";
    EXPECT_EQ(message(missing), missing.string() + ": no such file");
    const fs::path text = mDir / "text.vdb";
    std::ofstream(text) << "not a VDB file at all";
    EXPECT_NE(message(text).find(text.string() + ": not a readable VDB file"), std::string::npos) << message(text);
    openvdb::initialize();
    const fs::path fog = mDir / "fog.vdb";
    openvdb::io::File(fog.string()).write({openvdb::FloatGrid::create()});
    EXPECT_NE(message(fog).find("no grid named \"points\""), std::string::npos) << message(fog);
    const ParticleSet p = madeUp(10, 0, false, 1);
    const fs::path sideways = mDir / "x.vdb";
    FrameMetadata meta;
    writeFrame(sideways, p, meta, CacheOptions{});
    // Rewrite its up_axis as OpenVDB would let any tool do.
    openvdb::io::File in(sideways.string());
    in.open(false);
    openvdb::GridPtrVecPtr grids = in.getGrids();
    openvdb::MetaMap::Ptr fileMeta = in.getMetadata();
    in.close();
    fileMeta->removeMeta("up_axis");
    fileMeta->insertMeta("up_axis", openvdb::StringMetadata("x"));
    openvdb::io::File(sideways.string()).write(*grids, *fileMeta);
    EXPECT_NE(message(sideways).find("up_axis metadata \"x\""), std::string::npos) << message(sideways);
}

// The same floats, bit for bit (NaNs and signed zeros too).
template <class T>
bool sameBits(const T& a, const T& b)
{
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(typename T::value_type)) == 0);
}

void expectSameFrame(const FrameData& a, const FrameData& b)
{
    ASSERT_EQ(a.count, b.count);
    EXPECT_EQ(a.voxelSize, b.voxelSize);
    EXPECT_TRUE(sameBits(a.x, b.x) && sameBits(a.y, b.y) && sameBits(a.z, b.z)) << "positions";
    ASSERT_EQ(a.attributes.size(), b.attributes.size());
    for (std::size_t k = 0; k < a.attributes.size(); ++k) {
        const FrameAttribute &p = a.attributes[k], &q = b.attributes[k];
        SCOPED_TRACE(p.name);
        EXPECT_EQ(p.name, q.name);
        EXPECT_EQ(p.type, q.type);
        EXPECT_EQ(p.codec, q.codec);
        EXPECT_EQ(p.width, q.width);
        EXPECT_TRUE(sameBits(p.values, q.values));
        EXPECT_TRUE(sameBits(p.doubles, q.doubles));
        EXPECT_TRUE(sameBits(p.integers, q.integers));
    }
    ASSERT_EQ(a.groups.size(), b.groups.size());
    for (std::size_t k = 0; k < a.groups.size(); ++k) {
        EXPECT_EQ(a.groups[k].name, b.groups[k].name);
        EXPECT_EQ(a.groups[k].members, b.groups[k].members) << a.groups[k].name;
    }
    EXPECT_EQ(a.skipped, b.skipped);
    EXPECT_EQ(a.fileUpAxis, b.fileUpAxis);
    EXPECT_EQ(a.frame.frame, b.frame.frame);
    EXPECT_EQ(a.frame.extra, b.frame.extra);
    ASSERT_EQ(a.metadata.size(), b.metadata.size());
}

// Whether readFrame decodes the file from its bytes rather than through OpenVDB.
bool decodedDirectly(const fs::path& path, const std::vector<std::string>* only = nullptr)
{
    const CheckedVdbFile file(path, {"points"}, "points");
    return file.pointGridLayout() && canDecodeFromLayout(*file.pointGridLayout(), only);
}

void giveHits(ParticleSet& p, std::uint64_t seed)
{
    p.setTracksHits(true);
    for (std::size_t i = 0; i < p.size(); i += 3) {
        CounterRng r(seed, 9, i);
        auto u = [&](double lo, double hi) { return static_cast<float>(lo + (hi - lo) * r.uniform()); };
        p.hitpx[i] = u(-5, 5), p.hitpy[i] = u(-5, 5), p.hitpz[i] = u(0, 8);
        p.hitnx[i] = 0.0f, p.hitny[i] = 0.6f, p.hitnz[i] = 0.8f;
        p.hitvx[i] = u(-1, 1), p.hitvy[i] = u(-1, 1), p.hitvz[i] = u(-1, 1);
        p.hittime[i] = u(0, 1);
    }
}

// Every codec of every attribute, both up axes, hits or none, groups, sets whose arrays are all one
// value (stored once per leaf), a frame of one point (pages OpenVDB pads) and one of several pages
// per attribute: the frame decoded from its bytes is the frame read through OpenVDB, bit for bit.
TEST_F(FrameReader, DecodesEveryCodecFromTheFilesBytesAsOpenVdbReadsIt)
{
    int combination = 0;
    for (PositionCodec position : {PositionCodec::Fixed16, PositionCodec::Fixed8, PositionCodec::Float})
        for (VectorCodec vector : {VectorCodec::Float, VectorCodec::Half})
            for (ColorCodec color : {ColorCodec::Float, ColorCodec::Half, ColorCodec::Unit8, ColorCodec::Unit16})
                for (ScalarCodec scalar : {ScalarCodec::Float, ScalarCodec::Half})
                    for (UpAxis axis : {UpAxis::Z, UpAxis::Y}) {
                        ++combination;
                        SCOPED_TRACE("combination " + std::to_string(combination));
                        CacheOptions o;
                        o.positionCodec = position, o.velocityCodec = vector, o.colorCodec = color;
                        o.scalarCodec = scalar, o.upAxis = axis, o.hitAttributes = combination % 3 == 0;
                        ParticleSet smoke = madeUp(2000 + 37 * std::size_t(combination), 0, false, 5);
                        ParticleSet leaves = madeUp(300, 1, true, 5);
                        if (o.hitAttributes) giveHits(smoke, 1), giveHits(leaves, 2);
                        if (combination % 4 == 0) {
                            // One value for every point: OpenVDB stores such arrays once per leaf.
                            std::fill(smoke.pscale.begin(), smoke.pscale.end(), 0.25f);
                            std::fill(leaves.pscale.begin(), leaves.pscale.end(), 0.25f);
                            std::fill(smoke.vx.begin(), smoke.vx.end(), 1.0f);
                            std::fill(leaves.vx.begin(), leaves.vx.end(), 1.0f);
                        }
                        const FrameGroups groups{{"smoke", "leaves"}, {"chimney", "tree"}};
                        const fs::path path = mDir / ("c" + std::to_string(combination) + ".vdb");
                        writeFrame(path, {&smoke, &leaves}, FrameMetadata{3, 0.125, 24.0, 7, "t", "", {}}, o, &groups);
                        ASSERT_TRUE(decodedDirectly(path));
                        expectSameFrame(readFrame(path), readFrameThroughOpenVdb(path));
                        const std::vector<std::string> only{"Cd"};
                        expectSameFrame(readFrame(path, &only), readFrameThroughOpenVdb(path, &only));
                    }
    for (std::size_t n : {std::size_t(1), std::size_t(300000)}) {
        SCOPED_TRACE(std::to_string(n) + " points");
        const ParticleSet p = madeUp(n, 3, false, 11);
        const fs::path path = mDir / ("n" + std::to_string(n) + ".vdb");
        writeFrame(path, p, FrameMetadata{}, CacheOptions{});
        ASSERT_TRUE(decodedDirectly(path));
        const CheckedVdbFile file(path, {"points"}, "points");
        const PointGridLayout& layout = *file.pointGridLayout();
        for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
            if (layout.attributes[a].name == "v") {
                EXPECT_EQ(layout.pages[a].size() > 1, n > 1) << "several pages of v";
            }
        }
        expectSameFrame(readFrame(path), readFrameThroughOpenVdb(path));
    }
}

// What OpenVDB itself writes is decoded the same way; what the layout cannot describe (here a
// transform with a translation) is read through OpenVDB, with the same columns.
TEST_F(FrameReader, DecodesOpenVdbsOwnFilesAndReadsTheRestThroughIt)
{
    openvdb::initialize();
    const ParticleSet p = madeUp(4000, 0, false, 13);
    const fs::path path = mDir / "f.vdb";
    writeFrame(path, p, FrameMetadata{}, CacheOptions{});
    const FrameData ours = readFrame(path);
    auto rewrite = [&](const fs::path& to, bool translate) {
        openvdb::io::File in(path.string());
        in.open(false);
        openvdb::GridPtrVecPtr grids = in.getGrids();
        openvdb::MetaMap::Ptr meta = in.getMetadata();
        in.close();
        if (translate) (*grids)[0]->transform().postTranslate(openvdb::Vec3d(0.5, 0.0, 0.0));
        openvdb::io::File(to.string()).write(*grids, *meta);
    };
    const fs::path again = mDir / "again.vdb", moved = mDir / "moved.vdb";
    rewrite(again, false);
    rewrite(moved, true);
    ASSERT_TRUE(decodedDirectly(again));
    expectSameFrame(readFrame(again), ours);
    EXPECT_FALSE(decodedDirectly(moved));
    const FrameData shifted = readFrame(moved);
    expectSameFrame(shifted, readFrameThroughOpenVdb(moved));
    ASSERT_EQ(shifted.count, ours.count);
    EXPECT_NEAR(shifted.x[0], ours.x[0] + 0.5f, 1e-5f);
}

}  // namespace
}  // namespace windfx
