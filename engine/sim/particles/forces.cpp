#include "engine/sim/particles/forces.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>

#include "core/parallel.h"
#include "emitters/counter_rng.h"
#include "engine/sim/particles/particle_set.h"

namespace windfx {

namespace {

// The force's other end at particle p: a fixed point at rest, or the partner's snapshot. False
// when the partner is dead or not yet born: the force then does nothing.
template <class T>
bool otherEnd(bool partner, const Vec3d& fixed, const ForceInputs& in, std::size_t p, T c[3], T v0[3])
{
    if (!partner) {
        c[0] = T(fixed.x), c[1] = T(fixed.y), c[2] = T(fixed.z);
        v0[0] = v0[1] = v0[2] = T(0);
        return true;
    }
    if (!in.partner || in.partner[p] < 0) return false;
    const auto j = static_cast<std::size_t>(in.partner[p]);
    c[0] = T(in.partnerX.x[j]), c[1] = T(in.partnerX.y[j]), c[2] = T(in.partnerX.z[j]);
    v0[0] = T(in.partnerV.x[j]), v0[1] = T(in.partnerV.y[j]), v0[2] = T(in.partnerV.z[j]);
    return true;
}

std::vector<std::uint8_t> emitterMask(const std::vector<std::uint16_t>& emitters)
{
    std::vector<std::uint8_t> mask;
    for (std::uint16_t e : emitters) {
        if (e >= mask.size()) mask.resize(std::size_t(e) + 1, 0);
        mask[e] = 1;
    }
    return mask;
}

}  // namespace

bool ForcesDef::usesPartners() const
{
    return std::any_of(attractors.begin(), attractors.end(), [](const AttractorDef& a) { return a.partner; }) ||
           std::any_of(springs.begin(), springs.end(), [](const SpringDef& s) { return s.partner; });
}

std::string ForcesDef::describe() const
{
    std::ostringstream os;
    auto end = [&os](bool partner, const Vec3d& p) {
        if (partner) {
            os << "partner";
        } else {
            os << "[" << p.x << ", " << p.y << ", " << p.z << "]";
        }
    };
    for (const AttractorDef& a : attractors) {
        os << "attractor at ";
        end(a.partner, a.center);
        os << " mu=" << a.strength << " m^3/s^2 eps=" << a.softening << " m, " << a.emitters.size() << " emitters\n";
    }
    for (const SpringDef& s : springs) {
        os << "spring to ";
        end(s.partner, s.anchor);
        os << " K=" << s.stiffness << " 1/s^2 L=" << s.restLength << " m D=" << s.damping << " 1/s, "
           << s.emitters.size() << " emitters\n";
    }
    return os.str();
}

double criticalDamping(double stiffness) { return 2.0 * std::sqrt(std::max(stiffness, 0.0)); }

void ForceSnapshot::capture(const ParticleSet& p, bool partners)
{
    mInputs = ForceInputs{};
    mInputs.id = p.id.data();
    if (!partners) return;
    // Births 2k and 2k + 1 of an emitter share id >> 1 (ids are (emitter, birth index)), so a
    // hash table keyed by it meets each pair's second member at its first. A key has at most two
    // members, so the pairing depends on neither the particles' order nor the threads.
    const std::size_t n = p.size();
    mPartner.assign(n, -1);
    const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * n));
    mPairKey.assign(capacity, -1);
    mPairFirst.resize(capacity);
    for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t key = p.id[i] >> 1;
        std::size_t slot = mix64(static_cast<std::uint64_t>(key)) & (capacity - 1);
        while (mPairKey[slot] != -1 && mPairKey[slot] != key) slot = (slot + 1) & (capacity - 1);
        if (mPairKey[slot] == -1) {
            mPairKey[slot] = key, mPairFirst[slot] = static_cast<std::int64_t>(i);
        } else {
            const std::int64_t j = mPairFirst[slot];
            mPartner[i] = j, mPartner[static_cast<std::size_t>(j)] = static_cast<std::int64_t>(i);
        }
    }
    const Column<float>* columns[6] = {&p.px, &p.py, &p.pz, &p.vx, &p.vy, &p.vz};
    for (int k = 0; k < 6; ++k) mState[k].assign(columns[k]->begin(), columns[k]->end());
    mInputs.partner = mPartner.data();
    mInputs.partnerX = {mState[0].data(), mState[1].data(), mState[2].data(), n};
    mInputs.partnerV = {mState[3].data(), mState[4].data(), mState[5].data(), n};
}

Forces::Forces(ForcesDef def) : mDef(std::move(def))
{
    for (const AttractorDef& a : mDef.attractors) mAttractorMask.push_back(emitterMask(a.emitters));
    for (const SpringDef& s : mDef.springs) mSpringMask.push_back(emitterMask(s.emitters));
}

template <class T>
void Forces::accumulate(std::size_t first, Vec3Span<const T> x, Vec3Span<const T> v, Vec3Span<T> a,
                        AccelerationJacobians<T> jacobians, const ForceInputs& in) const
{
    const std::size_t n = x.size;
    T* const* jx = jacobians.position;
    T* const* jv = jacobians.velocity;
    for (std::size_t f = 0; f < mDef.attractors.size(); ++f) {
        const AttractorDef& def = mDef.attractors[f];
        const T mu = T(def.strength), eps2 = T(def.softening * def.softening);
        for (std::size_t i = 0; i < n; ++i) {
            T c[3], v0[3];
            if (!acts(mAttractorMask[f], in, first + i) || !otherEnd(def.partner, def.center, in, first + i, c, v0))
                continue;
            const T d[3] = {x.x[i] - c[0], x.y[i] - c[1], x.z[i] - c[2]};
            // s² = |d|² + ε²; a = −μ d / s³, ∂a/∂x = −(μ/s³)(I − 3 d dᵀ / s²).
            const T s2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + eps2;
            const T k = mu / (s2 * std::sqrt(s2));
            a.x[i] -= k * d[0], a.y[i] -= k * d[1], a.z[i] -= k * d[2];
            if (jx) {
                for (int r = 0; r < 3; ++r)
                    for (int q = 0; q < 3; ++q) jx[3 * r + q][i] -= k * (T(r == q) - T(3) * d[r] * d[q] / s2);
            }
        }
    }
    for (std::size_t f = 0; f < mDef.springs.size(); ++f) {
        const SpringDef& def = mDef.springs[f];
        const T K = T(def.stiffness), L = T(def.restLength), D = T(def.damping);
        for (std::size_t i = 0; i < n; ++i) {
            T c[3], v0[3];
            if (!acts(mSpringMask[f], in, first + i) || !otherEnd(def.partner, def.anchor, in, first + i, c, v0))
                continue;
            const T d[3] = {x.x[i] - c[0], x.y[i] - c[1], x.z[i] - c[2]};
            const T r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (!(r > T(0))) {
                // No direction: no pull (the limit for L = 0), and the Hooke Jacobian.
                if (jx) {
                    for (int q = 0; q < 9; q += 4) jx[q][i] -= K;
                }
                continue;
            }
            const T nrm[3] = {d[0] / r, d[1] / r, d[2] / r};
            // Stretch: a = −K (|d| − L) d̂ (= −K d for L = 0).
            const T pull = K * (r - L);
            a.x[i] -= pull * nrm[0], a.y[i] -= pull * nrm[1], a.z[i] -= pull * nrm[2];
            // Damping along the spring: a = −D (w·d̂) d̂, w = v − v₀.
            const T w[3] = {v.x[i] - v0[0], v.y[i] - v0[1], v.z[i] - v0[2]};
            const T wn = w[0] * nrm[0] + w[1] * nrm[1] + w[2] * nrm[2];
            if (D != T(0)) a.x[i] -= D * wn * nrm[0], a.y[i] -= D * wn * nrm[1], a.z[i] -= D * wn * nrm[2];
            if (jx) {
                // ∂d̂/∂x = P = (I − d̂d̂ᵀ)/|d|: stretch −K[I − L P], damping −D[d̂ (P w)ᵀ + (w·d̂) P].
                const T Pw[3] = {(w[0] - wn * nrm[0]) / r, (w[1] - wn * nrm[1]) / r, (w[2] - wn * nrm[2]) / r};
                for (int row = 0; row < 3; ++row) {
                    for (int q = 0; q < 3; ++q) {
                        const T P = (T(row == q) - nrm[row] * nrm[q]) / r;
                        jx[3 * row + q][i] -= K * (T(row == q) - L * P) + D * (nrm[row] * Pw[q] + wn * P);
                    }
                }
            }
            if (jv && D != T(0)) {
                for (int row = 0; row < 3; ++row)
                    for (int q = 0; q < 3; ++q) jv[3 * row + q][i] -= D * nrm[row] * nrm[q];
            }
        }
    }
}

template void Forces::accumulate<float>(std::size_t, Vec3Span<const float>, Vec3Span<const float>, Vec3Span<float>,
                                        AccelerationJacobians<float>, const ForceInputs&) const;
template void Forces::accumulate<double>(std::size_t, Vec3Span<const double>, Vec3Span<const double>, Vec3Span<double>,
                                         AccelerationJacobians<double>, const ForceInputs&) const;

StepLimits Forces::limits(Vec3Span<const float> x, const ForceInputs& in) const
{
    if (empty() || x.size == 0) return {};
    constexpr std::size_t chunk = 4096;
    std::vector<StepLimits> parts((x.size + chunk - 1) / chunk);
    forEachChunk(x.size, chunk, [&](std::size_t begin, std::size_t end) {
        StepLimits l;
        for (std::size_t p = begin; p < end; ++p) {
            // Per particle, the rates of every force on it add; the batch takes the largest.
            double stiffness = 0.0, damping = 0.0;
            for (std::size_t f = 0; f < mDef.attractors.size(); ++f) {
                const AttractorDef& def = mDef.attractors[f];
                double c[3], v0[3];
                if (!acts(mAttractorMask[f], in, p) || !otherEnd(def.partner, def.center, in, p, c, v0)) continue;
                const double dx = x.x[p] - c[0], dy = x.y[p] - c[1], dz = x.z[p] - c[2];
                const double s2 = dx * dx + dy * dy + dz * dz + def.softening * def.softening;
                // The eigenvalues of ∂a/∂x are −μ/s³ (twice) and μ(2|d|² − ε²)/s⁵: at most 2|μ|/s³.
                stiffness += (def.partner ? 2.0 : 1.0) * 2.0 * std::abs(def.strength) / (s2 * std::sqrt(s2));
            }
            for (std::size_t f = 0; f < mDef.springs.size(); ++f) {
                const SpringDef& def = mDef.springs[f];
                double c[3], v0[3];
                if (!acts(mSpringMask[f], in, p) || !otherEnd(def.partner, def.anchor, in, p, c, v0)) continue;
                const double pair = def.partner ? 2.0 : 1.0;
                stiffness += pair * def.stiffness, damping += pair * def.damping;
            }
            l.stiffness = std::max(l.stiffness, stiffness), l.damping = std::max(l.damping, damping);
        }
        parts[begin / chunk] = l;
    });
    StepLimits all;
    for (const StepLimits& l : parts) all.include(l);
    return all;
}

}  // namespace windfx
