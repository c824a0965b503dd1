#include "engine/sim/kinds/smoke_kind.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "emitters/counter_rng.h"
#include "engine/scene/builtin_presets.h"
#include "engine/scene/scene.h"

namespace windfx {
namespace {

struct Positions {
    std::vector<float> x, y, z;
    explicit Positions(std::size_t n, std::uint64_t seed = 5) : x(n), y(n), z(n)
    {
        CounterRng rng(seed, 0, 0);
        for (std::size_t i = 0; i < n; ++i)
            x[i] = float(rng.uniform(-3, 3)), y[i] = float(rng.uniform(-3, 3)), z[i] = float(rng.uniform(0, 3));
    }
    Vec3Span<float> span() { return {x.data(), y.data(), z.data(), x.size()}; }
};

WindField turbulence(Vec3d drift = {0, 0, 0})
{
    CurlNoiseDef noise;
    noise.amplitude = 1.0;
    noise.featureSize = 2.0;
    noise.octaves = 2;
    noise.drift = drift;
    noise.seed = 3;
    return WindField({UniformFlow(UniformFlowDef{{0.5, 0.0, 0.2}}), CurlNoise(noise)});
}

Positions integrate(FirstOrderScheme scheme, const WindField& wind, int steps, double duration)
{
    Positions p(256);
    const double dt = duration / steps;
    for (int s = 0; s < steps; ++s) advanceSmoke(scheme, wind, p.span(), s * dt, dt);
    return p;
}

double rmsDifference(const Positions& a, const Positions& b)
{
    double sum = 0;
    for (std::size_t i = 0; i < a.x.size(); ++i) {
        const double dx = a.x[i] - b.x[i], dy = a.y[i] - b.y[i], dz = a.z[i] - b.z[i];
        sum += dx * dx + dy * dy + dz * dz;
    }
    return std::sqrt(sum / a.x.size());
}

// Observed order from three step counts n, 2n, 4n: e(h) = |x_h − x_{h/2}| ∝ h^p.
double observedOrder(FirstOrderScheme scheme, const WindField& wind, int n = 8)
{
    const Positions a = integrate(scheme, wind, n, 1.0), b = integrate(scheme, wind, 2 * n, 1.0),
                    c = integrate(scheme, wind, 4 * n, 1.0);
    return std::log2(rmsDifference(a, b) / rmsDifference(b, c));
}

TEST(SmokeKind, UniformWindTranslatesExactlyUnderEveryScheme)
{
    const WindField wind({UniformFlow(UniformFlowDef{{2.0, -1.0, 0.5}})});
    for (FirstOrderScheme scheme :
         {FirstOrderScheme::Euler, FirstOrderScheme::RK2, FirstOrderScheme::RK3, FirstOrderScheme::RK4}) {
        Positions p(1000), start(1000);
        for (int s = 0; s < 10; ++s) advanceSmoke(scheme, wind, p.span(), s * 0.1, 0.1);
        for (std::size_t i = 0; i < p.x.size(); ++i) {
            ASSERT_NEAR(p.x[i], start.x[i] + 2.0, 1e-5) << firstOrderSchemeName(scheme) << " particle " << i;
            ASSERT_NEAR(p.y[i], start.y[i] - 1.0, 1e-5) << firstOrderSchemeName(scheme) << " particle " << i;
            ASSERT_NEAR(p.z[i], start.z[i] + 0.5, 1e-5) << firstOrderSchemeName(scheme) << " particle " << i;
        }
    }
}

// Drifting curl noise exercises the time dependence. Its velocity is only C¹ (the noise's
// quintic fade makes ψ C²), enough for second order, not for third or fourth.
WindField drifting() { return turbulence({0.3, 0.0, 0.1}); }

// A breeze and two vortices: C∞, for the higher orders.
WindField smoothSwirl()
{
    LineVortexDef a;
    a.axis.center = {0.5, -0.5, 0.0};
    a.coreRadius = 1.0;
    VortexRingDef b;
    b.axis.center = {0.0, 0.5, 1.5};
    b.radius = 1.5;
    b.coreRadius = 0.6;
    return WindField({UniformFlow(UniformFlowDef{{0.5, 0.0, 0.2}}), LineVortex(a), VortexRing(b)});
}

TEST(SmokeKind, Rk2IsSecondOrderInTime)
{
    const double order = observedOrder(FirstOrderScheme::RK2, drifting());
    EXPECT_GT(order, 1.8);
    EXPECT_LT(order, 2.3);
}

TEST(SmokeKind, EulerIsFirstOrderInTime)
{
    const double order = observedOrder(FirstOrderScheme::Euler, drifting());
    EXPECT_GT(order, 0.85);
    EXPECT_LT(order, 1.2);
}

TEST(SmokeKind, Rk3IsThirdOrderInTime)
{
    const double order = observedOrder(FirstOrderScheme::RK3, smoothSwirl(), 16);
    EXPECT_GT(order, 2.7);
    EXPECT_LT(order, 3.4);
}

// Fewer, larger steps: with many small ones float rounding would hide the error.
TEST(SmokeKind, Rk4IsFourthOrderInTime)
{
    const double order = observedOrder(FirstOrderScheme::RK4, smoothSwirl(), 4);
    EXPECT_GT(order, 3.6);
    EXPECT_LT(order, 4.5);
}

TEST(SmokeKind, PartialStepOfAFullStepEqualsAFullStepInASteadyWind)
{
    const WindField wind = turbulence();
    Positions full(700), partial(700);
    const std::vector<float> duration(700, 0.05f);
    advanceSmoke(FirstOrderScheme::RK2, wind, full.span(), 1.0, 0.05);
    advanceSmokePartial(FirstOrderScheme::RK2, wind, partial.span(), duration.data(), 1.025);
    for (std::size_t i = 0; i < 700; ++i) {
        ASSERT_EQ(full.x[i], partial.x[i]) << i;
        ASSERT_EQ(full.z[i], partial.z[i]) << i;
    }
    // A zero duration leaves a particle where it is.
    Positions still(10), start(10);
    const std::vector<float> zero(10, 0.0f);
    advanceSmokePartial(FirstOrderScheme::RK2, wind, still.span(), zero.data(), 0.0);
    EXPECT_EQ(still.x, start.x);
}

// The step the collisions' swept test takes (stepRecordingStart) moves the particles exactly as
// step() does, and hands back every position as it was before the step, over several chunks.
TEST(SmokeKind, ARecordedStepGivesThePositionsBeforeIt)
{
    const WindField wind = turbulence();
    const std::size_t n = 3000;
    const Positions before(n, 9);
    ParticleSet plain, recorded;
    for (ParticleSet* set : {&plain, &recorded}) {
        set->resize(n);
        for (std::size_t i = 0; i < n; ++i)
            set->px[i] = before.x[i], set->py[i] = before.y[i], set->pz[i] = before.z[i];
    }
    SmokeIntegrator a(FirstOrderScheme::RK2, wind), b(FirstOrderScheme::RK2, wind);
    const Step step{0.5, 0.55, false};
    a.beginStep(plain, step.t0);
    b.beginStep(recorded, step.t0);
    a.step(plain, step);
    std::vector<float> sx(n, -1.0f), sy(n, -1.0f), sz(n, -1.0f);
    b.stepRecordingStart(recorded, step, Vec3Span<float>{sx.data(), sy.data(), sz.data(), n});
    EXPECT_EQ(sx, before.x);
    EXPECT_EQ(sy, before.y);
    EXPECT_EQ(sz, before.z);
    EXPECT_EQ(recorded.px, plain.px);
    EXPECT_EQ(recorded.pz, plain.pz);
    EXPECT_FALSE(std::equal(plain.px.begin(), plain.px.end(), before.x.begin(), before.x.end()));  // it moved
}

TEST(SmokeKind, SampleWindMatchesTheField)
{
    const WindField wind = turbulence();
    Positions p(100);
    std::vector<float> u(100), v(100), w(100);
    sampleWind(wind, p.span(), Vec3Span<float>{u.data(), v.data(), w.data(), 100}, 0.0);
    for (std::size_t i = 0; i < 100; ++i) {
        const Eigen::Vector3d exact = wind.sampleAt({p.x[i], p.y[i], p.z[i]}, 0.0).velocity;
        ASSERT_NEAR(u[i], exact.x(), 1e-5) << i;
        ASSERT_NEAR(w[i], exact.z(), 1e-5) << i;
    }
}

}  // namespace
}  // namespace windfx

namespace windfx {
namespace {

// What finds a smoke particle's v from its position after the frame (the writer, a block of
// points at a time across the cohorts' sets) gives what the simulation's sampling gave (each set in
// chunks of 512) only if the wind gives every point the same bits in any batch. Every preset's
// wind, at two times, over its domain, batches of every size at every offset.
TEST(SmokeVelocity, EveryPresetsWindGivesEachPointTheSameBitsInAnyBatch)
{
    for (const BuiltinPreset& preset : builtinPresets()) {
        const SceneDef scene = loadScene(std::string(preset.name));
        const SimulationDef& sim = scene.simulation;
        const std::size_t n = 1500;
        std::vector<float> x(n), y(n), z(n);
        CounterRng rng(11, 0, 0);
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = float(rng.uniform(sim.domainMin.x, sim.domainMax.x));
            y[i] = float(rng.uniform(sim.domainMin.y, sim.domainMax.y));
            z[i] = float(rng.uniform(sim.domainMin.z, sim.domainMax.z));
        }
        const Vec3Span<const float> p{x.data(), y.data(), z.data(), n};
        for (double t : {0.37, 2.9}) {
            std::vector<float> ux(n), uy(n), uz(n);
            sampleWind(sim.wind, p, Vec3Span<float>{ux.data(), uy.data(), uz.data(), n}, t);
            std::size_t differ = 0;
            for (std::size_t batch : {1, 5, 16, 63, 64, 100, 777}) {
                for (std::size_t first = 0; first < n; first += batch) {
                    const std::size_t m = std::min(batch, n - first);
                    float vx[777], vy[777], vz[777];
                    sim.wind.sample<float>(t, p.subspan(first, m), Vec3Span<float>{vx, vy, vz, m});
                    for (std::size_t i = 0; i < m; ++i) {
                        const std::size_t j = first + i;
                        differ += std::memcmp(&vx[i], &ux[j], 4) != 0 || std::memcmp(&vy[i], &uy[j], 4) != 0 ||
                                  std::memcmp(&vz[i], &uz[j], 4) != 0;
                    }
                }
            }
            EXPECT_EQ(differ, 0u) << preset.name << " at t = " << t;
        }
    }
}

}  // namespace
}  // namespace windfx
