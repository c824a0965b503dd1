#include "fields/curl_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "emitters/counter_rng.h"
#include "fields/wind_field.h"

namespace windfx {
namespace {

CurlNoiseDef testNoise()
{
    CurlNoiseDef def;
    def.amplitude = 1.5;
    def.featureSize = 2.0;
    def.octaves = 3;
    def.drift = {0.5, 0.0, 0.2};
    def.seed = 9;
    return def;
}

std::vector<Vec3d> randomPoints(int n, double extent)
{
    CounterRng rng(2024, 0, 0);
    std::vector<Vec3d> points(n);
    for (Vec3d& p : points)
        p = {rng.uniform(-extent, extent), rng.uniform(-extent, extent), rng.uniform(-extent, extent)};
    return points;
}

// |∇·u| relative to |∇u| (Frobenius), from the analytic Jacobian, at 10⁴ random points.
TEST(CurlNoise, AnalyticDivergenceIsAtRoundingLevelInDouble)
{
    const WindField wind({CurlNoise(testNoise())});
    double worst = 0;
    for (const Vec3d& x : randomPoints(10000, 10.0)) {
        const WindSample s = wind.sampleAt(x, 0.7);
        const double relative = std::abs(s.jacobian.trace()) / s.jacobian.norm();
        worst = std::max(worst, relative);
        ASSERT_LT(relative, 1e-14) << "at x=" << x;
    }
    RecordProperty("worst_relative_divergence_double", std::to_string(worst));
}

TEST(CurlNoise, AnalyticDivergenceIsAtRoundingLevelInFloat)
{
    const WindField wind({CurlNoise(testNoise())});
    const std::vector<Vec3d> points = randomPoints(10000, 10.0);
    const std::size_t n = points.size();
    std::vector<float> x(n), y(n), z(n), u(n), v(n), w(n);
    std::vector<std::vector<float>> j(9, std::vector<float>(n));
    for (std::size_t i = 0; i < n; ++i) x[i] = float(points[i].x), y[i] = float(points[i].y), z[i] = float(points[i].z);
    float* jacobian[9];
    for (int e = 0; e < 9; ++e) jacobian[e] = j[e].data();
    wind.sample<float>(0.7, Vec3Span<const float>{x.data(), y.data(), z.data(), n},
                       Vec3Span<float>{u.data(), v.data(), w.data(), n}, jacobian);
    for (std::size_t i = 0; i < n; ++i) {
        double trace = 0, norm2 = 0;
        for (int a = 0; a < 3; ++a) trace += j[4 * a][i];
        for (int e = 0; e < 9; ++e) norm2 += double(j[e][i]) * j[e][i];
        ASSERT_LT(std::abs(trace) / std::sqrt(norm2), 1e-6) << "at x=" << points[i];
    }
}

TEST(CurlNoise, AnalyticJacobianMatchesCentralDifferences)
{
    const WindField wind({CurlNoise(testNoise())});
    const double h = 1e-5;  // m; the smallest feature is 0.5 m
    for (const Vec3d& x : randomPoints(500, 10.0)) {
        const WindSample s = wind.sampleAt(x, 0.3);
        for (int k = 0; k < 3; ++k) {
            Vec3d plus = x, minus = x;
            plus[k] += h, minus[k] -= h;
            const Eigen::Vector3d column =
                (wind.sampleAt(plus, 0.3).velocity - wind.sampleAt(minus, 0.3).velocity) / (2 * h);
            ASSERT_LT((column - s.jacobian.col(k)).norm(), 1e-6 * (1 + s.jacobian.norm()))
                << "at x=" << x << " column " << k;
        }
    }
}

// u must be the curl of the ψ the primitive reports: obstacles (issue 3) modulate that ψ.
TEST(CurlNoise, VelocityIsTheCurlOfItsPotential)
{
    const CurlNoise noise(testNoise());
    const WindField wind({noise});
    const double h = 1e-5;
    auto psi = [&](Vec3d p) {
        PotentialJetBlock<double> jet;
        jet.clear(1, JetOrder::Second);
        noise.accumulate<JetOrder::Second>(PositionBlock<double>{&p.x, &p.y, &p.z, 1}, 0.3, jet);
        return Vec3d{jet.psi[0][0], jet.psi[1][0], jet.psi[2][0]};
    };
    for (const Vec3d& x : randomPoints(200, 5.0)) {
        double d[3][3];  // d[l][j] = ∂ψ_l/∂x_j
        for (int j = 0; j < 3; ++j) {
            Vec3d plus = x, minus = x;
            plus[j] += h, minus[j] -= h;
            const Vec3d diff = (1.0 / (2 * h)) * (psi(plus) - psi(minus));
            for (int l = 0; l < 3; ++l) d[l][j] = diff[l];
        }
        const Eigen::Vector3d curl(d[2][1] - d[1][2], d[0][2] - d[2][0], d[1][0] - d[0][1]);
        ASSERT_LT((curl - wind.sampleAt(x, 0.3).velocity).norm(), 1e-7) << "at x=" << x;
    }
}

TEST(CurlNoise, AmplitudeIsTheSpeedScaleAndDriftTranslatesThePattern)
{
    CurlNoiseDef def = testNoise();
    const WindField wind({CurlNoise(def)});
    double sumSquares = 0;
    const std::vector<Vec3d> points = randomPoints(4000, 20.0);
    for (const Vec3d& x : points) sumSquares += wind.sampleAt(x, 0.0).velocity.squaredNorm();
    const double rms = std::sqrt(sumSquares / points.size());
    EXPECT_GT(rms, 0.3 * def.amplitude);
    EXPECT_LT(rms, 3.0 * def.amplitude);

    // ψ(x, t) = ψ₀(x − d t): the wind at x + d t, time t equals the wind at x, time 0.
    const double t = 2.5;
    for (const Vec3d& x : randomPoints(50, 5.0)) {
        const Vec3d moved = x + t * def.drift;
        EXPECT_LT((wind.sampleAt(moved, t).velocity - wind.sampleAt(x, 0.0).velocity).norm(), 1e-12) << x;
    }
}

}  // namespace
}  // namespace windfx
