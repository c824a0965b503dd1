// The forces of engine/sim/particles/forces.h and the dust kind's quadratic drag: exact Jacobians, analytic
// solutions, conservation laws, partner pairs and their preset errors.
//
// GCC 12 warns falsely (-Wmaybe-uninitialized) that the schemes' chunk scratch, filled for the
// chunk's n particles, reaches DustAcceleration::accelerate<double> uninitialised: the call is out
// of line in this file, so GCC cannot see it reads only those n.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "engine/sim/particles/forces.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>
#include <vector>

#include "core/errors.h"
#include "emitters/births.h"
#include "emitters/counter_rng.h"
#include "engine/scene/scene.h"
#include "engine/sim/kinds/dust_kind.h"
#include "engine/sim/schemes/measurement_problems.h"
#include "engine/sim/schemes/second_order_step.h"
#include "engine/sim/simulation.h"

namespace windfx {
namespace {

using S = SecondOrderScheme;

const WindField kStill;  // integrators keep a reference to their wind

SecondOrderMethod method(S scheme)
{
    SecondOrderMethod m;
    m.scheme = scheme;
    return m;
}

DustDef weightless(S scheme)
{
    DustDef d;
    d.method.scheme = scheme;
    d.drag = 0.0;
    d.gravity = {0.0, 0.0, 0.0};
    return d;
}

using Eval = std::function<void(const double* x, const double* v, double* a, double* jx, double* jv)>;

// Evaluates a double-precision model at one particle: a and both Jacobians (row-major 3×3).
template <class M>
Eval evaluator(const M& model, double t = 0.3)
{
    return [&model, t](const double* x, const double* v, double* a, double* jx, double* jv) {
        double X[3] = {x[0], x[1], x[2]}, V[3] = {v[0], v[1], v[2]};
        double jxv[9][1], jvv[9][1];
        double *jxp[9], *jvp[9];
        for (int k = 0; k < 9; ++k) jxp[k] = jxv[k], jvp[k] = jvv[k];
        model.template accelerate<double>(t, 0, {&X[0], &X[1], &X[2], 1}, {&V[0], &V[1], &V[2], 1},
                                          {&a[0], &a[1], &a[2], 1}, {jxp, jvp});
        for (int k = 0; k < 9; ++k) jx[k] = jxv[k][0], jv[k] = jvv[k][0];
    };
}

// The analytic Jacobians against central differences with step h, relative to the entries' scale.
void expectJacobiansMatchDifferences(const Eval& eval, const double* x, const double* v, double h, double tolerance)
{
    double a[3], jx[9], jv[9];
    eval(x, v, a, jx, jv);
    double scale = 1e-12;
    for (int k = 0; k < 9; ++k) scale = std::max({scale, std::abs(jx[k]), std::abs(jv[k])});
    for (int which = 0; which < 2; ++which) {
        for (int k = 0; k < 3; ++k) {
            double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
            double vp[3] = {v[0], v[1], v[2]}, vm[3] = {v[0], v[1], v[2]};
            (which == 0 ? xp : vp)[k] += h, (which == 0 ? xm : vm)[k] -= h;
            double ap[3], am[3], scratch[18];
            eval(xp, vp, ap, scratch, scratch + 9);
            eval(xm, vm, am, scratch, scratch + 9);
            for (int r = 0; r < 3; ++r) {
                const double difference = (ap[r] - am[r]) / (2 * h);
                const double analytic = (which == 0 ? jx : jv)[3 * r + k];
                EXPECT_NEAR(analytic, difference, tolerance * scale)
                    << (which == 0 ? "da/dx" : "da/dv") << "[" << r << "][" << k << "] at x=(" << x[0] << ", " << x[1]
                    << ", " << x[2] << ") v=(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
            }
        }
    }
}

// Forces alone as a model (no wind, no drag), in double.
struct ForcesModel {
    Forces forces;
    ForceInputs inputs;
    bool linearInVelocity() const { return true; }
    template <class T>
    void accelerate(double, std::size_t first, Vec3Span<const T> x, Vec3Span<const T> v, Vec3Span<T> a,
                    AccelerationJacobians<T> jacobians) const
    {
        for (std::size_t i = 0; i < x.size; ++i) {
            a.x[i] = a.y[i] = a.z[i] = 0;
            for (int k = 0; k < 9; ++k) {
                if (jacobians.position) jacobians.position[k][i] = 0;
                if (jacobians.velocity) jacobians.velocity[k][i] = 0;
            }
        }
        forces.accumulate<T>(first, x, v, a, jacobians, inputs);
    }
};

TEST(Forces, AttractorJacobianMatchesCentralDifferences)
{
    ForcesDef def;
    def.attractors.push_back({false, {0.2, -0.1, 0.4}, 3.0, 0.3, {}});
    def.attractors.push_back({false, {-1.0, 0.5, 0.0}, -1.5, 0.05, {}});  // a repeller
    const ForcesModel model{Forces(def), {}};
    const Eval eval = evaluator(model);
    for (const auto& x : {std::vector<double>{1.0, 0.3, -0.2}, {0.25, -0.05, 0.45}, {-0.9, 0.45, 0.1}}) {
        const double v[3] = {0.3, -0.2, 0.1};
        expectJacobiansMatchDifferences(eval, x.data(), v, 1e-6, 1e-6);
    }
    // Far out, the sum of the two softened inverse squares.
    double x[3] = {10.0, 0.0, 0.0}, v[3] = {}, a[3], jx[9], jv[9];
    eval(x, v, a, jx, jv);
    const double s1 = std::sqrt(9.8 * 9.8 + 0.1 * 0.1 + 0.4 * 0.4 + 0.09), s2 = std::sqrt(11.0 * 11.0 + 0.25 + 0.0025);
    EXPECT_NEAR(a[0], -3.0 * 9.8 / (s1 * s1 * s1) + 1.5 * 11.0 / (s2 * s2 * s2), 1e-14);
    EXPECT_NEAR(a[1], -3.0 * 0.1 / (s1 * s1 * s1) + 1.5 * -0.5 / (s2 * s2 * s2), 1e-14);
}

TEST(Forces, SpringJacobiansMatchCentralDifferencesWithRestLengthAndDamping)
{
    for (double rest : {0.0, 0.7}) {
        ForcesDef def;
        def.springs.push_back({false, {0.1, 0.2, -0.3}, 25.0, rest, 3.0, {}});
        const ForcesModel model{Forces(def), {}};
        const Eval eval = evaluator(model);
        for (const auto& x : {std::vector<double>{1.0, 0.3, -0.2}, {0.3, 0.1, 0.2}, {-0.5, 0.9, -1.1}}) {
            const double v[3] = {0.8, -1.2, 0.4};
            SCOPED_TRACE("rest length " + std::to_string(rest));
            expectJacobiansMatchDifferences(eval, x.data(), v, 1e-6, 1e-6);
        }
    }
    // Hooke at d = 0 is safe: no force, Jacobian −K I.
    ForcesDef def;
    def.springs.push_back({false, {0.0, 0.0, 0.0}, 4.0, 0.0, 1.0, {}});
    const ForcesModel model{Forces(def), {}};
    double x[3] = {}, v[3] = {1.0, 0.0, 0.0}, a[3], jx[9], jv[9];
    evaluator(model)(x, v, a, jx, jv);
    EXPECT_EQ(a[0], 0.0);
    EXPECT_EQ(jx[0], -4.0);
    EXPECT_EQ(jx[1], 0.0);
    EXPECT_EQ(jv[0], 0.0);
}

TEST(Forces, PartnerSpringJacobianHoldsThePartnerAtItsSnapshot)
{
    ForcesDef def;
    def.springs.push_back({true, {}, 10.0, 0.4, 2.0, {}});
    float px[2] = {0.0f, 0.5f}, py[2] = {0.0f, -0.25f}, pz[2] = {0.0f, 0.75f};
    float pv[2] = {0.0f, 0.5f}, qv[2] = {0.0f, 0.25f}, rv[2] = {0.0f, -1.0f};
    const std::int64_t partner[2] = {1, 0};
    ForceInputs in;
    in.partner = partner, in.partnerX = {px, py, pz, 2}, in.partnerV = {pv, qv, rv, 2};
    const ForcesModel model{Forces(def), in};
    const Eval eval = evaluator(model);  // particle 0, whose partner is particle 1
    const double x[3] = {-0.3, 0.4, 0.2}, v[3] = {0.6, 0.1, -0.7};
    expectJacobiansMatchDifferences(eval, x, v, 1e-6, 1e-6);
}

TEST(Forces, QuadraticDragJacobiansMatchCentralDifferences)
{
    LineVortexDef vortex;
    vortex.coreRadius = 0.6;
    vortex.speed = 3.0;
    const WindField wind({UniformFlow(UniformFlowDef{{1.0, 0.5, 0.0}}), LineVortex(vortex)});
    DustDef def;
    def.drag = 4.0;
    def.quadraticDrag = 0.8;
    ForcesDef forces;
    forces.attractors.push_back({false, {0.0, 0.0, 1.0}, 2.0, 0.2, {}});
    forces.springs.push_back({false, {0.5, 0.0, 0.0}, 9.0, 0.3, 1.5, {}});
    const DustAcceleration model(wind, def, forces);
    EXPECT_FALSE(model.linearInVelocity());
    const Eval eval = evaluator(model);
    for (const auto& x : {std::vector<double>{0.4, 0.3, 0.8}, {-0.7, 0.2, 1.3}, {1.5, -1.0, 0.2}}) {
        const double v[3] = {0.2, -0.9, 0.5};
        expectJacobiansMatchDifferences(eval, x.data(), v, 1e-6, 2e-6);
    }
    // Safe where v = u: the quadratic term and its Jacobian vanish there.
    const double x[3] = {0.4, 0.3, 0.8};
    const WindSample u = wind.sampleAt({x[0], x[1], x[2]}, 0.3);
    DustDef quadraticOnly = def;
    quadraticOnly.drag = 0.0;
    const DustAcceleration q(wind, quadraticOnly);
    const double v[3] = {u.velocity.x(), u.velocity.y(), u.velocity.z()};
    double a[3], jx[9], jv[9];
    evaluator(q)(x, v, a, jx, jv);
    for (int k = 0; k < 9; ++k) EXPECT_EQ(jv[k], 0.0);
    EXPECT_NEAR(a[2], -9.81, 1e-12);
}

// ---- The issue's analytic check: linear drag in a uniform wind, with gravity. ----
//   v(t) = u + g/D + (v₀ − u − g/D) e^(−Dt),  x(t) = x₀ + (u + g/D) t + (v₀ − u − g/D)(1 − e^(−Dt))/D

struct Errors {
    double x = 0.0, v = 0.0;
};

Errors dustInUniformWindError(S scheme, int steps)
{
    const Vec3d u{2.0, -1.0, 0.5}, g{0.0, 0.0, -9.81}, v0{-1.0, 3.0, 4.0}, x0{0.5, 0.0, 1.0};
    const double D = 2.0, T = 1.0, h = T / steps;
    const WindField wind({UniformFlow(UniformFlowDef{u})});
    DustDef def;
    def.method = method(scheme);
    def.drag = D, def.gravity = g;
    const DustAcceleration model(wind, def);
    SingleParticle p;
    for (int k = 0; k < 3; ++k) p.x[k] = x0[k], p.v[k] = v0[k];
    SolveCounts counts;
    const NewtonSettings newton{1e-13, 30};
    for (int s = 0; s < steps; ++s) {
        StepSpan<double> span;
        span.time = s * h, span.duration = h;
        stepMotion<double>(def.method, model, p.chunk(), span, newton, counts);
    }
    finishStaggeredMotion<double>(def.method, model, p.chunk(), T, newton, counts);
    EXPECT_EQ(counts.unconverged, 0u);
    Errors e;
    const double decay = std::exp(-D * T);
    for (int k = 0; k < 3; ++k) {
        const double terminal = u[k] + g[k] / D, excess = v0[k] - terminal;
        const double v = terminal + excess * decay, x = x0[k] + terminal * T + excess * (1.0 - decay) / D;
        e.x = std::max(e.x, std::abs(p.x[k] - x)), e.v = std::max(e.v, std::abs(p.v[k] - v));
    }
    return e;
}

TEST(Forces, DustInAUniformWindFollowsTheExactSolutionAtEachSchemesOrder)
{
    // Orders with damping, as docs/INTEGRATORS.md measures them on the damped test equation.
    const std::pair<S, double> expected[] = {
        {S::ForwardEuler, 1},
        {S::SymplecticEuler, 1},
        {S::StaggeredSymplecticEuler, 1},
        {S::RK3, 3},
        {S::RK4, 4},
        {S::BackwardEuler, 1},
        {S::Trapezoidal, 2},
        {S::ImplicitCompromise, 1},
        {S::CentralDifferencing, 2},
        {S::Newmark, 2},
        {S::StaggeredImplicitExplicit, 1},
    };
    for (const auto& [scheme, order] : expected) {
        const Errors e1 = dustInUniformWindError(scheme, 32), e2 = dustInUniformWindError(scheme, 64),
                     e3 = dustInUniformWindError(scheme, 128);
        const double ox = std::log2(e2.x / e3.x), ov = std::log2(e2.v / e3.v);
        SCOPED_TRACE(std::string(secondOrderSchemeName(scheme)) + ": errors x " + std::to_string(e1.x) + " " +
                     std::to_string(e2.x) + " " + std::to_string(e3.x) + " v " + std::to_string(e1.v) + " " +
                     std::to_string(e2.v) + " " + std::to_string(e3.v));
        std::printf("%-28s order x %.3f  order v %.3f  error x at h = 1/128 s: %.3g m\n",
                    std::string(secondOrderSchemeName(scheme)).c_str(), ox, ov, e3.x);
        EXPECT_NEAR(ox, order, 0.15);
        EXPECT_NEAR(ov, order, 0.15);
        EXPECT_LT(e3.x, 0.1);
    }
}

// Runs frames of `frameTime` with `steps` equal steps each, the way the simulation does.
void runFrames(DustIntegrator& dust, ParticleSet& p, int frames, int steps, double frameTime, double start = 0.0)
{
    for (int f = 0; f < frames; ++f) {
        const double t0 = start + frameTime * f;
        for (int s = 0; s < steps; ++s) {
            const double a = t0 + frameTime * s / steps;
            dust.beginStep(p, a);
            dust.step(p, Step{a, s + 1 == steps ? t0 + frameTime : a + frameTime / steps, s + 1 == steps});
        }
        dust.finishFrame(p, t0 + frameTime);
    }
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

TEST(Forces, QuadraticDragFallsAtItsTerminalSpeedAndItsSolvesConverge)
{
    const WindField still;
    for (S scheme : {S::StaggeredImplicitExplicit, S::BackwardEuler, S::ImplicitCompromise, S::SymplecticEuler}) {
        DustDef def;
        def.method = method(scheme);
        def.drag = 0.0, def.quadraticDrag = 2.0;
        DustIntegrator dust(def, still);
        ParticleSet p = particlesAt(20, dust.tracksDrift());
        runFrames(dust, p, 48, 16, 1.0 / 24);  // 2 s: the time scale is 1/√(gc) ≈ 0.23 s
        SCOPED_TRACE(secondOrderSchemeName(scheme));
        for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p.vz[i], -std::sqrt(9.81 / 2.0), 1e-4);
        EXPECT_EQ(dust.solveCounts().unconverged, 0u);
        if (scheme != S::SymplecticEuler) {
            EXPECT_GT(dust.solveCounts().iterations, dust.solveCounts().solves);  // Newton iterated
        }
    }
    // With linear drag too, D v + c v² = g.
    DustDef def;
    def.drag = 3.0, def.quadraticDrag = 0.5;
    DustIntegrator dust(def, still);
    ParticleSet p = particlesAt(4, true);
    runFrames(dust, p, 48, 4, 1.0 / 24);
    const double terminal = (-3.0 + std::sqrt(9.0 + 4.0 * 0.5 * 9.81)) / (2.0 * 0.5);
    EXPECT_NEAR(p.vz[0], -terminal, 1e-4);
}

TEST(Forces, QuadraticDragNewtonSolvesConvergeInAStiffSwirlingWind)
{
    LineVortexDef vortex;
    vortex.coreRadius = 0.5;
    vortex.speed = 4.0;
    const WindField wind({UniformFlow(UniformFlowDef{{1.0, 0.0, 0.0}}), LineVortex(vortex)});
    for (S scheme : {S::StaggeredImplicitExplicit, S::BackwardEuler, S::Trapezoidal, S::ImplicitCompromise}) {
        for (const auto& [c, iterations] :
             {std::pair{20.0, 8}, std::pair{200.0, 8}, std::pair{2000.0, 8}, std::pair{2000.0, 3}}) {
            // The trapezoidal rule rings at Δt·rate ≫ 2 (docs/INTEGRATORS.md): at c = 2000 its
            // solves need more than the default 8 iterations.
            if (scheme == S::Trapezoidal && c == 2000.0 && iterations == 8) continue;
            DustDef def;
            def.method = method(scheme);
            def.drag = 50.0, def.quadraticDrag = c;
            def.newton.maxIterations = iterations;
            DustIntegrator dust(def, wind);
            ParticleSet p = particlesAt(200, dust.tracksDrift());
            for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = 5.0f;  // far from the wind
            runFrames(dust, p, 6, 2, 1.0 / 24);
            SCOPED_TRACE(std::string(secondOrderSchemeName(scheme)) + " c=" + std::to_string(c) +
                         " iterations=" + std::to_string(iterations));
            std::printf("%s c=%g cap=%d: %.2f Newton iterations per solve\n",
                        std::string(secondOrderSchemeName(scheme)).c_str(), c, iterations,
                        double(dust.solveCounts().iterations) / double(dust.solveCounts().solves));
            if (iterations == 3) {
                EXPECT_GT(dust.solveCounts().unconverged, 0u);  // too few: counted, never silent
                continue;
            }
            EXPECT_EQ(dust.solveCounts().unconverged, 0u);
            EXPECT_GT(dust.solveCounts().iterations, 2 * dust.solveCounts().solves);
            for (std::size_t i = 0; i < p.size(); ++i) ASSERT_TRUE(std::isfinite(p.vx[i] + p.px[i])) << i;
        }
    }
    // The step controller sees the quadratic rate: D + 2c|w| at the step's start.
    DustDef def;
    def.drag = 1.0, def.quadraticDrag = 3.0;
    const WindField breeze({UniformFlow(UniformFlowDef{{2.0, 0.0, 0.0}})});
    DustIntegrator dust(def, breeze);
    ParticleSet p = particlesAt(3, true);
    p.vx[1] = -2.0f;  // |w| = 4
    EXPECT_NEAR(dust.beginStep(p, 0.0).damping, 1.0 + 2.0 * 3.0 * 4.0, 1e-5);
}

// ---- Springs ----

struct Track {
    std::vector<double> t, r;
};

// One particle on a spring to the origin along x, by frames of one step each.
Track springTrack(S scheme, double K, double L, double D, double x0, double h, int steps)
{
    ForcesDef forces;
    forces.springs.push_back({false, {0.0, 0.0, 0.0}, K, L, D, {0}});
    DustIntegrator dust(weightless(scheme), kStill, 0, forces);
    ParticleSet p(dust.tracksDrift());
    p.resize(1);
    p.px[0] = float(x0), p.py[0] = 0.0f, p.pz[0] = 0.0f;
    Track track;
    for (int s = 0; s < steps; ++s) {
        runFrames(dust, p, 1, 1, h, s * h);
        track.t.push_back((s + 1) * h), track.r.push_back(p.px[0]);
    }
    return track;
}

TEST(Forces, ACriticallyDampedSpringSettlesAtItsRestLengthWithoutOvershoot)
{
    const double K = 16.0, L = 0.5;
    EXPECT_DOUBLE_EQ(criticalDamping(K), 8.0);
    for (S scheme : {S::StaggeredImplicitExplicit, S::ImplicitCompromise, S::StaggeredSymplecticEuler}) {
        const Track track = springTrack(scheme, K, L, criticalDamping(K), 2.0, 0.005, 1000);  // 5 s = 20/√K
        SCOPED_TRACE(secondOrderSchemeName(scheme));
        double lowest = 1e9;
        for (double r : track.r) lowest = std::min(lowest, r);
        EXPECT_GT(lowest, L - 1e-3 * 1.5);  // no overshoot beyond 0.1 % of the initial stretch
        EXPECT_NEAR(track.r.back(), L, 1e-5);
        // The exact critically damped approach from rest: r − L = s₀ (1 + ωt) e^(−ωt), ω = √K.
        const double t = track.t[99], exact = L + 1.5 * (1 + 4.0 * t) * std::exp(-4.0 * t);
        EXPECT_NEAR(track.r[99], exact, 0.01);
    }
}

TEST(Forces, AnUnderDampedSpringOscillatesAtRootK)
{
    const double K = 25.0, L = 0.3;
    // From a stretch of 0.2, so the particle never passes through the anchor.
    const Track track = springTrack(S::StaggeredSymplecticEuler, K, L, 0.5, 0.5, 0.001, 10000);
    // Upward crossings of the rest length, interpolated; the period of a lightly damped spring
    // is 2π/√(K − D²/4).
    std::vector<double> crossings;
    for (std::size_t i = 1; i < track.r.size(); ++i) {
        if (track.r[i - 1] < L && track.r[i] >= L) {
            const double f = (L - track.r[i - 1]) / (track.r[i] - track.r[i - 1]);
            crossings.push_back(track.t[i - 1] + f * (track.t[i] - track.t[i - 1]));
        }
    }
    ASSERT_GE(crossings.size(), 5u);
    const double period = (crossings.back() - crossings.front()) / double(crossings.size() - 1);
    EXPECT_NEAR(period, 2 * std::numbers::pi / std::sqrt(K - 0.0625), 2e-3);
    EXPECT_NEAR(2 * std::numbers::pi / period, std::sqrt(K), 0.01);
}

TEST(Forces, DampingAlongTheSpringDoesNotDampARotationAboutTheAnchor)
{
    const double K = 9.0, L = 0.5, r0 = 1.0;
    ForcesDef forces;
    forces.springs.push_back({false, {0.0, 0.0, 0.0}, K, L, 2.0, {0}});
    DustIntegrator dust(weightless(S::SymplecticEuler), kStill, 0, forces);
    ParticleSet p;
    p.resize(1);
    // Circling at the speed a stretched spring holds (v²/r = K (r − L)), with a radial kick.
    const double speed = std::sqrt(K * (r0 - L) * r0);
    p.px[0] = float(r0), p.vy[0] = float(speed), p.vx[0] = 0.5f;
    const double momentum0 = double(p.px[0]) * p.vy[0] - double(p.py[0]) * p.vx[0];
    double largestError = 0;
    for (int f = 0; f < 400; ++f) {  // 10 s, many revolutions
        runFrames(dust, p, 1, 10, 1.0 / 40, f / 40.0);
        const double momentum = double(p.px[0]) * p.vy[0] - double(p.py[0]) * p.vx[0];
        largestError = std::max(largestError, std::abs(momentum - momentum0) / momentum0);
    }
    std::printf("angular momentum about the anchor: relative error <= %.3g over 4000 steps\n", largestError);
    EXPECT_LT(largestError, 1e-4);  // float rounding over 4000 steps
    // The radial kick was damped: the particle circles at constant radius, still at speed.
    const double r = std::hypot(p.px[0], p.py[0]);
    const double radial = (p.px[0] * p.vx[0] + p.py[0] * p.vy[0]) / r;
    // (v is half a step behind x in symplectic Euler: |radial| ≈ ½Δt v²/r = 0.006 on a circle.)
    EXPECT_LT(std::abs(radial), 0.01);
    const double tangential = momentum0 / r;
    EXPECT_NEAR(tangential * tangential / r, K * (r - L), 0.01 * K * (r - L));  // a circular orbit again
    EXPECT_GT(tangential, 0.9 * speed);
}

// ---- Orbits ----

double orbitEnergy(const SingleParticle& p, double mu, double eps)
{
    const double r2 = p.x[0] * p.x[0] + p.x[1] * p.x[1] + p.x[2] * p.x[2];
    return 0.5 * (p.v[0] * p.v[0] + p.v[1] * p.v[1] + p.v[2] * p.v[2]) - mu / std::sqrt(r2 + eps * eps);
}

struct OrbitRun {
    double largestDrift = 0.0, finalDrift = 0.0, finalRadius = 0.0;
};

OrbitRun runOrbit(S scheme, int periods, int stepsPerPeriod)
{
    const double mu = 2.0, eps = 0.1, r = 1.0;
    ForcesDef def;
    def.attractors.push_back({false, {0.0, 0.0, 0.0}, mu, eps, {}});
    const ForcesModel model{Forces(def), {}};
    // Circular in the softened potential: v²/r = μ r/(r² + ε²)^{3/2}; √(μ/r) as ε → 0.
    const double speed = std::sqrt(mu * r * r / std::pow(r * r + eps * eps, 1.5));
    const double period = 2 * std::numbers::pi * r / speed, h = period / stepsPerPeriod;
    SingleParticle p;
    p.x[0] = r, p.v[1] = speed;
    const double e0 = orbitEnergy(p, mu, eps);
    OrbitRun run;
    SolveCounts counts;
    const NewtonSettings newton{1e-13, 20};
    for (int k = 0; k < periods; ++k) {  // one period per frame
        for (int s = 0; s < stepsPerPeriod; ++s) {
            StepSpan<double> span;
            span.time = (k * stepsPerPeriod + s) * h, span.duration = h;
            stepMotion<double>(method(scheme), model, p.chunk(), span, newton, counts);
        }
        finishStaggeredMotion<double>(method(scheme), model, p.chunk(), (k + 1) * period, newton, counts);
        const double drift = (orbitEnergy(p, mu, eps) - e0) / std::abs(e0);
        run.largestDrift = std::max(run.largestDrift, std::abs(drift)), run.finalDrift = drift;
    }
    run.finalRadius = std::hypot(p.x[0], p.x[1]);
    return run;
}

TEST(Forces, AnOrbitKeepsItsEnergyUnderStaggeredSymplecticEulerAndForwardEulerDrifts)
{
    const OrbitRun leapfrog = runOrbit(S::StaggeredSymplecticEuler, 200, 100);
    EXPECT_LT(leapfrog.largestDrift, 1e-5);  // O((Δt ω)²) and bounded over 200 periods
    EXPECT_NEAR(leapfrog.finalRadius, 1.0, 1e-3);
    std::printf("circular orbit, 200 periods at 100 steps: staggered symplectic Euler |dE/E| <= %.3g\n",
                leapfrog.largestDrift);
    const OrbitRun forward = runOrbit(S::ForwardEuler, 200, 100);
    EXPECT_GT(forward.finalDrift, 0.5);  // gains energy every step and spirals out
    EXPECT_GT(forward.finalRadius, 1.5);
    std::printf("forward Euler dE/E = %.3g, radius %.3g\n", forward.finalDrift, forward.finalRadius);
    const OrbitRun symplectic = runOrbit(S::SymplecticEuler, 200, 100);
    std::printf("symplectic Euler |dE/E| <= %.3g\n", symplectic.largestDrift);
    EXPECT_LT(symplectic.largestDrift, 0.05);  // bounded, no secular growth
    EXPECT_LT(std::abs(symplectic.finalDrift), 0.05);
}

TEST(Forces, AnEccentricOrbitsEnergyStaysBoundedUnderStaggeredSymplecticEuler)
{
    const double mu = 1.0, eps = 0.05;
    ForcesDef def;
    def.attractors.push_back({false, {0.0, 0.0, 0.0}, mu, eps, {}});
    const ForcesModel model{Forces(def), {}};
    const double h = 0.01;
    auto run = [&](S scheme) {
        SingleParticle p;
        p.x[0] = 1.0, p.v[1] = 0.7;  // eccentric: closest approach ≈ 0.3
        const double e0 = orbitEnergy(p, mu, eps);
        double largest = 0, final = 0;
        SolveCounts counts;
        const NewtonSettings newton{1e-13, 20};
        for (int frame = 0; frame < 500; ++frame) {  // ≈ 200 periods of ~2.5 s
            for (int s = 0; s < 100; ++s) {
                StepSpan<double> span;
                span.time = (frame * 100 + s) * h, span.duration = h;
                stepMotion<double>(method(scheme), model, p.chunk(), span, newton, counts);
            }
            finishStaggeredMotion<double>(method(scheme), model, p.chunk(), (frame + 1) * 100 * h, newton, counts);
            final = (orbitEnergy(p, mu, eps) - e0) / std::abs(e0);
            largest = std::max(largest, std::abs(final));
        }
        return std::pair{largest, final};
    };
    const auto [leapfrogLargest, leapfrogFinal] = run(S::StaggeredSymplecticEuler);
    EXPECT_LT(leapfrogLargest, 0.02);
    EXPECT_LT(std::abs(leapfrogFinal), 0.02);
    const auto [forwardLargest, forwardFinal] = run(S::ForwardEuler);
    std::printf("eccentric orbit: staggered symplectic Euler |dE/E| <= %.3g, forward Euler dE/E = %.3g\n",
                leapfrogLargest, forwardFinal);
    EXPECT_GT(forwardFinal, 0.2);
    EXPECT_GT(forwardLargest, 10 * leapfrogLargest);
}

// ---- Partners ----

ParticleSet pairParticles(bool drift)
{
    ParticleSet p(drift);
    p.resize(3);
    const float x[3][3] = {{0.0f, 0.0f, 1.0f}, {0.8f, 0.3f, 1.2f}, {-1.0f, 0.0f, 0.5f}};
    const float v[3][3] = {{0.5f, -0.2f, 0.1f}, {-1.0f, 0.6f, 0.4f}, {0.2f, 0.3f, -0.1f}};
    for (std::size_t i = 0; i < 3; ++i) {
        p.px[i] = x[i][0], p.py[i] = x[i][1], p.pz[i] = x[i][2];
        p.vx[i] = v[i][0], p.vy[i] = v[i][1], p.vz[i] = v[i][2];
        p.id[i] = particleId(0, i);  // births 0 and 1 pair up; birth 2's partner is not yet born
    }
    return p;
}

ForcesDef partnerForces()
{
    ForcesDef def;
    def.springs.push_back({true, {}, 40.0, 0.5, 2.0, {0}});
    def.attractors.push_back({true, {}, 0.3, 0.1, {0}});
    return def;
}

TEST(Forces, PartnerPairsConserveTheirMomentumToRounding)
{
    for (S scheme : {S::SymplecticEuler, S::StaggeredSymplecticEuler}) {
        DustIntegrator dust(weightless(scheme), kStill, 0, partnerForces());
        ParticleSet p = pairParticles(dust.tracksDrift());
        const double momentum0[3] = {double(p.vx[0]) + p.vx[1], double(p.vy[0]) + p.vy[1], double(p.vz[0]) + p.vz[1]};
        const float lone[3] = {p.vx[2], p.vy[2], p.vz[2]};
        double largestError = 0, largestChange = 0;
        for (int f = 0; f < 100; ++f) {
            runFrames(dust, p, 1, 8, 1.0 / 24, f / 24.0);  // Δt√(2K) ≈ 0.047
            const double momentum[3] = {double(p.vx[0]) + p.vx[1], double(p.vy[0]) + p.vy[1],
                                        double(p.vz[0]) + p.vz[1]};
            for (int k = 0; k < 3; ++k) largestError = std::max(largestError, std::abs(momentum[k] - momentum0[k]));
            largestChange = std::max(largestChange, std::abs(double(p.vx[0]) - 0.5));
        }
        SCOPED_TRACE(secondOrderSchemeName(scheme));
        std::printf("%s: pair momentum error <= %.3g m/s over 800 steps\n",
                    std::string(secondOrderSchemeName(scheme)).c_str(), largestError);
        EXPECT_LT(largestError, 2e-5);  // float rounding of 800 steps of O(1) velocities
        EXPECT_GT(largestChange, 0.3);  // the forces really act
        // The pair's relative motion along the spring is damped (from 1.03 m/s); its rotation is not.
        const double d[3] = {double(p.px[1]) - p.px[0], double(p.py[1]) - p.py[0], double(p.pz[1]) - p.pz[0]};
        const double w[3] = {double(p.vx[1]) - p.vx[0], double(p.vy[1]) - p.vy[0], double(p.vz[1]) - p.vz[0]};
        const double separation = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        EXPECT_LT(std::abs(d[0] * w[0] + d[1] * w[1] + d[2] * w[2]) / separation, 0.05);
        EXPECT_GT(separation, 0.5);  // the rotation stretches the spring
        // Birth 2's partner, birth 3, is not born: it feels nothing.
        EXPECT_EQ(p.vx[2], lone[0]);
        EXPECT_EQ(p.vy[2], lone[1]);
        EXPECT_EQ(p.vz[2], lone[2]);
    }
}

TEST(Forces, APartnerThatDiedLeavesItsPairedParticleFree)
{
    DustIntegrator dust(weightless(S::SymplecticEuler), kStill, 0, partnerForces());
    ParticleSet p = pairParticles(false);
    p.removeIf({0, 1, 0});  // birth 1 died
    const float vx = p.vx[0];
    runFrames(dust, p, 2, 4, 1.0 / 24);
    EXPECT_EQ(p.vx[0], vx);
}

TEST(Forces, PartnerMapPairsBirthOrderWithinEachEmitter)
{
    ParticleSet p;
    // Emitter 0 births 0..3, emitter 1 births 0..2, interleaved as steps append them; 0:2 died.
    const std::pair<std::uint32_t, std::uint64_t> births[] = {{0, 0}, {0, 1}, {1, 0}, {0, 3}, {1, 1}, {1, 2}};
    p.resize(std::size(births));
    for (std::size_t i = 0; i < std::size(births); ++i) {
        p.id[i] = particleId(births[i].first, births[i].second);
    }
    ForceSnapshot snapshot;
    snapshot.capture(p, true);
    const std::int64_t expected[] = {1, 0, 4, -1, 2, -1};
    for (std::size_t i = 0; i < std::size(births); ++i) EXPECT_EQ(snapshot.inputs().partner[i], expected[i]) << i;
}

std::uint64_t hashParticles(const ParticleSet& p)
{
    std::uint64_t h = 0x12345678;
    auto mixIn = [&h](const auto& column) {
        for (const auto& v : column) {
            std::uint64_t bits = 0;
            std::memcpy(&bits, &v, sizeof v);
            h = mix64(h ^ bits);
        }
    };
    mixIn(p.id), mixIn(p.px), mixIn(p.py), mixIn(p.pz), mixIn(p.vx), mixIn(p.vy), mixIn(p.vz);
    return h;
}

const char* kPairedDust = R"(
[scene]
frames = [1, 12]
[dust]
drag = 2.0
[[wind.curl_noise]]
amplitude = 1.0
[[emitter]]
name = "pairs"
kind = "dust"
shape = "sphere"
center = [0.0, 0.0, 2.0]
radius = 0.5
rate = 4000
speed = 1.0
cone_angle = 60
[[emitter]]
name = "loose"
kind = "dust"
center = [1.0, 0.0, 2.0]
rate = 1500
[[spring]]
anchor = "partner"
stiffness = 30.0
rest_length = 0.2
damping = "critical"
emitters = ["pairs"]
[[attractor]]
center = [0.0, 0.0, 2.0]
strength = 0.5
emitters = ["loose"]
[[attractor]]
center = "partner"
strength = 0.05
emitters = ["pairs"]
)";

std::uint64_t runPairsWithThreads(int threads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    Simulation sim(parseScene(kPairedDust, "pairs.toml", "pairs").simulation);
    for (int f = 0; f < 12; ++f) sim.advanceFrame();
    EXPECT_GT(sim.particles(ParticleKind::Dust).size(), 1000u);  // several chunks of 256
    return hashParticles(sim.particles(ParticleKind::Dust));
}

TEST(Forces, PartnerForcesAreIdenticalWhateverTheThreadCount)
{
    const std::uint64_t one = runPairsWithThreads(1);
    for (int threads : {2, 7}) {
        const std::uint64_t other = runPairsWithThreads(threads);
        EXPECT_EQ(other, one) << "threads=" << threads << " observed hash " << std::hex << other << " vs " << one;
    }
}

// ---- Presets ----

std::string presetError(const std::string& forces)
{
    const std::string toml = std::string(
                                 "[[emitter]]\nname = \"dusty\"\nkind = \"dust\"\n[[emitter]]\nname = "
                                 "\"smoky\"\n") +
                             forces;
    try {
        parseScene(toml, "forces.toml", "forces");
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

TEST(Forces, PresetsParseEveryKey)
{
    const SceneDef scene = parseScene(kPairedDust, "pairs.toml", "pairs");
    ASSERT_EQ(scene.simulation.forces.springs.size(), 1u);
    ASSERT_EQ(scene.simulation.forces.attractors.size(), 2u);
    const SpringDef& s = scene.simulation.forces.springs[0];
    EXPECT_TRUE(s.partner);
    EXPECT_DOUBLE_EQ(s.stiffness, 30.0);
    EXPECT_DOUBLE_EQ(s.restLength, 0.2);
    EXPECT_DOUBLE_EQ(s.damping, 2.0 * std::sqrt(30.0));
    EXPECT_EQ(s.emitters, std::vector<std::uint16_t>{0});
    EXPECT_FALSE(scene.simulation.forces.attractors[0].partner);
    EXPECT_DOUBLE_EQ(scene.simulation.forces.attractors[0].center.z, 2.0);
    EXPECT_DOUBLE_EQ(scene.simulation.forces.attractors[0].softening, 0.1);
    EXPECT_EQ(scene.simulation.forces.attractors[0].emitters, std::vector<std::uint16_t>{1});
    // Without `emitters`: every dust emitter, never smoke.
    const SceneDef all = parseScene(
        "[[emitter]]\nkind = \"smoke\"\n[[emitter]]\nkind = \"dust\"\n[[spring]]\nanchor = [0, 0, 1]\nstiffness = 2\n"
        "damping = 0.5\n[dust]\nquadratic_drag = 0.25\n",
        "all.toml", "all");
    EXPECT_EQ(all.simulation.forces.springs[0].emitters, std::vector<std::uint16_t>{1});
    EXPECT_DOUBLE_EQ(all.simulation.forces.springs[0].damping, 0.5);
    EXPECT_DOUBLE_EQ(all.simulation.dust.quadraticDrag, 0.25);
}

TEST(Forces, PresetErrorsNameTheFileLineAndKey)
{
    const std::pair<std::string, std::string> cases[] = {
        {"[[spring]]\nanchor = [0, 0, 1]\nstiffness = 1\nstifness = 2\n",
         "forces.toml:9:1: spring[0].stifness: unknown key (did you mean \"spring[0].stiffness\"?)"},
        {"[[spring]]\nanchor = [0, 0, 1]\nstiffness = -3\n",
         "forces.toml:8:13: spring[0].stiffness: expected a number in [0, 1e+08], got -3"},
        {"[[attractor]]\ncenter = [0, 0, 1]\nstrength = 1\nemitters = [\"dustyy\"]\n",
         "forces.toml:9:12: attractor[0].emitters: no emitter is named \"dustyy\" (did you mean \"dusty\"?)"},
        {"[[attractor]]\ncenter = \"partner\"\nstrength = 1\n",
         "forces.toml:6:1: attractor[0].emitters: required when center = \"partner\""},
        {"[[spring]]\nanchor = \"partner\"\nstiffness = 1\n",
         "forces.toml:6:1: spring[0].emitters: required when anchor = \"partner\""},
        {"[[spring]]\nanchor = [0, 0, 1]\nstiffness = 1\nemitters = [\"smoky\"]\n",
         "spring[0].emitters: \"smoky\" emits smoke, which follows the wind and feels no forces"},
        {"[[spring]]\nanchor = \"partnr\"\nstiffness = 1\n",
         "forces.toml:7:10: spring[0].anchor: expected [x, y, z] or \"partner\", got \"partnr\""},
        {"[[spring]]\nanchor = [0, 0, 1]\nstiffness = 1\ndamping = \"critcal\"\n",
         "spring[0].damping: expected a number in [0, 1e6] or \"critical\", got \"critcal\""},
        {"[[attractor]]\ncenter = [0, 0, 1]\n", "attractor[0].strength: required"},
        {"[[attractor]]\ncenter = [0, 0, 1]\nstrength = 1\nsoftening = 0\n",
         "attractor[0].softening: expected a number in (0, 1e+06], got 0"},
        {"[dust]\nquadratic_drag = -1\n", "dust.quadratic_drag: expected a number in [0, 10000], got -1"},
    };
    for (const auto& [toml, message] : cases) {
        const std::string error = presetError(toml);
        EXPECT_NE(error.find(message), std::string::npos) << "preset:\n" << toml << "\nerror: " << error;
        EXPECT_EQ(error.find('\n'), std::string::npos) << error;  // one line
    }
}

}  // namespace
}  // namespace windfx
