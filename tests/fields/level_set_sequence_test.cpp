// Level-set obstacles from a file sequence (fields/obstacles.h): a sphere written frame by frame,
// moving along x by a known step per frame. Between two frames the distance is their blend,
// linear in time; the surface moves as the spheres do (from a `v` grid, or from the change of the
// distance between frames); the wind carries the rigid motion fitted to the surface's (u·n = V·n
// on it, divergence at rounding); bad sequences are refused naming the preset's key and the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <numbers>

#include "core/errors.h"
#include "core/frame_pattern.h"
#include "core/preset_table.h"
#include "field_test_support.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

constexpr double kFps = 24.0, kStride = 0.05;  // m per source frame: 1.2 m/s along x
constexpr double kRadius = 0.8, kVoxel = 0.05;
const Vec3d kV{kStride * kFps, 0.0, 0.0};

Vec3d centreOf(double frame) { return Vec3d{-1.0, 0.2, 1.5} + (kStride * frame) * Vec3d{1.0, 0.0, 0.0}; }

// Frames first…last of "ball.####.vdb" in a folder of their own (all but `skip`).
struct SequenceFolder {
    fs::path dir;
    std::int64_t first, last;
    SequenceFolder(const std::string& name, std::int64_t first, std::int64_t last, bool withVelocity,
                   std::int64_t skip = -1, std::int64_t badVelocity = -1)
        : dir(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))), first(first), last(last)
    {
        fs::create_directories(dir);
        for (std::int64_t f = first; f <= last; ++f) {
            if (f == skip) continue;
            const bool velocity = withVelocity || f == badVelocity;
            test::writeSphereLevelSetFile(frameFile(pattern(), f), kRadius, centreOf(double(f)), kVoxel,
                                          velocity ? &kV : nullptr, f == badVelocity ? 0.04 : 0.0);
        }
    }
    ~SequenceFolder() { fs::remove_all(dir); }
    std::string pattern() const { return (dir / "ball.####.vdb").string(); }
    LevelSetObstacle obstacle(double offset = 0.0) const
    {
        return LevelSetObstacle(LevelSetSequenceDef{pattern(), first, last, kFps, offset}, "", 0.5);
    }
};

ScalarJetBlock<double> jetAt(const LevelSetObstacle& shape, const std::vector<Vec3d>& points)
{
    std::vector<double> x, y, z;
    for (const Vec3d& p : points) x.push_back(p.x), y.push_back(p.y), z.push_back(p.z);
    ScalarJetBlock<double> d;
    shape.signedDistance(PositionBlock<double>{x.data(), y.data(), z.data(), points.size()}, JetOrder::Second, d);
    return d;
}

// The largest difference of value, gradient and Hessian between two jets.
double jetDifference(const ScalarJetBlock<double>& a, const ScalarJetBlock<double>& b, std::size_t n)
{
    double worst = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
        worst = std::max(worst, std::abs(a.value[p] - b.value[p]));
        for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(a.grad[i][p] - b.grad[i][p]));
        for (int h = 0; h < 6; ++h) worst = std::max(worst, std::abs(a.hess[h][p] - b.hess[h][p]));
    }
    return worst;
}

// Points on the posed obstacle's zero set (Newton from a sphere about `centre`) with unit normals.
std::vector<std::pair<Vec3d, Vec3d>> surfaceOf(const Obstacle& posed, const Vec3d& centre, int n)
{
    std::vector<std::pair<Vec3d, Vec3d>> points;
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
        const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
        Vec3d x = centre + kRadius * Vec3d{r * std::cos(phi), r * std::sin(phi), z};
        DistanceSample d = posed.distanceAt(x);
        for (int step = 0; step < 30 && std::abs(d.distance) > 1e-13; ++step) {
            x = x - (d.distance / dot(d.gradient, d.gradient)) * d.gradient;
            d = posed.distanceAt(x);
        }
        points.push_back({x, (1.0 / length(d.gradient)) * d.gradient});
    }
    return points;
}

Eigen::Vector3d eigen(const Vec3d& v) { return {v.x, v.y, v.z}; }

TEST(LevelSetSequence, TheDistanceIsTheTwoFramesBlendedLinearlyInTime)
{
    const SequenceFolder folder("windfx_seq_blend", 1, 5, false);
    const LevelSetObstacle sequence = folder.obstacle();
    ASSERT_TRUE(sequence.isSequence());
    auto single = [&](std::int64_t f) { return LevelSetObstacle(frameFile(folder.pattern(), f), "", 0.5); };
    const LevelSetObstacle f1 = single(1), f2 = single(2), f3 = single(3), f5 = single(5);
    const std::vector<Vec3d> points =
        test::randomPoints(kJetBlock, centreOf(2.3) - Vec3d{1.2, 1.2, 1.2}, centreOf(2.3) + Vec3d{1.2, 1.2, 1.2}, 5);
    // Frame f is at t = f / fps: 2.3 frames is 0.7 of frame 2 and 0.3 of frame 3.
    const ScalarJetBlock<double> a = jetAt(f2, points), b = jetAt(f3, points);
    ScalarJetBlock<double> blend = a;
    for (std::size_t p = 0; p < points.size(); ++p) {
        blend.value[p] = 0.7 * a.value[p] + 0.3 * b.value[p];
        for (int i = 0; i < 3; ++i) blend.grad[i][p] = 0.7 * a.grad[i][p] + 0.3 * b.grad[i][p];
        for (int h = 0; h < 6; ++h) blend.hess[h][p] = 0.7 * a.hess[h][p] + 0.3 * b.hess[h][p];
    }
    EXPECT_LT(jetDifference(jetAt(sequence.at(2.3 / kFps), points), blend, points.size()), 1e-9);
    EXPECT_GT(jetDifference(a, b, points.size()), 1e-2);  // the frames do differ
    // frame_offset: the source frame at t = 0, so frame 2.3 is at 0.3 frames.
    EXPECT_LT(jetDifference(jetAt(folder.obstacle(2.0).at(0.3 / kFps), points), blend, points.size()), 1e-9);
    // Held before the first frame and after the last; the unposed shape is the first frame.
    EXPECT_EQ(jetDifference(jetAt(sequence.at(-3.0), points), jetAt(f1, points), points.size()), 0.0);
    EXPECT_EQ(jetDifference(jetAt(sequence, points), jetAt(f1, points), points.size()), 0.0);
    EXPECT_EQ(jetDifference(jetAt(sequence.at(9.0), points), jetAt(f5, points), points.size()), 0.0);
    // Continuous through a frame's time.
    const double t3 = 3.0 / kFps;
    EXPECT_LT(
        jetDifference(jetAt(sequence.at(t3 - 1e-9), points), jetAt(sequence.at(t3 + 1e-9), points), points.size()),
        1e-5);
    EXPECT_EQ(sequence.frameTimesBetween(1.5 / kFps, 4.0 / kFps), (std::vector<double>{2.0 / kFps, 3.0 / kFps}));
}

TEST(LevelSetSequence, TheSurfaceMovesAsTheFramesDo)
{
    for (const bool withGrid : {true, false}) {
        SCOPED_TRACE(withGrid ? "from the v grid" : "from the frames' motion");
        const SequenceFolder folder(withGrid ? "windfx_seq_vgrid" : "windfx_seq_derived", 1, 5, withGrid);
        const Obstacle o{folder.obstacle(), 0.5};
        ASSERT_TRUE(o.moves());
        const double t = 2.4 / kFps;
        const Obstacle posed = o.posedAt(t);
        double worstNormal = 0.0, worstWhole = 0.0;
        for (const auto& [x, n] : surfaceOf(posed, centreOf(2.4), 200)) {
            const Vec3d v = posed.velocityAt(x);
            worstNormal = std::max(worstNormal, std::abs(dot(v - kV, n)));
            worstWhole = std::max(worstWhole, length(v - kV));
        }
        // From the grid the velocity is the grid's; from the frames only its normal part is known,
        // to about Δ²/(2R) per frame (the blend of two spheres is not quite a sphere).
        if (withGrid) {
            EXPECT_LT(worstWhole, 1e-6 * length(kV));
        } else {
            EXPECT_LT(worstNormal, 0.05 * length(kV));
        }
        // The rigid fit the wind takes: the spheres' motion, without a turn.
        const RigidState carried = posed.carriedMotion();
        EXPECT_LT(length(carried.velocity - kV), 0.005 * length(kV));
        EXPECT_LT(length(carried.spin) * kRadius, 0.005 * length(kV));
        EXPECT_LT(length(carried.centre - centreOf(2.4)), kVoxel);
        // Held before the first frame: still.
        EXPECT_EQ(length(o.posedAt(-1.0).carriedMotion().velocity), 0.0);
        EXPECT_EQ(length(o.posedAt(-1.0).velocityAt(centreOf(1.0) + Vec3d{kRadius, 0.0, 0.0})), 0.0);
    }
}

// center_keys move the whole sequence: the keyed velocity adds to the frames'.
TEST(LevelSetSequence, KeysMoveTheSequenceRigidly)
{
    const SequenceFolder folder("windfx_seq_keyed", 1, 5, true);
    Obstacle o{folder.obstacle(), 0.5};
    Vec3d lo, hi;
    std::get<LevelSetObstacle>(o.shape).surfaceBounds(lo, hi);
    const Vec3d rest = 0.5 * (lo + hi), up{0.0, 0.0, 2.0};  // 2 m/s upwards
    std::vector<MotionTrack::CentreKey> keys;
    for (int k = 0; k < 4; ++k) keys.push_back({(k - 1) * 0.1, rest + ((k - 1) * 0.1) * up});
    o.motion = MotionTrack(rest, keys, {});
    const double t = 2.4 / kFps;
    const Obstacle posed = o.posedAt(t);
    const Vec3d centre = centreOf(2.4) + t * up;
    for (const auto& [x, n] : surfaceOf(posed, centre, 50)) EXPECT_LT(length(posed.velocityAt(x) - (kV + up)), 1e-6);
    EXPECT_LT(length(posed.carriedMotion().velocity - (kV + up)), 1e-3);
    EXPECT_LT(length(posed.carriedMotion().centre - centre), kVoxel);
}

TEST(LevelSetSequence, TheWindCarriesItsFittedMotion)
{
    for (const bool withGrid : {true, false}) {
        SCOPED_TRACE(withGrid ? "from the v grid" : "from the frames' motion");
        const SequenceFolder folder(withGrid ? "windfx_seq_wind_v" : "windfx_seq_wind", 1, 5, withGrid);
        UniformFlowDef breeze;
        breeze.velocity = {0.5, 0.8, 0.0};
        const WindField wind({WindTerm{UniformFlow(breeze), TimeWindow{}, std::nullopt}},
                             {Obstacle{folder.obstacle(), 0.5}});
        ASSERT_TRUE(wind.hasMovingObstacles());
        for (const double frame : {2.4, 3.7}) {
            const double t = frame / kFps;
            const Obstacle posed = wind.posedObstacles(t)[0];
            const RigidState carried = posed.carriedMotion();
            double worstFitted = 0.0, worstTrue = 0.0, fastest = 0.0;
            for (const auto& [x, n] : surfaceOf(posed, centreOf(frame), 300)) {
                const WindSample s = wind.sampleAt(x, t);
                fastest = std::max(fastest, s.velocity.norm());
                worstFitted =
                    std::max(worstFitted, std::abs((s.velocity - eigen(carried.velocityAt(x))).dot(eigen(n))));
                worstTrue = std::max(worstTrue, std::abs((s.velocity - eigen(kV)).dot(eigen(n))));
            }
            // Exactly the fitted motion's normal speed (the construction), so the spheres' own to
            // the fit's accuracy.
            EXPECT_LT(worstFitted, 1e-6 * fastest) << frame;
            EXPECT_LT(worstTrue, 0.01 * length(kV)) << frame;
            const Vec3d c = centreOf(frame);
            double worstDivergence = 0.0;
            for (const Vec3d& x : test::randomPoints(300, c - Vec3d{2, 2, 2}, c + Vec3d{2, 2, 2}, 3)) {
                const WindSample s = wind.sampleAt(x, t);
                worstDivergence = std::max(worstDivergence, std::abs(s.jacobian.trace()));
                if (posed.distanceAt(x).distance < -1e-3) {
                    EXPECT_LT((s.velocity - eigen(carried.velocityAt(x))).norm(), 1e-9) << x;
                }
            }
            EXPECT_LT(worstDivergence, 1e-9 * fastest) << frame;
        }
    }
}

TEST(LevelSetSequence, BadSequencesNameTheKeyAndTheFile)
{
    auto parse = [](const std::string& file) {
        PresetDocument doc("shape = \"level_set\"\nfile = \"" + file + "\"\n", "o.toml");
        try {
            parseObstacle(doc.root(), "", kFps);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    auto oneLine = [](const std::string& m) { return m.find('\n') == std::string::npos; };
    {
        const SequenceFolder gap("windfx_seq_gap", 1, 5, false, 3);
        const std::string message = parse(gap.pattern());
        EXPECT_EQ(message.rfind("o.toml:2:8: file: " + frameFile(gap.pattern(), 3) + ": no such file", 0), 0u)
            << message;
        EXPECT_TRUE(oneLine(message)) << message;
    }
    {
        const SequenceFolder bad("windfx_seq_badv", 1, 4, false, -1, 2);
        const std::string message = parse(bad.pattern());
        EXPECT_EQ(
            message.rfind("o.toml:2:8: file: " + frameFile(bad.pattern(), 2) + " (frame 2): the velocity grid", 0), 0u)
            << message;
        EXPECT_NE(message.find("another transform"), std::string::npos) << message;
        EXPECT_TRUE(oneLine(message)) << message;
    }
    {
        const std::string missing = (fs::temp_directory_path() / "windfx_no_such_sequence" / "x.##.vdb").string();
        const std::string message = parse(missing);
        EXPECT_EQ(message, "o.toml:2:8: file: no file matches " + missing + " (the run of '#' is the frame number)");
    }
    {
        const SequenceFolder ok("windfx_seq_ok", 1, 2, false);
        EXPECT_EQ(parse((ok.dir / "ball.##.##.vdb").string()).find("exactly one run of '#'") != std::string::npos,
                  true);
        // source_fps and frame_offset are a sequence's keys only.
        PresetDocument single("shape = \"level_set\"\nfile = \"" + frameFile(ok.pattern(), 1) + "\"\nsource_fps = 30\n",
                              "o.toml");
        EXPECT_THROW(parseObstacle(single.root(), "", kFps), InputError);
        PresetDocument keyed(
            "shape = \"level_set\"\nfile = \"" + ok.pattern() + "\"\nsource_fps = 30\nframe_offset = 1\n", "o.toml");
        const Obstacle o = parseObstacle(keyed.root(), "", kFps);
        const LevelSetSequenceDef* def = std::get<LevelSetObstacle>(o.shape).sequence();
        ASSERT_NE(def, nullptr);
        EXPECT_EQ(def->first, 1);
        EXPECT_EQ(def->last, 2);
        EXPECT_EQ(def->fps, 30.0);
        EXPECT_EQ(def->offset, 1.0);
        EXPECT_NE(o.describe().find("level-set sequence"), std::string::npos);
    }
}

TEST(FramePattern, FramesOnDiskAreThoseThePatternNames)
{
    const fs::path dir = fs::temp_directory_path() / ("windfx_frame_pattern_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    for (const char* name : {"a.0007.vdb", "a.0008.vdb", "a.12345.vdb", "a.01.vdb", "a.0009.vdb.bak", "b.0003.vdb"})
        std::ofstream(dir / name) << "x";
    const std::string pattern = (dir / "a.####.vdb").string();
    EXPECT_EQ(framesOnDisk(pattern), (std::vector<std::int64_t>{7, 8, 12345}));
    EXPECT_EQ(frameFile(pattern, 7), (dir / "a.0007.vdb").string());
    EXPECT_EQ(frameFile("shot#1/a.##.vdb", 3), "shot#1/a.03.vdb");  // only the file name's run
    EXPECT_TRUE(isFramePattern(pattern));
    EXPECT_FALSE(isFramePattern("shot#1/a.vdb"));
    EXPECT_TRUE(framesOnDisk((dir / "missing" / "a.####.vdb").string()).empty());
    fs::remove_all(dir);
}

}  // namespace
}  // namespace windfx
