#pragma once
// The explicitly vectorised kernels of the wind's hot path, compiled once per instruction set
// (simd_kernels_impl.h, built by simd_kernels_v4.cpp for AVX-512, _v3.cpp for AVX2 + FMA and
// _portable.cpp for the compiler's baseline) and chosen once at start-up, so one binary runs
// everywhere and uses what the CPU has. They evaluate the same functions as the scalar
// reference code (gradient_noise.h, line_vortex.h, obstacle_gauge.h, obstacles.h) in float, a register of points at a time,
// each lane on its own:
// a point's result never depends on its neighbours, the block size or the thread count.
// Paths differ from each other and from the reference only by float rounding (FMA contraction,
// summation order); simd_kernels_test.cpp states and checks the tolerance.
//
// WINDFX_SIMD=avx512|avx2|portable in the environment picks a path (for tests and benchmarks);
// a path the CPU lacks is refused.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace windfx {

/// One octave of one curl-noise pattern, with every per-call constant folded in: the noise is
/// evaluated at q = frequency ⊙ (x − offset), ψ_c += psiScale n_c(q), ∂_j ψ_c += gradScale_j ∂_j n_c(q).
struct NoiseOctaveKernel {
    float frequency[3];  // per axis: octave frequency / scale
    float psiScale;      // amplitude · weight / frequency
    float gradScale[3];  // amplitude · weight / scale
    std::uint32_t seed;
};

/// A line vortex (line_vortex.h) with its constants in float: ψ = a Φ(ρ²) g(s),
/// Φ = −k ln(r_c² + ρ²), g = exp(−s² / L²).
struct LineVortexKernel {
    float center[3];
    float axis[3];      // unit
    float k;            // Γ / (4π), m²/s
    float coreRadius2;  // r_c², m²
    float invLength2;   // 1 / L², 1/m²; 0 = no axial fade
};

/// One gauge expansion of obstacle_gauge.h in float: the blend weight w(|y|²), y = x − centre,
/// and the polynomial P's coefficients (K, S, T in hessianIndex / thirdIndex order).
struct GaugeKernel {
    float centre[3];
    float inner2;   // inner², m²: w = 1 within
    float invSpan;  // 1 / (outer² − inner²), 1/m²: w = 0 beyond outer
    float value[3];
    float strain[6];
    float third[10];
};

/// An analytic obstacle's ramp A = ramp(d / d0) (obstacles.h).
struct ObstacleKernel {
    enum class Shape : std::uint32_t { Sphere, Box, Ground };
    Shape shape;
    float center[3];     // sphere or box centre; the ground: (0, 0, height)
    float size[3];       // the sphere's radius in size[0]; the box's half extents
    float invInfluence;  // 1 / d0, 1/m
};

/// What the obstacles do to a block's free potential jet, in order: subtract the gauge
/// (obstacle_gauge.h), then multiply by A = Π ramps of the analytic obstacles times, when
/// `extraFactor` is non-null, a factor computed elsewhere (the level sets' ramps: value and
/// three derivatives per point).
struct ObstacleStage {
    const GaugeKernel* gauge;
    std::size_t gaugeCount;
    const ObstacleKernel* obstacles;
    std::size_t obstacleCount;
    const float* extraFactor[4];  // value, ∂x, ∂y, ∂z; all null for none
};

/// The last stage of a block's first-order wind: the unbounded uniform flows, summed into one
/// ψ = H × (x − o) + c (H = ½ Σ w_k U_k, c = Σ ½ w_k U_k × (o − o_k)), then the obstacles.
struct FirstFinish {
    float halfWind[3];  // H, m/s
    float origin[3];    // o, m
    float offset[3];    // c, m²/s
    ObstacleStage obstacles;
};

/// The most points one kernel call takes: potential_jet.h's block size. 128 measured 8 % faster
/// than 64 (the per-block set-up and the kernels' loop entries halved) and 256 no faster.
inline constexpr std::size_t kKernelBlock = 128;

/// A block of points (count ≤ kKernelBlock) and the potential jet it adds into
/// (JetOrder::First: ψ and ∇ψ; grad[l][j] = ∂ψ_l/∂x_j), as in potential_jet.h.
struct FirstJetBlockRef {
    const float* x;
    const float* y;
    const float* z;
    std::size_t count;
    float* psi[3];
    float* grad[3][3];
};

/// The columns and bounds deathMarks reads: positions, velocities, age and life (s), the
/// collision kills (non-zero: killed), and the domain box, which only kills when `bounded`.
struct DeathMarkInput {
    const float* p[3];
    const float* v[3];
    const float* age;
    const float* life;
    const std::uint8_t* killed;
    float lo[3], hi[3];
    bool bounded;
};

struct SimdKernels {
    std::string_view name;  // "avx512", "avx2" or "portable"
    /// Adds the octaves' ψ and ∇ψ at every point of the block; all octaves share `offset`.
    void (*curlNoiseFirst)(const NoiseOctaveKernel* octaves, int octaveCount, const float offset[3],
                           const FirstJetBlockRef& block);
    /// Adds the vortex's ψ and ∇ψ at every point of the block.
    void (*lineVortexFirst)(const LineVortexKernel& vortex, const FirstJetBlockRef& block);
    /// Adds the uniform flows to the block's free ψ and ∇ψ, applies the gauge and the obstacles,
    /// and writes the wind u = ∇×ψ of every point to u[0..2] (the jet's arrays are read only).
    void (*finishFirst)(const FirstFinish& finish, const FirstJetBlockRef& block, float* const u[3]);
    /// v += scale · (n₀, n₁, n₂) for every point: three normals by Box–Muller from the point's
    /// four 32-bit random words bits[0..3][i] (their top 23 bits each, as uniforms (2k + 1)/2²⁴;
    /// the normals' tails are cut at 5.8 σ, where the smallest of those puts them).
    void (*gaussianKicks)(const std::uint32_t* const bits[4], std::size_t count, float scale, float* vx, float* vy,
                          float* vz);
    /// gaussianKicks with each point's words drawn by counter_rng.h: the first two draws of
    /// CounterRng(seed, stream, ids[i]), low half first, given keyPrefix =
    /// mix64(mix64(seed + 0x9e3779b97f4a7c15) ^ stream); the same kicks, without the words in memory.
    void (*counterGaussianKicks)(std::uint64_t keyPrefix, const std::int64_t* ids, std::size_t count, float scale,
                                 float* vx, float* vy, float* vz);
    /// near[i] = 0 where point i is surely more than `margin` outside every obstacle, else 1: a
    /// cheap test (no square roots) that lets collision handling skip most particles.
    void (*nearObstacles)(const ObstacleKernel* obstacles, std::size_t obstacleCount, float margin, const float* x,
                          const float* y, const float* z, std::size_t count, std::uint8_t* near);
    /// For the particles i of [begin, end): dead[i] = why particle i dies: 0 it lives, 1 age ≥ life,
    /// 2 outside the box (bounded only), 3 a non-finite position or velocity, 4 killed; the largest
    /// that applies. counts[c] += the number marked c, for c = 1 … 4 (counts[0] is left alone).
    void (*deathMarks)(const DeathMarkInput& in, std::size_t begin, std::size_t end, std::uint8_t* dead,
                       std::uint64_t counts[5]);
    /// The closed form of implicit_solve.h for every point i: with J = I − cv[i] M (M_rk = m[3r+k][i],
    /// ∂a/∂v), a ← a − J⁻¹(a − f). Returns how many points' results are not finite.
    std::size_t (*linearImplicitSolve)(const float* const m[9], const float* cv, const float* const f[3],
                                       float* const a[3], std::size_t count);
};

/// The best path this CPU runs (or the one WINDFX_SIMD names), chosen on the first call.
const SimdKernels& simdKernels();

/// Every path this CPU can run, best first: for tests that compare them.
std::size_t availableSimdKernels(const SimdKernels* out[3]);

namespace simd_v4 {
extern const SimdKernels kKernels;
}
namespace simd_v3 {
extern const SimdKernels kKernels;
}
namespace simd_portable {
extern const SimdKernels kKernels;
}

}  // namespace windfx
