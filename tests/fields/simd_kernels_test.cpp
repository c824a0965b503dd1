#include "fields/simd_kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "emitters/births.h"
#include "emitters/counter_rng.h"
#include "fields/gradient_noise.h"
#include "fields/line_vortex.h"
#include "fields/obstacle_gauge.h"
#include "fields/obstacles.h"
#include "fields/uniform_flow.h"

namespace windfx {
namespace {

// The tolerance every path meets against the double reference, relative to the octaves' summed
// scales (|n| ≤ 1.5 and |∇n| ≤ 4 for one octave): float rounding of the fade, the weights and
// an 8-corner sum, with or without FMA contraction.
constexpr double kRelativeTolerance = 1e-6;

// n points uniform in the cube [−5, 5]³, from counter stream `seed`.
std::array<std::vector<float>, 3> pointsInCube(std::size_t n, std::uint64_t seed)
{
    CounterRng rng(seed, 0, 0);
    std::array<std::vector<float>, 3> p{std::vector<float>(n), std::vector<float>(n), std::vector<float>(n)};
    for (std::size_t i = 0; i < n; ++i)
        p[0][i] = float(rng.uniform(-5, 5)), p[1][i] = float(rng.uniform(-5, 5)), p[2][i] = float(rng.uniform(-5, 5));
    return p;
}

struct Jet {
    std::vector<float> values[12];  // ψ_0..2, then ∂_j ψ_c at 3 + 3c + j
    explicit Jet(std::size_t n)
    {
        for (auto& v : values) v.assign(n, 0.0f);
    }
    FirstJetBlockRef block(const std::vector<float>& x, const std::vector<float>& y, const std::vector<float>& z,
                           std::size_t begin, std::size_t count)
    {
        FirstJetBlockRef b{&x[begin], &y[begin], &z[begin], count, {}, {}};
        for (int c = 0; c < 3; ++c) {
            b.psi[c] = &values[c][begin];
            for (int j = 0; j < 3; ++j) b.grad[c][j] = &values[3 + 3 * c + j][begin];
        }
        return b;
    }
};

struct Octaves {
    std::vector<NoiseOctaveKernel> octaves;
    float offset[3];
};

Octaves someOctaves(std::uint64_t seed)
{
    CounterRng rng(seed, 0, 0);
    Octaves o;
    for (float& c : o.offset) c = float(rng.uniform(-30, 30));
    for (int k = 0; k < 3; ++k) {
        const float f = float(std::pow(2.0, k) / rng.uniform(0.5, 3.0));
        o.octaves.push_back({{f, f * float(rng.uniform(0.5, 2)), f * float(rng.uniform(0.5, 2))},
                             float(rng.uniform(0.2, 2)) / f,
                             {float(rng.uniform(0.2, 2)), float(rng.uniform(0.2, 2)), float(rng.uniform(0.2, 2))},
                             static_cast<std::uint32_t>(rng.uniform(0, 4e9))});
    }
    return o;
}

// The reference: gradient_noise.h in double at the point the kernels evaluate, q = f (x − offset)
// rounded to float as they round it.
void reference(const Octaves& o, float x, float y, float z, double out[12])
{
    std::fill(out, out + 12, 0.0);
    const float p[3] = {x - o.offset[0], y - o.offset[1], z - o.offset[2]};
    for (const NoiseOctaveKernel& k : o.octaves) {
        const float q[3] = {k.frequency[0] * p[0], k.frequency[1] * p[1], k.frequency[2] * p[2]};
        NoiseJet<double> n[3];
        gradientNoise3<double, false>(q[0], q[1], q[2], k.seed, n);
        for (int c = 0; c < 3; ++c) {
            out[c] += double(k.psiScale) * n[c].value;
            for (int j = 0; j < 3; ++j) out[3 + 3 * c + j] += double(k.gradScale[j]) * n[c].grad[j];
        }
    }
}

TEST(SimdKernels, TheBestPathIsChosenAndThePortableOneIsAlwaysThere)
{
    const SimdKernels* paths[3];
    const std::size_t count = availableSimdKernels(paths);
    ASSERT_GE(count, 1u);
    EXPECT_EQ(paths[count - 1]->name, "portable");
    // WINDFX_SIMD picks a path this CPU runs; otherwise (unset, or a path it lacks) the best runs.
    const char* wanted = std::getenv("WINDFX_SIMD");
    std::string_view expected = paths[0]->name;
    for (std::size_t i = 0; wanted && i < count; ++i)
        if (paths[i]->name == wanted) expected = paths[i]->name;
    EXPECT_EQ(simdKernels().name, expected);
#if defined(__x86_64__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("x86-64-v4")) {
        EXPECT_EQ(paths[0]->name, "avx512");
    }
    if (__builtin_cpu_supports("x86-64-v3")) {
        EXPECT_GE(count, 2u) << "an AVX2 machine runs the AVX2 path too";
    }
#endif
}

TEST(SimdKernels, EveryPathMatchesTheDoubleReference)
{
    const SimdKernels* paths[3];
    const std::size_t pathCount = availableSimdKernels(paths);
    for (std::uint64_t trial = 0; trial < 6; ++trial) {
        const Octaves o = someOctaves(trial);
        CounterRng rng(100 + trial, 0, 0);
        const std::size_t n = 64;
        std::vector<float> x(n), y(n), z(n);
        for (std::size_t i = 0; i < n; ++i) {
            // Far and near, negative and positive, some points on lattice planes.
            const double range = trial % 2 ? 200.0 : 8.0;
            x[i] = float(rng.uniform(-range, range)), y[i] = float(rng.uniform(-range, range));
            z[i] = i % 9 == 0 ? o.offset[2] : float(rng.uniform(-range, range));
        }
        for (std::size_t k = 0; k < pathCount; ++k) {
            SCOPED_TRACE(std::string(paths[k]->name) + " trial " + std::to_string(trial));
            Jet jet(n);
            paths[k]->curlNoiseFirst(o.octaves.data(), int(o.octaves.size()), o.offset, jet.block(x, y, z, 0, n));
            double scale[12] = {};
            for (const NoiseOctaveKernel& k : o.octaves)
                for (int c = 0; c < 3; ++c) {
                    scale[c] += std::abs(k.psiScale);
                    for (int j = 0; j < 3; ++j) scale[3 + 3 * c + j] += std::abs(k.gradScale[j]);
                }
            double worst = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                double want[12];
                reference(o, x[i], y[i], z[i], want);
                for (int e = 0; e < 12; ++e)
                    worst = std::max(worst, std::abs(double(jet.values[e][i]) - want[e]) / scale[e]);
            }
            EXPECT_LT(worst, kRelativeTolerance);
            EXPECT_GT(worst, 0.0) << "float against double must differ a little, or this compares a path with itself";
        }
    }
}

TEST(SimdKernels, APointsResultNeverDependsOnItsBlockOrNeighbours)
{
    // Bit for bit: alone, in a full block, at any lane, in a short tail. This is what keeps
    // results independent of the thread count and of the particle count.
    const SimdKernels* paths[3];
    const std::size_t pathCount = availableSimdKernels(paths);
    const Octaves o = someOctaves(9);
    const std::size_t n = 64;
    const auto [x, y, z] = pointsInCube(n, 7);
    for (std::size_t k = 0; k < pathCount; ++k) {
        SCOPED_TRACE(std::string(paths[k]->name));
        Jet whole(n), pieces(n);
        paths[k]->curlNoiseFirst(o.octaves.data(), 3, o.offset, whole.block(x, y, z, 0, n));
        // Blocks of 1, 2, 3, … points.
        for (std::size_t begin = 0, size = 1; begin < n; begin += size, ++size) {
            const std::size_t count = std::min(size, n - begin);
            paths[k]->curlNoiseFirst(o.octaves.data(), 3, o.offset, pieces.block(x, y, z, begin, count));
        }
        for (int e = 0; e < 12; ++e)
            EXPECT_EQ(std::memcmp(whole.values[e].data(), pieces.values[e].data(), n * sizeof(float)), 0) << e;
    }
}

TEST(SimdKernels, AddsIntoTheJetWithoutTouchingPastTheBlock)
{
    const SimdKernels* paths[3];
    const std::size_t pathCount = availableSimdKernels(paths);
    const Octaves o = someOctaves(3);
    std::vector<float> x(64, 0.3f), y(64, -1.7f), z(64, 2.2f);
    for (std::size_t k = 0; k < pathCount; ++k) {
        Jet jet(64);
        for (auto& v : jet.values) std::fill(v.begin(), v.end(), 1.0f);
        paths[k]->curlNoiseFirst(o.octaves.data(), 3, o.offset, jet.block(x, y, z, 0, 5));
        double want[12];
        reference(o, 0.3f, -1.7f, 2.2f, want);
        for (int e = 0; e < 12; ++e) {
            EXPECT_NEAR(jet.values[e][4], 1.0 + want[e], 1e-5) << paths[k]->name << " " << e;
            EXPECT_EQ(jet.values[e][5], 1.0f) << paths[k]->name << ": lane 5 is past the block";
        }
    }
}

// With overwrite (a jet's first term) the noise sets the block's arrays to exactly what it adds
// to zeros, whatever they held, and leaves the points past the block alone; with no octaves it
// sets zeros.
TEST(SimdKernels, TheNoiseSetsTheJetWhenItIsItsFirstTerm)
{
    const SimdKernels* paths[3];
    const std::size_t pathCount = availableSimdKernels(paths);
    const Octaves o = someOctaves(5);
    const std::size_t n = 40;
    const auto [x, y, z] = pointsInCube(n, 23);
    for (std::size_t k = 0; k < pathCount; ++k) {
        SCOPED_TRACE(std::string(paths[k]->name));
        for (const int octaves : {3, 0}) {
            Jet added(n), set(n);
            paths[k]->curlNoiseFirst(o.octaves.data(), octaves, o.offset, added.block(x, y, z, 0, 37));
            for (auto& v : set.values) std::fill(v.begin(), v.end(), 7.5f);
            FirstJetBlockRef block = set.block(x, y, z, 0, 37);
            block.overwrite = true;
            paths[k]->curlNoiseFirst(o.octaves.data(), octaves, o.offset, block);
            for (int e = 0; e < 12; ++e) {
                EXPECT_EQ(std::memcmp(added.values[e].data(), set.values[e].data(), 37 * sizeof(float)), 0) << e;
                EXPECT_EQ(set.values[e][37], 7.5f) << e << ": past the block";
                if (octaves == 0) {
                    EXPECT_EQ(set.values[e][3], 0.0f) << e;
                }
            }
        }
    }
}

// The line vortex against LineVortex's double path, with and without the axial fade: near the
// axis, in the core, far out (where ln and the fade's exp matter most).
TEST(SimdKernels, TheLineVortexMatchesTheDoubleReference)
{
    const SimdKernels* paths[3];
    const std::size_t pathCount = availableSimdKernels(paths);
    for (const double length : {0.0, 3.0}) {
        LineVortexDef def;
        def.axis = {{1.5, -0.5, 2.0}, {0.6, 0.0, 0.8}};
        def.speed = 1.3;
        def.coreRadius = 0.7;
        def.length = length;
        const LineVortex vortex(def);
        CounterRng rng(11, 0, 0);
        const std::size_t n = 61;
        std::vector<float> x(n), y(n), z(n);
        std::vector<double> xd(n), yd(n), zd(n);
        for (std::size_t i = 0; i < n; ++i) {
            const double r = i < 20 ? 0.05 : (i < 40 ? 1.0 : 25.0);
            x[i] = float(1.5 + rng.uniform(-r, r)), y[i] = float(-0.5 + rng.uniform(-r, r));
            z[i] = float(2.0 + rng.uniform(-r, r));
            xd[i] = x[i], yd[i] = y[i], zd[i] = z[i];
        }
        PotentialJetBlock<double> want;
        want.clear(n, JetOrder::First);
        vortex.accumulate<JetOrder::First>(PositionBlock<double>{xd.data(), yd.data(), zd.data(), n}, 0.0, want);
        const double speedScale = def.speed * def.coreRadius;  // ψ ~ k ln(·), ∇ψ ~ speed
        for (std::size_t k = 0; k < pathCount; ++k) {
            SCOPED_TRACE(std::string(paths[k]->name) + " length " + std::to_string(length));
            Jet jet(n);
            paths[k]->lineVortexFirst(LineVortexKernel{{1.5f, -0.5f, 2.0f},
                                                       {0.6f, 0.0f, 0.8f},
                                                       float(def.coreRadius * def.speed),
                                                       float(def.coreRadius * def.coreRadius),
                                                       length > 0 ? float(1.0 / (length * length)) : 0.0f,
                                                       0u,
                                                       0.0f,
                                                       0.0f,
                                                       LineVortexKernel::Image::None,
                                                       0.0f,
                                                       0.0f},
                                      jet.block(x, y, z, 0, n));
            double worstPsi = 0.0, worstGrad = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                for (int c = 0; c < 3; ++c) {
                    worstPsi = std::max(worstPsi, std::abs(jet.values[c][i] - want.psi[c][i]) /
                                                      (speedScale * (1.0 + std::abs(want.psi[c][i]))));
                    for (int j = 0; j < 3; ++j)
                        worstGrad = std::max(worstGrad,
                                             std::abs(jet.values[3 + 3 * c + j][i] - want.grad[c][j][i]) / def.speed);
                }
            }
            EXPECT_LT(worstPsi, 1e-6);
            EXPECT_LT(worstGrad, 1e-6);
            EXPECT_GT(worstPsi + worstGrad, 0.0);
        }
    }
}

// A vortex over the ground with its image and its cut (wind_field.h): the float kernel, which
// takes a horizontal vortex and its image in one pass (one logarithm of the ratio) and an upright
// one with its image in one pass (one Φ, two axial profiles), against the double path's two
// passes; tilted vortices take two passes in float too. (The process's own path: ctest runs
// this program once per path, WINDFX_SIMD.)
TEST(SimdKernels, AVortexWithItsGroundImageMatchesTheDoubleReference)
{
    for (const Vec3d& axis : {Vec3d{1.0, 0.0, 0.0}, Vec3d{0.6, 0.8, 0.0}, Vec3d{0.6, 0.0, 0.8}, Vec3d{0.0, 0.0, 1.0},
                              Vec3d{0.0, 0.0, -1.0}}) {
        for (const double height : {0.0, 0.3, 2.0}) {
            LineVortexDef def;
            def.axis = {{0.5, -0.5, height}, axis};
            def.speed = 1.3;
            def.coreRadius = 0.7;
            def.length = 3.0;
            LineVortex vortex(def);
            vortex.setCut(groundCut(def.axis, 0.0, def.coreRadius, 1.0));
            vortex.setGroundImage(0.0);
            CounterRng rng(17, 0, 0);
            const std::size_t n = 100;
            std::vector<float> x(n), y(n), z(n);
            std::vector<double> xd(n), yd(n), zd(n);
            for (std::size_t i = 0; i < n; ++i) {
                x[i] = float(rng.uniform(-4, 4)), y[i] = float(rng.uniform(-4, 4)), z[i] = float(rng.uniform(0, 4));
                xd[i] = x[i], yd[i] = y[i], zd[i] = z[i];
            }
            PotentialJetBlock<double> want;
            want.clear(n, JetOrder::First);
            vortex.accumulate<JetOrder::First>(PositionBlock<double>{xd.data(), yd.data(), zd.data(), n}, 0.0, want);
            // The image matters: the vortex alone differs.
            PotentialJetBlock<double> alone;
            alone.clear(n, JetOrder::First);
            LineVortex bare(def);
            bare.setCut(vortex.cut());
            bare.accumulate<JetOrder::First>(PositionBlock<double>{xd.data(), yd.data(), zd.data(), n}, 0.0, alone);
            double imageSize = 0.0;
            for (std::size_t i = 0; i < n; ++i)
                for (int c = 0; c < 3; ++c)
                    for (int j = 0; j < 3; ++j)
                        imageSize = std::max(imageSize, std::abs(want.grad[c][j][i] - alone.grad[c][j][i]));
            EXPECT_GT(imageSize, 0.05 * def.speed);
            {
                SCOPED_TRACE(std::string(simdKernels().name) + " axis z " + std::to_string(axis.z) + " height " +
                             std::to_string(height));
                PotentialJetBlock<float> got;
                got.clear(n, JetOrder::First);
                vortex.accumulate<JetOrder::First>(PositionBlock<float>{x.data(), y.data(), z.data(), n}, 0.0, got);
                double worst = 0.0;
                for (std::size_t i = 0; i < n; ++i)
                    for (int c = 0; c < 3; ++c) {
                        worst = std::max(worst, std::abs(got.psi[c][i] - want.psi[c][i]) /
                                                    (def.speed * def.coreRadius * (1.0 + std::abs(want.psi[c][i]))));
                        for (int j = 0; j < 3; ++j)
                            worst = std::max(worst, std::abs(got.grad[c][j][i] - want.grad[c][j][i]) / def.speed);
                    }
                EXPECT_LT(worst, 2e-6);
            }
        }
    }
}

// The finish (uniform flows, gauge, ramps, the level sets' factor, the product, the curl)
// against the scalar double path of uniform_flow.h, obstacle_gauge.h and obstacles.h on random
// free jets: two gauge centres whose blends overlap, a sphere, a box and the ground, points
// inside, in the ramps and beyond; with and without obstacles.
TEST(SimdKernels, TheFinishMatchesTheDoubleReference)
{
    const SimdKernels* paths[3];
    const std::size_t pathCount = availableSimdKernels(paths);
    for (std::uint64_t trial = 0; trial < 6; ++trial) {
        CounterRng rng(40 + trial, 0, 0);
        const bool withObstacles = trial < 4;
        std::vector<GaugeExpansion> gauge;
        for (int g = 0; g < 2; ++g) {
            GaugeExpansion e{{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 1)}, 0.0, 0.0, {}, {}, {}};
            e.inner = rng.uniform(0.5, 1.5);
            e.outer = e.inner + rng.uniform(0.5, 1.5);
            for (double& c : e.value) c = rng.uniform(-3, 3);
            for (double& c : e.strain) c = rng.uniform(-2, 2);
            for (double& c : e.third) c = rng.uniform(-1, 1);
            gauge.push_back(e);
        }
        const std::vector<Obstacle> obstacles = {
            Obstacle{SphereObstacle{{0.5, -0.5, 1.0}, 0.6}, 0.5},
            Obstacle{BoxObstacle{{-0.5, 0.5, 0.8}, {0.7, 0.4, 0.9}}, 0.6},
            Obstacle{GroundObstacle{-0.5}, 0.8},
        };
        std::vector<GaugeKernel> gaugeKernels;
        for (const GaugeExpansion& e : gauge) gaugeKernels.push_back(gaugeKernel(e));
        std::vector<ObstacleKernel> obstacleKernels;
        for (const Obstacle& o : obstacles) obstacleKernels.push_back(*obstacleKernel(o));

        const std::size_t n = 64 - trial;  // a short tail in most trials
        std::vector<float> x(n), y(n), z(n);
        std::vector<double> xd(n), yd(n), zd(n);
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = float(rng.uniform(-2.5, 2.5)), y[i] = float(rng.uniform(-2.5, 2.5));
            z[i] = float(rng.uniform(-1.0, 2.5));
            xd[i] = x[i], yd[i] = y[i], zd[i] = z[i];
        }
        const PositionBlock<double> points{xd.data(), yd.data(), zd.data(), n};
        // A free jet and, in odd trials, a level set's factor (any smooth positive scalar will do).
        Jet free(n);
        PotentialJetBlock<double> want;
        want.clear(n, JetOrder::First);
        ScalarJetBlock<double> extra;
        std::vector<float> extraValues[4];
        for (auto& v : extraValues) v.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            for (int e = 0; e < 12; ++e) free.values[e][i] = float(rng.uniform(-3, 3));
            for (int c = 0; c < 3; ++c) {
                want.psi[c][i] = free.values[c][i];
                for (int j = 0; j < 3; ++j) want.grad[c][j][i] = free.values[3 + 3 * c + j][i];
            }
            extraValues[0][i] = float(rng.uniform(0.2, 1.0));
            for (int a = 1; a < 4; ++a) extraValues[a][i] = float(rng.uniform(-1.0, 1.0));
            extra.value[i] = extraValues[0][i];
            for (int a = 0; a < 3; ++a) extra.grad[a][i] = extraValues[1 + a][i];
            for (int h = 0; h < 6; ++h) extra.hess[h][i] = 0.0;
        }
        const bool withExtra = withObstacles && trial % 2 == 1;
        // The uniform flows, as the finish takes them: H × (x − o) + c.
        const Vec3d H{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)};
        const Vec3d origin{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 0)};
        const Vec3d offset{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        UniformFlow breeze(UniformFlowDef{2.0 * H});
        breeze.setGaugeOrigin(origin);
        breeze.accumulate<JetOrder::First>(points, 0.0, want);
        for (std::size_t i = 0; i < n; ++i) {
            want.psi[0][i] += offset.x, want.psi[1][i] += offset.y, want.psi[2][i] += offset.z;
        }
        if (withObstacles) {
            subtractGauge(want, points, gauge, JetOrder::First);
            ScalarJetBlock<double> mask, factor;
            mask.setOne(n);
            for (const Obstacle& o : obstacles) {
                o.ramp(points, JetOrder::First, factor);
                multiplyScalarJet(mask, factor, n, JetOrder::First);
            }
            if (withExtra) multiplyScalarJet(mask, extra, n, JetOrder::First);
            multiplyJet(want, mask, JetOrder::First);
        }
        std::vector<double> wantU[3];
        for (auto& c : wantU) c.resize(n);
        curlOfJet<double>(want, Vec3Span<double>{wantU[0].data(), wantU[1].data(), wantU[2].data(), n}, nullptr);

        // The trial must reach every regime: blends, ramps, insides.
        int blending = 0, ramping = 0, inside = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3d p{xd[i], yd[i], zd[i]};
            for (const GaugeExpansion& e : gauge) {
                const double r = length(p - e.centre);
                blending += r > e.inner && r < e.outer;
            }
            for (const Obstacle& o : obstacles) {
                const double d = o.distanceAt(p).distance;
                ramping += d > 0 && d < o.influence;
                inside += d < 0;
            }
        }
        EXPECT_GT(blending, 10);
        EXPECT_GT(ramping, 10);
        EXPECT_GT(inside, 3);

        for (std::size_t k = 0; k < pathCount; ++k) {
            SCOPED_TRACE(std::string(paths[k]->name) + " trial " + std::to_string(trial));
            Jet jet = free;
            FirstFinish finish{{float(H.x), float(H.y), float(H.z)},
                               {float(origin.x), float(origin.y), float(origin.z)},
                               {float(offset.x), float(offset.y), float(offset.z)},
                               {0.0f, 0.0f},
                               {false, 0.0f, 0.0f, {}, {}},
                               {nullptr, 0, nullptr, 0, {}}};
            if (withObstacles) {
                finish.obstacles = {
                    gaugeKernels.data(), gaugeKernels.size(), obstacleKernels.data(), obstacleKernels.size(), {}};
            }
            if (withExtra)
                for (int a = 0; a < 4; ++a) finish.obstacles.extraFactor[a] = extraValues[a].data();
            std::vector<float> u[3];
            for (auto& c : u) c.assign(64, 7.0f);
            float* const velocity[3] = {u[0].data(), u[1].data(), u[2].data()};
            paths[k]->finishFirst(finish, jet.block(x, y, z, 0, n), velocity);
            // Relative to the block's largest ψ or ∇ψ: the gauge's polynomial reaches ~20 here.
            double worst = 0.0, largest = 0.0;
            for (std::size_t i = 0; i < n; ++i)
                for (int c = 0; c < 3; ++c) {
                    largest = std::max(largest, std::abs(want.psi[c][i]));
                    for (int j = 0; j < 3; ++j) largest = std::max(largest, std::abs(want.grad[c][j][i]));
                    worst = std::max(worst, std::abs(u[c][i] - wantU[c][i]));
                }
            EXPECT_LT(worst, 4e-6 * largest);
            EXPECT_GT(worst, 0.0);
            EXPECT_GT(largest, 1.0);
            for (int c = 0; c < 3; ++c)
                for (std::size_t i = n; i < 64; ++i) ASSERT_EQ(u[c][i], 7.0f) << "written past the block";
            for (int e = 0; e < 12; ++e)
                EXPECT_EQ(std::memcmp(jet.values[e].data(), free.values[e].data(), n * sizeof(float)), 0)
                    << "the jet is read only";
        }
    }
}

}  // namespace
}  // namespace windfx
