#include "engine/sim/kinds/leaf_kind.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <utility>

#include "core/parallel.h"
#include "emitters/counter_rng.h"
#include "engine/sim/particles/orientation.h"
#include "engine/sim/schemes/second_order_step.h"

namespace windfx {

namespace {

// Below this relative air speed (m/s) a leaf feels no aerodynamic force: the direction ŵ is
// undefined and every term vanishes as |w| → 0 anyway.
constexpr float kStillAir = 1e-6f;

Quatf orientationOf(const ParticleSet& p, std::size_t i) { return {p.qw[i], p.qx[i], p.qy[i], p.qz[i]}; }

// The 3×3 matrix [a]× with [a]× b = a × b, added with a scale into M (row-major, M[3r + c]).
void addCrossMatrix(float* m, Vec3f a, float scale)
{
    m[1] -= scale * a.z, m[2] += scale * a.y;
    m[3] += scale * a.z, m[5] -= scale * a.x;
    m[6] -= scale * a.y, m[7] += scale * a.x;
}

}  // namespace

double LeafDef::dragPerMass() const
{
    const double area = 0.25 * std::numbers::pi * size * size;
    return airDensity * area / (2.0 * mass);
}

double LeafDef::broadsideTerminalSpeed() const
{
    return std::sqrt(length(gravity) / (dragPerMass() * dragCoefficient));
}

double LeafDef::edgeOnTerminalSpeed() const
{
    return std::sqrt(length(gravity) / (dragPerMass() * dragCoefficient * edgeDrag));
}

LeafAcceleration::LeafAcceleration(const WindField& wind, const LeafDef& def, ForcesDef forces)
    : mWind(wind),
      mDrag(float(def.dragPerMass() * def.dragCoefficient)),
      mEdge(float(def.edgeDrag)),
      mLift(float(def.dragPerMass() * def.liftCoefficient)),
      mRotationalLift(float(def.dragPerMass() * def.rotationalLift * def.size)),
      mGravity{float(def.gravity.x), float(def.gravity.y), float(def.gravity.z)},
      mForces(std::move(forces))
{
}

void LeafAcceleration::accelerate(double t, std::size_t first, Vec3Span<const float> x, Vec3Span<const float> v,
                                  Vec3Span<float> a, AccelerationJacobians<float> jacobians) const
{
    const std::size_t n = x.size;
    const bool wantJacobians = jacobians.position || jacobians.velocity;
    // The wind into a first (and ∂u/∂x into the position Jacobian), then the forces in place.
    mWind.sample<float>(t, x, a, jacobians.position);
    const ParticleSet& p = *mParticles;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3f w{a.x[i] - v.x[i], a.y[i] - v.y[i], a.z[i] - v.z[i]};
        const Vec3f normal = bodyNormal(orientationOf(p, first + i));
        const Vec3f omega{p.wx[first + i], p.wy[first + i], p.wz[first + i]};
        const Vec3f tumble = omega - dot(omega, normal) * normal;
        const float s = length(w);
        // M = ∂a/∂w, row-major; ∂a/∂v = −M and ∂a/∂x = M ∂u/∂x.
        float m[9] = {};
        Vec3f force = mGravity - mRotationalLift * cross(tumble, w);
        addCrossMatrix(m, tumble, -mRotationalLift);
        if (s > kStillAir) {
            const Vec3f wHat = (1.0f / s) * w;
            const float c = dot(normal, wHat), pn = s * c;  // w·n
            const float facing = std::max(std::abs(c), mEdge);
            force = force + (mDrag * facing * s) * w + mLift * (s * pn) * normal - (mLift * pn * pn / s) * w;
            if (wantJacobians) {
                const float sign = c < 0.0f ? -1.0f : 1.0f;
                const bool clamped = std::abs(c) <= mEdge;
                const Vec3f along = normal - c * wHat;  // s ∂c/∂w
                for (int r = 0; r < 3; ++r) {
                    for (int k = 0; k < 3; ++k) {
                        // drag: ∂(f s w)/∂w = f (s I + w ŵᵀ) + w (s ∂f/∂w)ᵀ
                        float d = facing * ((r == k ? s : 0.0f) + w[r] * wHat[k]);
                        if (!clamped) d += sign * w[r] * along[k];
                        // lift: ∂(s p n − p² w / s)/∂w
                        const float l = pn * normal[r] * wHat[k] + s * normal[r] * normal[k] -
                                        (r == k ? pn * pn / s : 0.0f) -
                                        w[r] * (2.0f * pn * normal[k] - pn * pn * wHat[k] / s) / s;
                        m[3 * r + k] += mDrag * d + mLift * l;
                    }
                }
            }
        }
        a.x[i] = force.x, a.y[i] = force.y, a.z[i] = force.z;
        if (jacobians.velocity) {
            for (int k = 0; k < 9; ++k) jacobians.velocity[k][i] = -m[k];
        }
        if (jacobians.position) {
            float g[9];
            for (int k = 0; k < 9; ++k) g[k] = jacobians.position[k][i];
            for (int r = 0; r < 3; ++r) {
                for (int k = 0; k < 3; ++k) {
                    jacobians.position[3 * r + k][i] =
                        m[3 * r] * g[k] + m[3 * r + 1] * g[3 + k] + m[3 * r + 2] * g[6 + k];
                }
            }
        }
    }
    if (!mForces.empty()) mForces.accumulate<float>(first, x, v, a, jacobians, mForceInputs);
}

LeafIntegrator::LeafIntegrator(const LeafDef& def, const WindField& wind, std::uint64_t seed, ForcesDef forces)
    : SecondOrderKind(def.method, def.newton, LeafAcceleration(wind, def, std::move(forces))),
      mDef(def),
      mWind(wind),
      mLimits(measureLimits(def.method)),
      mSeed(seed),
      mPitchStiffness(float(16.0 * def.dragPerMass() * def.torque / def.size))
{
    // The rotation is a symplectic Euler step: stable while Δt√K < 2, whatever the translation's
    // scheme allows.
    mLimits.springStability = std::min(mLimits.springStability.value_or(2.0), 2.0);
}

void LeafIntegrator::turn(ParticleSet& p, std::size_t offset, std::size_t n, double time, float duration,
                          const float* durations) const
{
    ChunkVec3<float> u;
    ChunkJacobian<float> grad;
    mWind.sample<float>(time, p.positions().subspan(offset, n), u.span(n), grad.columns);
    const float damping = float(mDef.angularDamping);
    for (std::size_t j = 0; j < n; ++j) {
        const std::size_t i = offset + j;
        const float h = durations ? durations[j] : duration;
        const Quatf q = orientationOf(p, i);
        const Vec3f normal = bodyNormal(q);
        const Vec3f w{u.x[j] - p.vx[i], u.y[j] - p.vy[i], u.z[j] - p.vz[i]};
        Vec3f torque{};
        if (const float s = length(w); s > kStillAir) {
            const Vec3f wHat = (1.0f / s) * w;
            torque = (mPitchStiffness * s * s * dot(normal, wHat)) * cross(normal, wHat);
        }
        // ½ ∇×u from the wind's Jacobian, g[3i + k] = ∂u_i/∂x_k.
        const Vec3f airSpin{0.5f * (grad.values[7][j] - grad.values[5][j]),
                            0.5f * (grad.values[2][j] - grad.values[6][j]),
                            0.5f * (grad.values[3][j] - grad.values[1][j])};
        const Vec3f omega{p.wx[i], p.wy[i], p.wz[i]};
        const Vec3f next = (1.0f / (1.0f + h * damping)) * (omega + h * (torque + damping * airSpin));
        const Quatf turnedQ = turned(q, next, h);
        p.wx[i] = next.x, p.wy[i] = next.y, p.wz[i] = next.z;
        p.qw[i] = turnedQ.w, p.qx[i] = turnedQ.x, p.qy[i] = turnedQ.y, p.qz[i] = turnedQ.z;
    }
}

StepLimits LeafIntegrator::beginStep(ParticleSet& p, double t)
{
    StepLimits limits;
    const std::size_t n = p.size();
    std::mutex limitsMutex;
    forEachChunk(n, kMotionChunk, [&](std::size_t begin, std::size_t end) {
        const std::size_t count = end - begin;
        ChunkVec3<float> u;
        mWind.sample<float>(t, p.positions().subspan(begin, count), u.span(count));
        StepLimits local;
        for (std::size_t j = 0; j < count; ++j) {
            const std::size_t i = begin + j;
            const Vec3f v{p.vx[i], p.vy[i], p.vz[i]};
            const Vec3f w = Vec3f{u.x[j], u.y[j], u.z[j]} - v;
            const Vec3f omega{p.wx[i], p.wy[i], p.wz[i]};
            const double s = length(w);
            // |∂a/∂v| ≤ 2|w|(k C_D + k C_L) + k C_R ℓ |ω|: the fastest the velocity relaxes.
            const double rate = 2.0 * s * (mDef.dragCoefficient + mDef.liftCoefficient) * mDef.dragPerMass() +
                                mDef.dragPerMass() * mDef.rotationalLift * mDef.size * length(omega);
            local.include({rate, double(mPitchStiffness) * s * s, double(length(v))});
        }
        // max is order-independent: the limits do not depend on how chunks were scheduled.
        std::lock_guard lock(limitsMutex);
        limits.include(local);
    });
    if (!mAcceleration.forces().empty()) {
        prepareForces(p);
        limits.addForce(mAcceleration.forces().limits(p.positions(), mSnapshot.inputs()));
    }
    return limits;
}

void LeafIntegrator::step(ParticleSet& particles, const Step& step)
{
    // Each chunk turns first, then moves (see leaf_kind.h).
    stepAll(particles, step, [&](const MotionChunk<float>& chunk, float duration) {
        turn(particles, chunk.first, chunk.size(), step.t0, duration, nullptr);
    });
}

void LeafIntegrator::stepNewborns(ParticleSet& p, std::size_t first, const float* durations, double time)
{
    for (std::size_t i = first; i < p.size(); ++i) {
        if (p.tracksDrift()) p.drift[i] = 0.0f;  // in step at birth
        CounterRng rng(mSeed, 0x1EAF, static_cast<std::uint64_t>(p.id[i]));
        const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
        const Quatf q = uniformOrientation(u1, u2, u3);
        const double cosTheta = rng.uniform(-1.0, 1.0), phi = 2.0 * std::numbers::pi * rng.uniform();
        const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
        p.qw[i] = q.w, p.qx[i] = q.x, p.qy[i] = q.y, p.qz[i] = q.z;
        p.wx[i] = float(mDef.spin * sinTheta * std::cos(phi));
        p.wy[i] = float(mDef.spin * sinTheta * std::sin(phi));
        p.wz[i] = float(mDef.spin * cosTheta);
    }
    stepNewbornsFrom(p, first, durations, time, [&](const MotionChunk<float>& chunk, const float* chunkDurations) {
        turn(p, chunk.first, chunk.size(), time, 0.0f, chunkDurations);
    });
}

}  // namespace windfx
