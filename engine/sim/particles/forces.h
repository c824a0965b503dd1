#pragma once
// The forces a second-order kind adds to its own acceleration, kind-agnostic: attractors (the
// notes' orbits) and springs to anchors, each either to a fixed point or to the particle's pair
// partner. All are per unit mass, so they are accelerations. The kind writes its own terms
// (gravity, drag) into a and its Jacobians, then calls Forces::accumulate(), which ADDS to them.
//
//   attractor  a = −μ d / (|d|² + ε²)^{3/2},  d = x − x₀   (Plummer-softened inverse square)
//              ∂a/∂x = −μ/s³ (I − 3 d dᵀ/s²),  s² = |d|² + ε²
//   spring     a = −K (|d| − L) d̂ − D ((v − v₀)·d̂) d̂      (damping along the spring only: the
//              notes' "simple damping damps rotation too")
//              ∂a/∂x = −K [I − (L/|d|)(I − d̂d̂ᵀ)] − D [d̂ (P w)ᵀ + (w·d̂) P],  P = (I − d̂d̂ᵀ)/|d|, w = v − v₀
//              ∂a/∂v = −D d̂d̂ᵀ
//
// At d = 0 a spring has no direction: it pulls with nothing (a = 0 for L = 0 is also the limit),
// ∂a/∂x = −K I, ∂a/∂v = 0.
//
// Partners ("partner" as the centre or anchor): the particles of the listed emitters pair up by
// birth order, the emitter's birth 2k with 2k + 1 (ids are (emitter, birth index), births.h), and
// each pair's forces are equal and opposite (the notes: "make sure to add the opposite and equal
// force to the other particle"), for pairs of equal mass. A particle whose partner is dead or not
// yet born feels nothing from that force. The partner's x and v are read from a snapshot taken
// before a pass moves any particle (ForceSnapshot), so there is no race and no dependence on the
// chunking: where a scheme evaluates a at the step's start (symplectic Euler, the staggered
// kicks) both particles see each other's start-of-step state and the pair's momentum is conserved
// to rounding. Other schemes hold the partner at its start-of-step state through the step's
// stages and solves, a first-order splitting of the pair's coupling.
//
// Preset table [[attractor]]
// | key       | type          | unit  | default          | range        | meaning                           |
// |-----------|---------------|-------|------------------|--------------|-----------------------------------|
// | center    | vec3 or "partner" | m | required         | each in [−1e6, 1e6] | x₀, or the particle's partner |
// | strength  | number        | m³/s² | required         | [−1e12, 1e12]| μ = G·M; negative repels          |
// | softening | number        | m     | 0.1              | (0, 1e6]     | ε, Plummer softening              |
// | emitters  | [string, …]   | —     | every dust and leaves emitter | names of second-order emitters | who feels it; required with "partner" |
//
// Preset table [[spring]]
// | key         | type          | unit | default          | range        | meaning                          |
// |-------------|---------------|------|------------------|--------------|----------------------------------|
// | anchor      | vec3 or "partner" | m | required        | each in [−1e6, 1e6] | x₀, or the particle's partner |
// | stiffness   | number        | 1/s² | required         | [0, 1e8]     | K per unit mass                  |
// | rest_length | number        | m    | 0                | [0, 1e6]     | L                                |
// | damping     | number or "critical" | 1/s | 0          | [0, 1e6]     | D along the spring; "critical" = 2√K |
// | emitters    | [string, …]   | —    | every dust and leaves emitter | names of second-order emitters | who feels it; required with "partner" |
//
//   [[spring]]
//   anchor = [0.0, 0.0, 2.0]
//   stiffness = 40.0
//   rest_length = 0.5
//   damping = "critical"
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.h"
#include "emitters/births.h"
#include "engine/sim/schemes/acceleration_model.h"

namespace windfx {

class ParticleSet;

struct AttractorDef {
    bool partner = false;                 // center = "partner"
    Vec3d center{0.0, 0.0, 0.0};          // m, x₀ when not a partner
    double strength = 0.0;                // μ = G·M, m³/s²; negative repels
    double softening = 0.1;               // ε, m
    std::vector<std::uint16_t> emitters;  // scene emitter indices whose particles feel it
};

struct SpringDef {
    bool partner = false;                 // anchor = "partner"
    Vec3d anchor{0.0, 0.0, 0.0};          // m, x₀ when not a partner (at rest)
    double stiffness = 0.0;               // K, 1/s²
    double restLength = 0.0;              // L, m
    double damping = 0.0;                 // D, 1/s, along the spring
    std::vector<std::uint16_t> emitters;  // scene emitter indices whose particles feel it
};

struct ForcesDef {
    std::vector<AttractorDef> attractors;
    std::vector<SpringDef> springs;

    bool empty() const { return attractors.empty() && springs.empty(); }
    bool usesPartners() const;
    std::string describe() const;
};

/// The spring damping that is critical per unit mass, D = 2√K (the notes' 2√(mK) with m = 1).
double criticalDamping(double stiffness);

/// What the forces read besides x and v, per particle of the population (indexed by population
/// index, `first + i` in a batch).
struct ForceInputs {
    // The id column, which names each particle's emitter; null: every force acts on every particle.
    const std::int64_t* id = nullptr;
    const std::int64_t* partner = nullptr;     // population index of the partner, −1 for none
    Vec3Span<const float> partnerX, partnerV;  // the snapshot the partner's state is read from
};

/// The partner map and the start-of-pass snapshot, owned by a kind and refreshed (capture())
/// before each parallel pass over its particles.
class ForceSnapshot {
public:
    /// Pairs the particles (serially, in population order: deterministic) and copies x and v.
    /// `partners` false only records the id column.
    void capture(const ParticleSet& particles, bool partners);
    const ForceInputs& inputs() const { return mInputs; }

private:
    std::vector<std::int64_t> mPartner, mPairKey, mPairFirst;  // the pairing and its hash table (id >> 1, index)
    std::vector<float> mState[6];
    ForceInputs mInputs;
};

class Forces {
public:
    Forces() = default;
    explicit Forces(ForcesDef def);

    bool empty() const { return mDef.empty(); }
    bool usesPartners() const { return mDef.usesPartners(); }
    const ForcesDef& def() const { return mDef; }

    /// a[i] += Σ forces at particle first + i; the Jacobians (when non-null) likewise.
    /// Instantiated for float and double.
    template <class T>
    void accumulate(std::size_t first, Vec3Span<const T> x, Vec3Span<const T> v, Vec3Span<T> a,
                    AccelerationJacobians<T> jacobians, const ForceInputs& in) const;

    /// The forces' rates over a population at x: stiffness the largest |∂a/∂x| eigenvalue bound
    /// (2|μ|/s³ for attractors, K for springs), damping the largest spring D. A partner force acts
    /// on the pair's separation with twice the rate, so partner terms count double.
    StepLimits limits(Vec3Span<const float> x, const ForceInputs& in) const;

private:
    bool acts(const std::vector<std::uint8_t>& mask, const ForceInputs& in, std::size_t p) const
    {
        if (!in.id) return true;
        const std::uint32_t e = emitterOfId(in.id[p]);
        return e < mask.size() && mask[e];
    }

    ForcesDef mDef;
    std::vector<std::vector<std::uint8_t>> mAttractorMask, mSpringMask;  // by emitter index
};

}  // namespace windfx
