#include "fields/wind_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/errors.h"
#include "core/preset_table.h"
#include "emitters/counter_rng.h"

namespace windfx {
namespace {

WindField twoPrimitives()
{
    CurlNoiseDef noise;
    noise.seed = 4;
    return WindField({UniformFlow(UniformFlowDef{{1.0, 2.0, 3.0}}), CurlNoise(noise)});
}

TEST(WindField, IsTheSumOfItsPrimitives)
{
    CurlNoiseDef noise;
    noise.seed = 4;
    const WindField sum = twoPrimitives();
    const WindField noiseOnly({CurlNoise(noise)});
    const Vec3d x{0.3, -1.2, 2.0};
    const Eigen::Vector3d difference = sum.sampleAt(x, 1.0).velocity - noiseOnly.sampleAt(x, 1.0).velocity;
    EXPECT_NEAR(difference.x(), 1.0, 1e-12);
    EXPECT_NEAR(difference.y(), 2.0, 1e-12);
    EXPECT_NEAR(difference.z(), 3.0, 1e-12);
}

// Batches longer than one jet block, and the float path against the double one.
TEST(WindField, BatchFloatPathAgreesWithDoublePerPointPath)
{
    const WindField wind = twoPrimitives();
    const std::size_t n = 3 * kJetBlock + 17;
    CounterRng rng(1, 2, 3);
    std::vector<float> x(n), y(n), z(n), u(n), v(n), w(n);
    for (std::size_t i = 0; i < n; ++i)
        x[i] = float(rng.uniform(-4, 4)), y[i] = float(rng.uniform(-4, 4)), z[i] = float(rng.uniform(0, 4));
    wind.sample<float>(0.5, Vec3Span<const float>{x.data(), y.data(), z.data(), n},
                       Vec3Span<float>{u.data(), v.data(), w.data(), n});
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d exact = wind.sampleAt({x[i], y[i], z[i]}, 0.5).velocity;
        ASSERT_NEAR(u[i], exact.x(), 1e-5 * (1 + exact.norm())) << "point " << i;
        ASSERT_NEAR(v[i], exact.y(), 1e-5 * (1 + exact.norm())) << "point " << i;
        ASSERT_NEAR(w[i], exact.z(), 1e-5 * (1 + exact.norm())) << "point " << i;
    }
}

// Asking for the Jacobian must not change the velocity beyond float rounding: the first-order
// path skips only Hessians (and evaluates the noise with the SIMD kernels, simd_kernels.h).
TEST(WindField, VelocityIsTheSameWithAndWithoutTheJacobian)
{
    const WindField wind = twoPrimitives();
    const std::size_t n = 2 * kJetBlock + 5;
    CounterRng rng(9, 9, 9);
    std::vector<float> x(n), y(n), z(n), u1(n), v1(n), w1(n), u2(n), v2(n), w2(n);
    std::vector<std::vector<float>> j(9, std::vector<float>(n));
    float* jacobian[9];
    for (int e = 0; e < 9; ++e) jacobian[e] = j[e].data();
    for (std::size_t i = 0; i < n; ++i)
        x[i] = float(rng.uniform(-4, 4)), y[i] = float(rng.uniform(-4, 4)), z[i] = float(rng.uniform(0, 4));
    const Vec3Span<const float> points{x.data(), y.data(), z.data(), n};
    wind.sample<float>(0.25, points, Vec3Span<float>{u1.data(), v1.data(), w1.data(), n});
    wind.sample<float>(0.25, points, Vec3Span<float>{u2.data(), v2.data(), w2.data(), n}, jacobian);
    double worst = 0.0, largest = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        worst = std::max(
            {worst, double(std::abs(u1[i] - u2[i])), double(std::abs(v1[i] - v2[i])), double(std::abs(w1[i] - w2[i]))});
        largest = std::max({largest, double(std::abs(u2[i])), double(std::abs(v2[i])), double(std::abs(w2[i]))});
    }
    EXPECT_LT(worst, 4e-6 * largest) << "the two paths agree to float rounding";
    EXPECT_GT(largest, 0.5);
}

TEST(WindField, NoPrimitivesIsStillAir)
{
    const WindField still;
    const WindSample s = still.sampleAt({1, 2, 3}, 0.0);
    EXPECT_EQ(s.velocity.norm(), 0.0);
    EXPECT_EQ(s.jacobian.norm(), 0.0);
}

TEST(WindField, ParsesPresetTablesAndRejectsUnknownPrimitives)
{
    PresetDocument doc("[[uniform]]\nvelocity = [1, 0, 0]\n[[curl_noise]]\namplitude = 2\noctaves = 2\n", "w.toml");
    const WindField wind = parseWindField(doc.root());
    ASSERT_EQ(wind.terms().size(), 2u);
    EXPECT_EQ(std::get<CurlNoise>(wind.terms()[1].primitive).def().octaves, 2);

    PresetDocument bad("[[vortexx]]\nstrength = 1\n", "w.toml");
    try {
        parseWindField(bad.root());
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "w.toml:1:3: vortexx: unknown key (did you mean \"vortex\"?)");
    }
}

}  // namespace
}  // namespace windfx
