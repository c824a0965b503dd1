#include "engine/sim/kinds/dust_kind.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/sim/schemes/second_order_step.h"

namespace windfx {
namespace {

using S = SecondOrderScheme;

DustDef dust(S scheme, double drag)
{
    DustDef d;
    d.method.scheme = scheme;
    d.drag = drag;
    return d;
}

ParticleSet particlesAt(std::size_t n, bool drift)
{
    ParticleSet p(drift);
    p.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        p.px[i] = -1.0f + 0.01f * float(i), p.py[i] = 0.3f, p.pz[i] = 1.0f + 0.002f * float(i);
        p.id[i] = static_cast<std::int64_t>(i);
    }
    return p;
}

// Runs frames of `frameTime` with `steps` equal steps each, the way the simulation does.
void runFrames(DustIntegrator& dust, ParticleSet& p, int frames, int steps, double frameTime)
{
    for (int f = 0; f < frames; ++f) {
        for (int s = 0; s < steps; ++s) {
            const double t0 = frameTime * (f + double(s) / steps);
            dust.beginStep(p, t0);
            dust.step(p, Step{t0, s + 1 == steps ? frameTime * (f + 1) : t0 + frameTime / steps, s + 1 == steps});
        }
        dust.finishFrame(p, frameTime * (f + 1));
    }
}

TEST(DustKind, AccelerationIsGravityPlusDragTowardsTheWindWithItsJacobians)
{
    const WindField wind({UniformFlow(UniformFlowDef{{2.0, 0.0, 0.0}}),
                          LineVortex(LineVortexDef{{{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}}, 1.0, 0.5})});
    const DustAcceleration a(wind, dust(S::BackwardEuler, 7.0));
    EXPECT_TRUE(a.linearInVelocity());  // until quadratic_drag is switched on (forces_test.cpp)
    float x[3] = {0.4f}, y[3] = {0.2f}, z[3] = {1.0f}, vx[3] = {0.5f}, vy[3] = {-0.5f}, vz[3] = {0.1f};
    float ax[1], ay[1], az[1];
    float jx[9][1], jv[9][1];
    float *jxp[9], *jvp[9];
    for (int k = 0; k < 9; ++k) jxp[k] = jx[k], jvp[k] = jv[k];
    a.accelerate<float>(0.5, 0, {x, y, z, 1}, {vx, vy, vz, 1}, {ax, ay, az, 1}, {jxp, jvp});
    const WindSample u = wind.sampleAt({x[0], y[0], z[0]}, 0.5);
    EXPECT_NEAR(ax[0], 7.0 * (u.velocity.x() - vx[0]), 1e-4);
    EXPECT_NEAR(ay[0], 7.0 * (u.velocity.y() - vy[0]), 1e-4);
    EXPECT_NEAR(az[0], -9.81 + 7.0 * (u.velocity.z() - vz[0]), 1e-4);
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(jx[3 * r + c][0], 7.0 * u.jacobian(r, c), 1e-4) << r << c;
            EXPECT_EQ(jv[3 * r + c][0], r == c ? -7.0f : 0.0f);
        }
    }
}

TEST(DustKind, FallsAtTheSettlingSpeedInStillAir)
{
    const WindField still;
    for (S scheme : {S::StaggeredImplicitExplicit, S::SymplecticEuler, S::BackwardEuler, S::ImplicitCompromise,
                     S::Trapezoidal, S::RK4}) {
        DustIntegrator integrator(dust(scheme, 20.0), still);
        ParticleSet p = particlesAt(10, integrator.tracksDrift());
        runFrames(integrator, p, 24, 8, 1.0 / 24);  // 1 s = 20 time constants
        SCOPED_TRACE(secondOrderSchemeName(scheme));
        for (std::size_t i = 0; i < p.size(); ++i) {
            EXPECT_NEAR(p.vz[i], -9.81 / 20.0, 1e-4);
            EXPECT_NEAR(p.vx[i], 0.0, 1e-7);
        }
    }
}

// The step the collisions' swept test takes moves the dust exactly as step() does (the same
// random kicks) and hands back every position as it was before the step.
TEST(DustKind, ARecordedStepGivesThePositionsBeforeIt)
{
    const WindField still;
    DustDef def = dust(S::StaggeredImplicitExplicit, 20.0);
    def.brownian = 0.3;
    DustIntegrator a(def, still, 5), b(def, still, 5);
    ParticleSet plain = particlesAt(3000, a.tracksDrift()), recorded = particlesAt(3000, b.tracksDrift());
    for (std::size_t i = 0; i < plain.size(); ++i) plain.vx[i] = recorded.vx[i] = 0.5f + 0.001f * float(i);
    const Column<float> x0 = plain.px, z0 = plain.pz;
    const Step step{0.0, 0.04, false};
    a.beginStep(plain, step.t0);
    b.beginStep(recorded, step.t0);
    a.step(plain, step);
    const std::size_t n = recorded.size();
    Column<float> sx(n, -1.0f), sy(n, -1.0f), sz(n, -1.0f);
    b.stepRecordingStart(recorded, step, Vec3Span<float>{sx.data(), sy.data(), sz.data(), n});
    EXPECT_EQ(sx, x0);
    EXPECT_EQ(sz, z0);
    EXPECT_EQ(recorded.px, plain.px);
    EXPECT_EQ(recorded.vz, plain.vz);
    EXPECT_NE(plain.px, x0);  // it moved
}

TEST(DustKind, FreeFallIsExactUnderTheStaggeredSchemes)
{
    const WindField still;
    for (S scheme : {S::StaggeredSymplecticEuler, S::StaggeredImplicitExplicit}) {
        DustIntegrator integrator(dust(scheme, 0.0), still);
        ParticleSet p = particlesAt(4, true);
        p.vx[0] = 3.0f, p.vz[0] = 5.0f;
        const float x0 = p.px[0], z0 = p.pz[0];
        runFrames(integrator, p, 12, 3, 1.0 / 24);
        const double t = 0.5;
        EXPECT_NEAR(p.px[0], x0 + 3.0 * t, 2e-6);
        EXPECT_NEAR(p.pz[0], z0 + 5.0 * t - 0.5 * 9.81 * t * t, 2e-6);
        EXPECT_NEAR(p.vz[0], 5.0 - 9.81 * t, 2e-6);
    }
}

// Dust with D/m = 10⁴ s⁻¹ in a swirling, sheared wind at one step per frame (Δt·D ≈ 417): the
// implicit solves must converge, and the dust must ride the wind at its settling offset.
TEST(DustKind, ImplicitSolvesConvergeForStiffDragWithLargeSteps)
{
    LineVortexDef vortex;
    vortex.axis.center = {0.0, 0.0, 0.0};
    vortex.coreRadius = 0.8;
    vortex.speed = 2.0;
    CurlNoiseDef noise;
    noise.amplitude = 0.5;
    noise.featureSize = 2.0;
    noise.octaves = 2;
    const WindField wind({UniformFlow(UniformFlowDef{{1.0, 0.0, 0.3}}), LineVortex(vortex), CurlNoise(noise)});
    for (S scheme : {S::BackwardEuler, S::ImplicitCompromise, S::Trapezoidal, S::CentralDifferencing,
                     S::StaggeredImplicitExplicit}) {
        DustIntegrator integrator(dust(scheme, 1e4), wind);
        ParticleSet p = particlesAt(300, integrator.tracksDrift());
        runFrames(integrator, p, 6, 1, 1.0 / 24);
        SCOPED_TRACE(secondOrderSchemeName(scheme));
        EXPECT_EQ(integrator.solveCounts().unconverged, 0u);
        EXPECT_GT(integrator.solveCounts().solves, 0u);
        // Trapezoidal and central differencing ring at Δt·D ≫ 2; the implicit compromise takes the
        // wind at the step's midpoint: only the backward-Euler velocity solves sit on the wind at x.
        if (scheme != S::BackwardEuler && scheme != S::StaggeredImplicitExplicit) continue;
        for (std::size_t i = 0; i < p.size(); ++i) {
            ASSERT_TRUE(std::isfinite(p.px[i] + p.vx[i])) << i;
            const Eigen::Vector3d u = wind.sampleAt({p.px[i], p.py[i], p.pz[i]}, 0.25).velocity;
            // Backward-Euler-like velocity solves put v on the wind at the particle plus g/D.
            EXPECT_NEAR(p.vx[i], u.x(), 0.01) << secondOrderSchemeName(scheme) << " particle " << i;
            EXPECT_NEAR(p.vz[i], u.z() - 9.81e-4, 0.01) << i;
        }
    }
}

TEST(DustKind, VelocitySolvesAreClosedFormAndPositionSolvesIterate)
{
    LineVortexDef vortex;
    vortex.coreRadius = 0.5;
    const WindField wind({LineVortex(vortex)});
    // a is linear in v: a solve that keeps x fixed is exact after one Newton step.
    DustIntegrator closed(dust(S::StaggeredImplicitExplicit, 50.0), wind);
    ParticleSet p = particlesAt(100, true);
    runFrames(closed, p, 2, 3, 1.0 / 24);
    EXPECT_EQ(closed.solveCounts().iterations, closed.solveCounts().solves);
    EXPECT_EQ(closed.solveCounts().solves, 100u * (2 * 3 + 2));  // every kick, the closing ones too
    // Backward Euler also moves x: Newton iterates, and converges.
    DustIntegrator newton(dust(S::BackwardEuler, 50.0), wind);
    ParticleSet q = particlesAt(100, false);
    runFrames(newton, q, 2, 3, 1.0 / 24);
    EXPECT_GT(newton.solveCounts().iterations, 2 * newton.solveCounts().solves);
    EXPECT_EQ(newton.solveCounts().unconverged, 0u);
}

// Brownian jitter with drag is an Ornstein–Uhlenbeck velocity: variance σ²/(2D) per axis.
TEST(DustKind, BrownianJitterSettlesAtTheOrnsteinUhlenbeckVariance)
{
    DustDef def = dust(S::StaggeredImplicitExplicit, 10.0);
    def.gravity = {0.0, 0.0, 0.0};
    def.brownian = 0.6;
    const WindField still;
    DustIntegrator integrator(def, still, 42);
    ParticleSet p = particlesAt(20000, true);
    runFrames(integrator, p, 24, 16, 1.0 / 24);  // 1 s = 10 relaxation times, Δt·D ≈ 0.026
    double sum = 0, sumSquares = 0;
    for (std::size_t i = 0; i < p.size(); ++i) sum += p.vx[i], sumSquares += double(p.vx[i]) * p.vx[i];
    const double mean = sum / p.size(), variance = sumSquares / p.size() - mean * mean;
    EXPECT_NEAR(mean, 0.0, 0.01);
    EXPECT_NEAR(variance / (0.36 / 20.0), 1.0, 0.1);
    // The same seed gives the same jitter; another seed another.
    DustIntegrator again(def, still, 42), other(def, still, 43);
    ParticleSet a = particlesAt(100, true), b = particlesAt(100, true);
    runFrames(again, a, 2, 4, 1.0 / 24);
    runFrames(other, b, 2, 4, 1.0 / 24);
    ParticleSet c = particlesAt(100, true);
    DustIntegrator third(def, still, 42);
    runFrames(third, c, 2, 4, 1.0 / 24);
    EXPECT_EQ(a.vx, c.vx);
    EXPECT_NE(a.vx, b.vx);
}

TEST(DustKind, NewtonCountsSolvesThatDoNotConverge)
{
    LineVortexDef vortex;
    vortex.axis.center = {0.0, 0.0, 0.0};
    vortex.coreRadius = 0.2;
    vortex.speed = 20.0;
    const WindField wind({LineVortex(vortex)});
    DustDef def = dust(S::BackwardEuler, 1e3);
    def.newton.maxIterations = 1;  // one iteration cannot converge in a nonlinear wind
    def.newton.tolerance = 1e-12;
    DustIntegrator integrator(def, wind);
    ParticleSet p = particlesAt(50, false);
    runFrames(integrator, p, 1, 1, 0.5);
    EXPECT_EQ(integrator.solveCounts().solves, 50u);
    EXPECT_EQ(integrator.solveCounts().unconverged, 50u);
}

}  // namespace
}  // namespace windfx
