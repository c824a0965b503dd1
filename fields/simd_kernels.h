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
// The level is chosen once for the process by core/simd_dispatch.h (WINDFX_SIMD=avx512|avx2|portable
// picks one for tests and benchmarks). The simulation's own kernels live in its rooms:
// engine/sim/schemes/implicit_kernels.h, engine/sim/kinds/brownian_kernels.h, engine/sim/reap_kernels.h.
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
/// Φ = −k ln(r_c² + ρ²), g = exp(−s² / L²) τ(s), τ the ground's cut (axisymmetric_potential.h).
struct LineVortexKernel {
    float center[3];
    float axis[3];      // unit
    float k;            // Γ / (4π), m²/s
    float coreRadius2;  // r_c², m²
    float invLength2;   // 1 / L², 1/m²; 0 = no axial fade
    std::uint32_t cut;  // 1: multiply by τ(s) = smootherstep((cutOffset + cutSlope s + 1) / 2)
    float cutOffset;
    float cutSlope;  // 1/m
    // The ground image, the same vortex mirrored in the ground and turning the other way, in
    // the same pass. Horizontal: about the axis through (center.x, center.y, imageCentreZ), with
    // the same s and fade, F = g (Φ(ρ²) − Φ(ρ'²)). Vertical: about the same line with s' = −s −
    // imageShift, F = Φ(ρ²) (g(s) + g(s')).
    enum class Image : std::uint32_t { None, Horizontal, Vertical };
    Image image;
    float imageCentreZ;  // Horizontal
    float imageShift;    // Vertical: 2 (center.z − ground) axis.z, m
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

/// An analytic obstacle's ramp A = ramp(d / d0) (obstacles.h): 0 inside, 1 beyond d0.
struct ObstacleKernel {
    enum class Shape : std::uint32_t { Sphere, Box, Ground };
    Shape shape;
    float center[3];     // sphere or box centre; the ground: (0, 0, height)
    float size[3];       // the sphere's radius in size[0]; the box's half extents
    float invInfluence;  // 1 / d0, 1/m
};

/// A moving solid's rigid motion (wind_field.h, addRigidMotion): where its ramp a < 1 the wind
/// gains ∇×(B ψ_r) = B (V' + ω × y) + ∇B × ψ_r, y = x − o, ψ_r = ½ V' × y − ½ |y|² ω,
/// B = (1 − a) Π_{j≠i} ramp(d_j / (d_i + d_j)) over the stage's other obstacles.
struct RigidKernel {
    std::uint32_t obstacle;  // index into ObstacleStage::obstacles
    float origin[3];         // o, m
    float velocity[3];       // V', m/s
    float spin[3];           // ω, rad/s
};

/// The most obstacles a stage with rigid motions takes (their distances are kept per register).
inline constexpr std::size_t kRigidStageObstacles = 16;

/// What the obstacles do to a block's free potential jet, in order: subtract the gauge
/// (obstacle_gauge.h), then multiply by A = Π ramps of the analytic obstacles times, when
/// `extraFactor` is non-null, a factor computed elsewhere (the level sets' ramps: value and
/// three derivatives per point); then add the moving solids' rigid motions (none with an extra
/// factor, and at most kRigidStageObstacles obstacles).
struct ObstacleStage {
    const GaugeKernel* gauge;
    std::size_t gaugeCount;
    const ObstacleKernel* obstacles;
    std::size_t obstacleCount;
    const float* extraFactor[4];  // value, ∂x, ∂y, ∂z; all null for none
    const RigidKernel* rigid = nullptr;
    std::size_t rigidCount = 0;
};

/// The ground plane as the finish takes it (wind_field.h): the ramped part of the potential is
/// multiplied by A(z) = ramp((z − h)/d0), and the wind below the plane is zero.
struct GroundStage {
    bool present;
    float height;   // h, m
    float invRamp;  // 1 / d0, 1/m
    // The ramped part's ψ and ∇ψ (grad[l][j] = ∂ψ_l/∂x_j), read only; the uniform flows join it.
    const float* psi[3];
    const float* grad[3][3];
};

/// The last stage of a block's first-order wind: the unbounded uniform flows, summed into one
/// ψ = H × (x − o) + c (H = ½ Σ w_k U_k, c = Σ ½ w_k U_k × (o − o_k)) in free air, or over the
/// ground ψ = (z − h)(V_y, −V_x, 0) (V = Σ w_k U_k, horizontal; uniform_flow.h), then the
/// ground, then the obstacles.
struct FirstFinish {
    float halfWind[3];    // H, m/s
    float origin[3];      // o, m
    float offset[3];      // c, m²/s
    float groundWind[2];  // V_x, V_y, m/s (with the ground stage)
    GroundStage ground;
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
    // The curl noise only: set the arrays rather than add to them (the jet's first term, so the
    // jet need not be zeroed first).
    bool overwrite = false;
};

struct SimdKernels {
    std::string_view name;  // "avx512", "avx2" or "portable"
    /// Adds the octaves' ψ and ∇ψ at every point of the block (sets them with block.overwrite);
    /// all octaves share `offset`.
    void (*curlNoiseFirst)(const NoiseOctaveKernel* octaves, int octaveCount, const float offset[3],
                           const FirstJetBlockRef& block);
    /// Adds the vortex's ψ and ∇ψ at every point of the block.
    void (*lineVortexFirst)(const LineVortexKernel& vortex, const FirstJetBlockRef& block);
    /// Adds the uniform flows to the block's free ψ and ∇ψ, applies the gauge and the obstacles,
    /// and writes the wind u = ∇×ψ of every point to u[0..2] (the jet's arrays are read only).
    void (*finishFirst)(const FirstFinish& finish, const FirstJetBlockRef& block, float* const u[3]);
};

/// The wind's kernels for the level core/simd_dispatch.h chose for the process.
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
