// [cache] hit_attributes: dust thrown at a box that drives along x at 2 m/s, with a still sphere
// beside it that nothing reaches. Every written frame holds Houdini's hitpos, hitnml, hitv and
// hittime for the particles that hit in it (on the moving box's surface, its outward face normal,
// its velocity, a time inside the frame) and −1 and zeros for the others; a y-up cache turns them;
// off, no frame has them and the particles are the same; `run --json` counts the hits per
// obstacle as the simulation does; a resumed run and a merged sharded run give the same frames.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>

#include <cmath>
#include <map>
#include <regex>

#include "engine/cache/frame_reader.h"
#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"
#include "tests/cli/cli_runner.h"

namespace windfx::test {
namespace {

namespace fs = std::filesystem;

constexpr double kFps = 24.0;
constexpr double kBoxSpeed = 2.0;  // m/s along x, from t = 0 to 2 s
constexpr double kHalf = 0.5;      // m, the box's half size

// The box's centre key beyond each end of [0, 2] s keeps its velocity constant in between
// (Catmull–Rom tangents equal to the chords; motion_track.h).
const char* const kPreset = R"([scene]
name = "hits"
fps = 24
frames = [1, 6]
substeps = 2
seed = 3

[time_step]
cohorts = 2

[domain]
min = [-10.0, -10.0, -10.0]
max = [10.0, 10.0, 10.0]

[dust]
brownian = 0.0
drag = 0.5
collision = "bounce"
restitution = 0.5
friction = 0.0

[[wind.uniform]]
velocity = [0.0, 0.0, 0.0]

[[wind.obstacle]]
shape = "box"
center = [0.0, 0.0, 0.0]
half_size = [0.5, 0.5, 0.5]
influence = 0.2
center_keys = [[-1, [-2.0, 0.0, 0.0]], [0, [0.0, 0.0, 0.0]], [1, [2.0, 0.0, 0.0]], [2, [4.0, 0.0, 0.0]], [3, [6.0, 0.0, 0.0]]]

[[wind.obstacle]]
shape = "sphere"
center = [0.0, 6.0, 0.0]
radius = 0.5
influence = 0.2

[[emitter]]
name = "thrower"
kind = "dust"
shape = "point"
center = [3.0, 0.0, 0.0]
direction = [-1.0, 0.0, 0.0]
speed = 20.0
cone_angle = 5.0
rate = 3000
lifetime = 5.0
pscale = 0.01
)";

struct HitPoint {
    float P[3], hitpos[3], hitnml[3], hitv[3], hittime;
};

// A frame's points by id, with their hit attributes (zeros and −1 when the frame has none).
struct HitFrame {
    FrameData data;
    std::map<std::int64_t, HitPoint> points;
    bool hasHits = false;
};

HitFrame readHitFrame(const fs::path& path)
{
    HitFrame f;
    f.data = readFrame(path);
    const FrameAttribute* id = f.data.attribute("id");
    const FrameAttribute *hitpos = f.data.attribute("hitpos"), *hitnml = f.data.attribute("hitnml");
    const FrameAttribute *hitv = f.data.attribute("hitv"), *hittime = f.data.attribute("hittime");
    f.hasHits = hitpos && hitnml && hitv && hittime;
    if (!id) return f;
    for (std::size_t n = 0; n < f.data.count; ++n) {
        HitPoint p{{f.data.x[n], f.data.y[n], f.data.z[n]}, {}, {}, {}, -1.0f};
        if (f.hasHits) {
            for (int a = 0; a < 3; ++a) {
                p.hitpos[a] = hitpos->values[3 * n + a];
                p.hitnml[a] = hitnml->values[3 * n + a];
                p.hitv[a] = hitv->values[3 * n + a];
            }
            p.hittime = hittime->values[n];
        }
        f.points[id->integers[n]] = p;
    }
    return f;
}

std::string frameName(const std::string& folder, int f) { return folder + "/hits.000" + std::to_string(f) + ".vdb"; }

std::string withoutUuid(std::string bytes)
{
    static const std::regex uuid("[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}");
    std::smatch match;
    if (std::regex_search(bytes, match, uuid)) bytes.replace(match.position(0), match.length(0), 36, '0');
    return bytes;
}

class HitAttributes : public WorkFolderTest {
protected:
    void SetUp() override
    {
        WorkFolderTest::SetUp();
        std::ofstream(work() / "hits.toml") << kPreset;
    }
    // `windfx run hits.toml` with hit_attributes on (unless `hits` is false) and `extra` options.
    CommandResult runHits(const std::string& out, const std::string& extra = "", bool hits = true)
    {
        return windfx("run hits.toml --quiet --threads 2 --out " + out + "/hits.####.vdb" +
                      (hits ? " --set cache.hit_attributes=true" : "") + (extra.empty() ? "" : " " + extra));
    }
};

TEST_F(HitAttributes, FramesHoldEachHitOnTheMovingBoxAndNoHitForTheOthers)
{
    const CommandResult r = runHits("z");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::size_t hitters = 0, others = 0;
    for (int f = 1; f <= 6; ++f) {
        SCOPED_TRACE("frame " + std::to_string(f));
        const HitFrame frame = readHitFrame(work() / frameName("z", f));
        ASSERT_TRUE(frame.hasHits);
        for (const char* name : {"hitpos", "hitnml", "hitv"}) {
            EXPECT_EQ(frame.data.attribute(name)->type, "vec3s") << name;
            EXPECT_EQ(frame.data.attribute(name)->codec, "null") << name;
        }
        EXPECT_EQ(frame.data.attribute("hittime")->type, "float");
        const double t0 = (f - 1) / kFps, t1 = f / kFps;
        std::size_t worst = 0;
        for (const auto& [id, p] : frame.points) {
            if (p.hittime == -1.0f) {
                ++others;
                for (int a = 0; a < 3; ++a) {
                    EXPECT_EQ(p.hitpos[a], 0.0f) << id;
                    EXPECT_EQ(p.hitnml[a], 0.0f) << id;
                    EXPECT_EQ(p.hitv[a], 0.0f) << id;
                }
                continue;
            }
            ++hitters;
            EXPECT_GE(p.hittime, float(t0) - 1e-6f) << id;
            EXPECT_LE(p.hittime, float(t1) + 1e-6f) << id;
            // The box where it was at the hit: hitpos on its surface, hitnml its face's outward
            // normal there, hitv its velocity.
            const double c[3] = {kBoxSpeed * p.hittime, 0.0, 0.0};
            double outside = -1e9, normalLength = 0.0, along = 0.0;
            int face = -1;
            for (int a = 0; a < 3; ++a) {
                const double d = std::abs(p.hitpos[a] - c[a]) - kHalf;
                if (d > outside) outside = d, face = a;
                normalLength += double(p.hitnml[a]) * p.hitnml[a];
                along += double(p.hitnml[a]) * (p.hitpos[a] - c[a]);
            }
            if (std::abs(outside) > 1e-4 && ++worst <= 3) ADD_FAILURE() << id << ": hitpos " << outside << " m off";
            EXPECT_NEAR(std::sqrt(normalLength), 1.0, 1e-5) << id;
            EXPECT_GT(along, 0.0) << id << ": hitnml points into the box";
            EXPECT_NEAR(std::abs(p.hitnml[face]), 1.0, 1e-5) << id << ": not the face's normal";
            EXPECT_NEAR(p.hitv[0], kBoxSpeed, 1e-4) << id;
            EXPECT_NEAR(p.hitv[1], 0.0, 1e-4) << id;
            EXPECT_NEAR(p.hitv[2], 0.0, 1e-4) << id;
            // Bounced: it ends outside the box, where the box is at the frame's time.
            double inside = 1e9;
            for (int a = 0; a < 3; ++a)
                inside = std::min(inside, kHalf - std::abs(p.P[a] - (a == 0 ? kBoxSpeed * t1 : 0.0)));
            EXPECT_LT(inside, 1e-6) << id << ": inside the box";
        }
    }
    // The dust reaches the box from frame 3 on (20 m/s over 2.5 m, the box closing at 2 m/s).
    EXPECT_GT(hitters, 100u);
    EXPECT_GT(others, 100u);
    // The cache contract holds the hit attributes too (hit_time among its checks).
    const CommandResult check = windfx("inspect z --check");
    EXPECT_EQ(check.exitCode, 0) << check.out << check.err;
}

TEST_F(HitAttributes, AYUpCacheTurnsThemAsItTurnsPAndV)
{
    ASSERT_EQ(runHits("z").exitCode, 0);
    const CommandResult r = runHits("y", "--up y");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::size_t hitters = 0;
    for (int f = 3; f <= 6; ++f) {
        SCOPED_TRACE("frame " + std::to_string(f));
        const HitFrame z = readHitFrame(work() / frameName("z", f)), y = readHitFrame(work() / frameName("y", f));
        ASSERT_EQ(y.data.fileUpAxis, "y");
        ASSERT_EQ(y.points.size(), z.points.size());
        // The reader turns a y-up frame back: the same values only if the writer turned them.
        for (const auto& [id, p] : z.points) {
            const HitPoint& q = y.points.at(id);
            ASSERT_EQ(q.hittime, p.hittime) << id;
            hitters += p.hittime >= 0.0f;
            for (int a = 0; a < 3; ++a) {
                EXPECT_FLOAT_EQ(q.hitpos[a], p.hitpos[a]) << id;
                EXPECT_FLOAT_EQ(q.hitnml[a], p.hitnml[a]) << id;
                EXPECT_FLOAT_EQ(q.hitv[a], p.hitv[a]) << id;
            }
        }
    }
    EXPECT_GT(hitters, 100u);
    // In the file itself hitpos is turned as P is: (x, y, z) → (x, z, −y).
    openvdb::initialize();
    openvdb::io::File file((work() / frameName("y", 6)).string());
    file.open();
    const auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(file.readGrid("points"));
    file.close();
    const HitFrame z = readHitFrame(work() / frameName("z", 6));
    std::size_t compared = 0;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::points::AttributeHandle<std::int64_t> id(leaf->constAttributeArray("id"));
        const openvdb::points::AttributeHandle<openvdb::Vec3f> hitpos(leaf->constAttributeArray("hitpos"));
        for (auto idx = leaf->beginIndexOn(); idx; ++idx) {
            const HitPoint& p = z.points.at(id.get(*idx));
            if (p.hittime < 0.0f) continue;
            const openvdb::Vec3f written = hitpos.get(*idx);
            EXPECT_EQ(written.x(), p.hitpos[0]);
            EXPECT_EQ(written.y(), p.hitpos[2]);
            EXPECT_EQ(written.z(), -p.hitpos[1]);
            ++compared;
        }
    }
    EXPECT_GT(compared, 10u);
}

TEST_F(HitAttributes, OffNoFrameHasThemAndTheParticlesAreTheSame)
{
    ASSERT_EQ(runHits("on").exitCode, 0);
    const CommandResult r = runHits("off", "", /*hits=*/false);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (int f = 1; f <= 6; ++f) {
        SCOPED_TRACE("frame " + std::to_string(f));
        const HitFrame on = readHitFrame(work() / frameName("on", f)), off = readHitFrame(work() / frameName("off", f));
        for (const char* name : {"hitpos", "hitnml", "hitv", "hittime"}) {
            EXPECT_EQ(off.data.attribute(name), nullptr) << name;
            EXPECT_NE(on.data.attribute(name), nullptr) << name;
        }
        ASSERT_EQ(on.points.size(), off.points.size());
        for (const auto& [id, p] : off.points) {
            const HitPoint& q = on.points.at(id);
            for (int a = 0; a < 3; ++a) EXPECT_EQ(q.P[a], p.P[a]) << id;
        }
    }
}

TEST_F(HitAttributes, RunJsonCountsTheHitsOfEachObstacleAsTheSimulationDoes)
{
    const CommandResult r = runHits("j", "--json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m,
                                  std::regex("\"collisions\":([0-9]+),\"obstacles\":\\["
                                             "\\{\"index\":0,\"shape\":\"box\",\"moving\":true,\"hits\":([0-9]+)\\},"
                                             "\\{\"index\":1,\"shape\":\"sphere\",\"moving\":false,\"hits\":([0-9]+)\\}"
                                             "\\]")))
        << r.out;
    const std::uint64_t collisions = std::stoull(m[1]), box = std::stoull(m[2]), sphere = std::stoull(m[3]);

    SceneDef scene = loadScene((work() / "hits.toml").string(), {"cache.hit_attributes=true"});
    Simulation simulation(scene.simulation);
    while (simulation.frame() < 6) simulation.advanceFrame();
    const std::vector<std::uint64_t> hits = simulation.hitsPerObstacle();
    ASSERT_EQ(hits.size(), 2u);
    EXPECT_EQ(box, hits[0]);
    EXPECT_EQ(sphere, hits[1]);
    EXPECT_EQ(collisions, simulation.collisions());
    EXPECT_EQ(box + sphere, collisions);
    EXPECT_EQ(sphere, 0u) << "nothing is thrown at the sphere";
    // A particle hits at most once per step, and a frame keeps its last hit: the frames' hitters
    // are at most the hits, and at least one per frame's worth of steps.
    std::uint64_t hitters = 0;
    for (int f = 1; f <= 6; ++f)
        for (const auto& [id, p] : readHitFrame(work() / frameName("j", f)).points) hitters += p.hittime >= 0.0f;
    EXPECT_GT(hitters, 100u);
    EXPECT_LE(hitters, box);
    // Still counted without the attributes.
    const CommandResult off = runHits("k", "--json", /*hits=*/false);
    ASSERT_EQ(off.exitCode, 0) << off.err;
    EXPECT_NE(off.out.find("\"collisions\":" + std::to_string(collisions) + ","), std::string::npos) << off.out;
}

TEST_F(HitAttributes, AResumedRunWritesTheUninterruptedFrames)
{
    ASSERT_EQ(runHits("ref", "--frames 1-6").exitCode, 0);
    ASSERT_EQ(runHits("c", "--frames 1-3").exitCode, 0);
    const CommandResult resumed = runHits("c", "--frames 1-6 --resume");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    std::size_t hitters = 0;
    for (int f = 1; f <= 6; ++f) {
        const std::string name = frameName("c", f).substr(2);
        EXPECT_TRUE(withoutUuid(fileContents(work() / "c" / name)) == withoutUuid(fileContents(work() / "ref" / name)))
            << name << " differs from the uninterrupted run";
        if (f > 3)
            for (const auto& [id, p] : readHitFrame(work() / "c" / name).points) hitters += p.hittime >= 0.0f;
    }
    EXPECT_GT(hitters, 100u) << "the resumed frames hold hits";
    // The states too, but for the fingerprint of the command (its output folder differs) and the
    // digest over it: "WFXSTATE", version, 0, fingerprint, …, digest.
    const std::string a = fileContents(work() / "c" / ".hits.####.vdb.state");
    const std::string b = fileContents(work() / "ref" / ".hits.####.vdb.state");
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 32u);
    EXPECT_TRUE(a.substr(24, a.size() - 32) == b.substr(24, b.size() - 32)) << "the saved states differ";
}

TEST_F(HitAttributes, MergedShardsCarryThem)
{
    ASSERT_EQ(runHits("whole").exitCode, 0);
    for (int r = 0; r < 2; ++r) ASSERT_EQ(runHits("p", "--shard " + std::to_string(r) + "/2").exitCode, 0);
    const CommandResult merge = windfx("merge p/hits.####.vdb --remove-parts --quiet");
    ASSERT_EQ(merge.exitCode, 0) << merge.err;
    std::size_t hitters = 0;
    for (int f = 1; f <= 6; ++f) {
        SCOPED_TRACE("frame " + std::to_string(f));
        const HitFrame whole = readHitFrame(work() / frameName("whole", f));
        const HitFrame merged = readHitFrame(work() / frameName("p", f));
        ASSERT_TRUE(merged.hasHits);
        ASSERT_EQ(merged.points.size(), whole.points.size());
        for (const auto& [id, p] : whole.points) {
            const HitPoint& q = merged.points.at(id);
            hitters += p.hittime >= 0.0f;
            EXPECT_EQ(q.hittime, p.hittime) << id;
            for (int a = 0; a < 3; ++a) {
                EXPECT_EQ(q.hitpos[a], p.hitpos[a]) << id;
                EXPECT_EQ(q.hitnml[a], p.hitnml[a]) << id;
                EXPECT_EQ(q.hitv[a], p.hitv[a]) << id;
            }
        }
    }
    EXPECT_GT(hitters, 100u);
}

}  // namespace
}  // namespace windfx::test
