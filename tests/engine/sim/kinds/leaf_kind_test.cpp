#include "engine/sim/kinds/leaf_kind.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/preset_table.h"
#include "engine/scene/scene.h"
#include "engine/sim/particles/orientation.h"
#include "engine/sim/simulation.h"

namespace windfx {
namespace {

// One leaf at rest at height z with orientation q and angular velocity omega.
ParticleSet oneLeaf(bool drift, Quatf q, Vec3f omega = {}, float z = 100.0f)
{
    ParticleSet p(drift, true);
    p.resize(1);
    p.px[0] = 0.0f, p.py[0] = 0.0f, p.pz[0] = z;
    p.vx[0] = p.vy[0] = p.vz[0] = 0.0f;
    p.qw[0] = q.w, p.qx[0] = q.x, p.qy[0] = q.y, p.qz[0] = q.z;
    p.wx[0] = omega.x, p.wy[0] = omega.y, p.wz[0] = omega.z;
    p.id[0] = 1, p.life[0] = 1e9f;
    return p;
}

Quatf aboutX(double angle) { return {float(std::cos(0.5 * angle)), float(std::sin(0.5 * angle)), 0.0f, 0.0f}; }

struct FallRecord {
    double meanSpeed = 0.0;    // m/s, |v| averaged over the second half
    double meanDescent = 0.0;  // m/s, −Δz / Δt over the second half
    double maxTilt = 0.0;      // degrees between the normal and the vertical, second half
    Vec3f normal{};
};

// Drops a leaf for `seconds` with fixed steps and records its fall.
FallRecord fall(const LeafDef& def, ParticleSet p, double seconds, double h = 1.0 / 480.0)
{
    const WindField still;
    LeafIntegrator leaves(def, still, 7);
    const int steps = static_cast<int>(seconds / h), half = steps / 2;
    FallRecord record;
    double zHalf = 0.0;
    for (int k = 0; k < steps; ++k) {
        const double t = k * h;
        leaves.beginStep(p, t);
        leaves.step(p, Step{t, t + h, false});
        if (k == half) zHalf = p.pz[0];
        if (k > half) {
            record.meanSpeed += length(Vec3f{p.vx[0], p.vy[0], p.vz[0]}) / double(steps - half - 1);
            const Vec3f n = bodyNormal({p.qw[0], p.qx[0], p.qy[0], p.qz[0]});
            record.maxTilt = std::max(record.maxTilt, std::acos(std::min(1.0, double(std::abs(n.z)))) * 180.0 / M_PI);
        }
    }
    record.meanDescent = (zHalf - p.pz[0]) / ((steps - half - 1) * h);
    record.normal = bodyNormal({p.qw[0], p.qx[0], p.qy[0], p.qz[0]});
    return record;
}

LeafDef withoutTurning()
{
    LeafDef def;
    def.liftCoefficient = def.rotationalLift = def.torque = def.spin = 0.0;
    return def;
}

TEST(LeafKind, HeldBroadsideOrEdgeOnItFallsAtItsTerminalSpeed)
{
    const LeafDef def = withoutTurning();
    const FallRecord broadside = fall(def, oneLeaf(true, Quatf{}), 10.0);
    EXPECT_NEAR(broadside.meanDescent, def.broadsideTerminalSpeed(), 1e-3 * def.broadsideTerminalSpeed());
    const FallRecord edgeOn = fall(def, oneLeaf(true, aboutX(M_PI / 2)), 20.0);
    EXPECT_NEAR(edgeOn.meanDescent, def.edgeOnTerminalSpeed(), 1e-3 * def.edgeOnTerminalSpeed());
    // The default 1 g, 8 cm leaf.
    EXPECT_NEAR(def.broadsideTerminalSpeed(), 1.63, 0.01);
    EXPECT_NEAR(def.edgeOnTerminalSpeed(), 5.16, 0.02);
}

TEST(LeafKind, TheCentreOfPressureTurnsALeafBroadside)
{
    LeafDef def = withoutTurning();
    def.torque = 0.25;
    const FallRecord r = fall(def, oneLeaf(true, aboutX(1.0)), 10.0);
    EXPECT_GT(std::abs(r.normal.z), 0.999f);
    EXPECT_NEAR(r.meanDescent, def.broadsideTerminalSpeed(), 2e-3 * def.broadsideTerminalSpeed());
}

TEST(LeafKind, ADefaultLeafFluttersAndFallsBetweenItsBroadsideAndEdgeOnSpeeds)
{
    const LeafDef def;
    for (double tilt : {0.3, 1.0, 2.0}) {
        for (bool staggered : {true, false}) {
            LeafDef d = def;
            if (!staggered) d.method.scheme = SecondOrderScheme::SymplecticEuler;
            const FallRecord r = fall(d, oneLeaf(staggered, aboutX(tilt), {0.0f, 3.0f, 0.0f}), 20.0);
            EXPECT_GT(r.meanSpeed, def.broadsideTerminalSpeed()) << tilt;
            EXPECT_LT(r.meanSpeed, def.edgeOnTerminalSpeed()) << tilt;
            // A real leaf of about a gram: 1–2 m/s, turning well away from broadside as it goes.
            EXPECT_GT(r.meanDescent, 1.0) << tilt;
            EXPECT_LT(r.meanDescent, 2.0) << tilt;
            EXPECT_GT(r.maxTilt, 30.0) << tilt;
        }
    }
}

TEST(LeafKind, AccelerationJacobiansMatchFiniteDifferences)
{
    const WindField wind({UniformFlow(UniformFlowDef{{2.0, 0.5, 0.0}}),
                          LineVortex(LineVortexDef{{{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}}, 1.5, 0.5})});
    LeafDef def;
    def.edgeDrag = 0.05;  // so the tilted leaf below is not on the floor
    ParticleSet p = oneLeaf(false, {0.9f, 0.3f, -0.2f, 0.25f}, {1.0f, -2.0f, 0.5f});
    const float norm = std::sqrt(p.qw[0] * p.qw[0] + p.qx[0] * p.qx[0] + p.qy[0] * p.qy[0] + p.qz[0] * p.qz[0]);
    p.qw[0] /= norm, p.qx[0] /= norm, p.qy[0] /= norm, p.qz[0] /= norm;
    LeafAcceleration model(wind, def);
    model.bind(&p);
    // Double-precision finite differences are out of reach of a float model, so use a step that
    // balances truncation against float rounding.
    const float x0[3] = {0.4f, 0.3f, 1.0f}, v0[3] = {0.5f, -0.5f, -0.4f};
    auto eval = [&](const float* x, const float* v, float* a, float* jx, float* jv) {
        float xs[3] = {x[0]}, ys[3] = {x[1]}, zs[3] = {x[2]}, vx[3] = {v[0]}, vy[3] = {v[1]}, vz[3] = {v[2]};
        float ax[1], ay[1], az[1], jxv[9][1], jvv[9][1];
        float *jxp[9], *jvp[9];
        for (int k = 0; k < 9; ++k) jxp[k] = jxv[k], jvp[k] = jvv[k];
        model.accelerate(0.25, 0, {xs, ys, zs, 1}, {vx, vy, vz, 1}, {ax, ay, az, 1}, {jxp, jvp});
        a[0] = ax[0], a[1] = ay[0], a[2] = az[0];
        for (int k = 0; k < 9; ++k) {
            if (jx) jx[k] = jxv[k][0];
            if (jv) jv[k] = jvv[k][0];
        }
    };
    float a[3], jx[9], jv[9];
    eval(x0, v0, a, jx, jv);
    const float e = 1e-3f;
    for (int k = 0; k < 3; ++k) {
        float xp[3] = {x0[0], x0[1], x0[2]}, xm[3] = {x0[0], x0[1], x0[2]};
        float vp[3] = {v0[0], v0[1], v0[2]}, vm[3] = {v0[0], v0[1], v0[2]};
        xp[k] += e, xm[k] -= e, vp[k] += e, vm[k] -= e;
        float ap[3], am[3], bp[3], bm[3];
        eval(xp, v0, ap, nullptr, nullptr);
        eval(xm, v0, am, nullptr, nullptr);
        eval(x0, vp, bp, nullptr, nullptr);
        eval(x0, vm, bm, nullptr, nullptr);
        for (int r = 0; r < 3; ++r) {
            const float scale = 1.0f + std::abs(jv[3 * r + k]) + std::abs(jx[3 * r + k]);
            EXPECT_NEAR(jx[3 * r + k], (ap[r] - am[r]) / (2 * e), 2e-2f * scale) << "dx " << r << k;
            EXPECT_NEAR(jv[3 * r + k], (bp[r] - bm[r]) / (2 * e), 2e-2f * scale) << "dv " << r << k;
        }
    }
}

TEST(LeafKind, ImplicitSchemesSolveTheLeafsNonlinearDrag)
{
    for (auto scheme : {SecondOrderScheme::BackwardEuler, SecondOrderScheme::StaggeredImplicitExplicit,
                        SecondOrderScheme::Trapezoidal}) {
        LeafDef def;
        def.method.scheme = scheme;
        const WindField still;
        LeafIntegrator leaves(def, still, 7);
        ParticleSet p = oneLeaf(leaves.tracksDrift(), aboutX(0.5), {0.0f, 3.0f, 0.0f});
        const FallRecord r = fall(def, p, 10.0, 1.0 / 240.0);
        EXPECT_GT(r.meanSpeed, def.broadsideTerminalSpeed()) << secondOrderSchemeName(scheme);
        EXPECT_LT(r.meanSpeed, def.edgeOnTerminalSpeed()) << secondOrderSchemeName(scheme);
        // And every Newton solve of a step converges.
        ParticleSet q = oneLeaf(leaves.tracksDrift(), aboutX(0.5), {0.0f, 3.0f, 0.0f});
        for (int k = 0; k < 200; ++k) {
            leaves.beginStep(q, k / 240.0);
            leaves.step(q, Step{k / 240.0, (k + 1) / 240.0, false});
        }
        EXPECT_GT(leaves.solveCounts().solves, 0u);
        EXPECT_EQ(leaves.solveCounts().unconverged, 0u) << secondOrderSchemeName(scheme);
    }
}

TEST(LeafKind, LeavesSpinWithTheAirAndTheTorqueIsAStepLimit)
{
    // A leaf held in a vortex core turns with the air: ω → ½ ∇×u.
    const LineVortexDef vortex{{{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}}, 1.0, 1.0};
    const WindField wind({LineVortex(vortex)});
    LeafDef def = withoutTurning();
    def.gravity = {0.0, 0.0, 0.0};
    def.dragCoefficient = 0.0;
    LeafIntegrator leaves(def, wind, 3);
    ParticleSet p = oneLeaf(true, Quatf{}, {}, 0.05f);
    p.px[0] = 0.05f;
    for (int k = 0; k < 2000; ++k) {
        leaves.beginStep(p, 0.0);
        leaves.step(p, Step{0.0, 1e-3, false});
        p.px[0] = 0.05f, p.py[0] = 0.0f, p.pz[0] = 0.05f, p.vx[0] = p.vy[0] = p.vz[0] = 0.0f;
    }
    const WindSample u = wind.sampleAt({0.05, 0.0, 0.05}, 0.0);
    EXPECT_NEAR(p.wz[0], 0.5 * (u.jacobian(1, 0) - u.jacobian(0, 1)), 1e-3);
    EXPECT_GT(std::abs(p.wz[0]), 0.1f);

    // The broadside torque is a spring 16 k C_m |w|²/ℓ: reported to the step controller.
    LeafDef turning;
    const WindField stillAir;
    LeafIntegrator still(turning, stillAir, 3);
    ParticleSet q = oneLeaf(true, Quatf{});
    q.vz[0] = -2.0f;
    const StepLimits limits = still.beginStep(q, 0.0);
    EXPECT_NEAR(limits.stiffness, 16.0 * turning.dragPerMass() * turning.torque / turning.size * 4.0, 1e-2);
    EXPECT_NEAR(limits.speed, 2.0, 1e-6);
    EXPECT_LE(*still.schemeLimits().springStability, 2.0);
}

TEST(LeafKind, PresetKeysAreReadAndBadValuesNamed)
{
    const SceneDef scene =
        parseScene("[leaves]\nmass = 0.002\nsize = 0.1\nangular_damping = 3\nintegrator = \"rk4\"\n", "l.toml", "l");
    EXPECT_EQ(scene.simulation.leaves.mass, 0.002);
    EXPECT_EQ(scene.simulation.leaves.size, 0.1);
    EXPECT_EQ(scene.simulation.leaves.angularDamping, 3.0);
    EXPECT_EQ(scene.simulation.leaves.method.scheme, SecondOrderScheme::RK4);
    try {
        parseScene("[leaves]\nmass = -1\n", "l.toml", "l");
        FAIL() << "a negative mass was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("l.toml:2"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("mass"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parseScene("[leaves]\nmas = 0.001\n", "l.toml", "l"), InputError);
    EXPECT_THROW(parseScene("[leaves]\nedge_drag = 2\n", "l.toml", "l"), InputError);
}

}  // namespace
}  // namespace windfx

namespace windfx {
namespace {

TEST(LeafKind, LeavesFeelThePresetsSprings)
{
    // A stiff critically damped spring holds every leaf near its anchor against gravity: the sag
    // is g/K (the leaf's drag and lift are small next to K at these speeds).
    const SceneDef scene = parseScene(R"(
[scene]
frames = [1, 48]
[[emitter]]
name = "hung"
kind = "leaves"
shape = "point"
center = [0, 0, 2]
rate = 50
lifetime = 100
[[spring]]
anchor = [0, 0, 2]
stiffness = 400
damping = "critical"
)",
                                      "s.toml", "s");
    Simulation sim(scene.simulation);
    for (int f = 0; f < 48; ++f) sim.advanceFrame();
    const ParticleSet& p = sim.particles(ParticleKind::Leaves);
    ASSERT_GT(p.size(), 50u);
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.age[i] < 1.0f) continue;  // settled: a few damping times old
        EXPECT_NEAR(p.pz[i], 2.0 - 9.81 / 400.0, 0.01) << i;
        EXPECT_NEAR(p.px[i], 0.0, 0.01) << i;
    }
}

}  // namespace
}  // namespace windfx
