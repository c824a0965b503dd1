#include "fields/obstacle_gauge.h"

#include <Eigen/Dense>
#include <algorithm>

namespace windfx {

Vec3d GaugeCentre::fitPoint(int k) const
{
    const double i = (k % 5 - 2) * 0.5, j = ((k / 5) % 5 - 2) * 0.5, l = (k / 25 - 2) * 0.5;
    return centre + Vec3d{i * fitHalf.x, j * fitHalf.y, l * fitHalf.z};
}

namespace detail {

// Row a of the linear map from the coefficients c = (K, S, T) to ∇P at offset y:
//   ∂_a P = K_a + Σ_b S_ab y_b + ½ Σ_bc T_abc y_b y_c.
static void gradientRow(const Vec3d& y, int a, double row[kGaugeCoefficients])
{
    for (int c = 0; c < kGaugeCoefficients; ++c) row[c] = 0.0;
    row[a] = 1.0;
    for (int b = 0; b < 3; ++b) row[3 + hessianIndex(a, b)] += y[b];
    for (int b = 0; b < 3; ++b)
        for (int c = 0; c < 3; ++c) row[9 + thirdIndex(a, b, c)] += 0.5 * y[b] * y[c];
}

// The least-squares solve c = M⁺ ψ over the fit lattice, ψ stacked as (ψ_x, ψ_y, ψ_z) per point.
// 375 equations for 19 unknowns; the lattice has five points per axis, so M has full rank.
static std::vector<double> gaugeFitSolve(const GaugeCentre& c)
{
    Eigen::MatrixXd M(3 * kGaugeFitPoints, kGaugeCoefficients);
    double row[kGaugeCoefficients];
    for (int k = 0; k < kGaugeFitPoints; ++k)
        for (int a = 0; a < 3; ++a) {
            gradientRow(c.fitPoint(k) - c.centre, a, row);
            for (int j = 0; j < kGaugeCoefficients; ++j) M(3 * k + a, j) = row[j];
        }
    const Eigen::MatrixXd solve = M.completeOrthogonalDecomposition().pseudoInverse();
    std::vector<double> fit(solve.size());
    for (int i = 0; i < kGaugeCoefficients; ++i)
        for (int j = 0; j < 3 * kGaugeFitPoints; ++j) fit[i * 3 * kGaugeFitPoints + j] = solve(i, j);
    return fit;
}

}  // namespace detail

std::vector<GaugeCentre> gaugeCentres(const std::vector<Obstacle>& obstacles, bool hasGround, double groundHeight,
                                      double groundInfluence)
{
    std::vector<GaugeCentre> centres;
    for (const Obstacle& o : obstacles) {
        std::visit(
            [&](const auto& s) {
                using S = std::decay_t<decltype(s)>;
                if constexpr (!std::is_same_v<S, GroundObstacle>) {
                    Vec3d centre, halfSize;
                    double radius, bottom;
                    if constexpr (std::is_same_v<S, LevelSetObstacle>) {
                        Vec3d lo, hi;
                        s.bounds(lo, hi);
                        centre = 0.5 * (lo + hi);
                        halfSize = 0.5 * (hi - lo);
                        radius = 0.5 * length(hi - lo);
                        bottom = lo.z;
                    } else if constexpr (std::is_same_v<S, BoxObstacle>) {
                        centre = s.center;
                        halfSize = s.halfSize;
                        radius = length(s.halfSize);
                        bottom = s.center.z - s.halfSize.z;
                    } else {
                        centre = s.center;
                        halfSize = s.radius * Vec3d{1.0, 1.0, 1.0};
                        radius = s.radius;
                        bottom = s.center.z - s.radius;
                    }
                    // An obstacle whose ramp zone meets the ground's is centred at ground level, so
                    // the ground's boundary layer is not reversed at its foot; one clear of the
                    // ground is centred on itself. Either way the centre's ball of full weight
                    // covers the whole ramp zone.
                    double reach = radius + o.influence;
                    Vec3d fitHalf = halfSize + (0.5 * o.influence) * Vec3d{1.0, 1.0, 1.0};
                    const bool grounded = hasGround && bottom - o.influence < groundHeight + groundInfluence;
                    if (grounded) {
                        reach += std::abs(centre.z - groundHeight);
                        // The lattice spans the obstacle and its mirror image in the ground.
                        fitHalf.z = centre.z + halfSize.z - groundHeight + 0.5 * o.influence;
                        centre.z = groundHeight;
                    }
                    // A cube: on an isotropic lattice the rotational part of a linear field is
                    // orthogonal to every gradient, so a uniform flow's fit is its value at g.
                    const double half = std::max({fitHalf.x, fitHalf.y, fitHalf.z});
                    centres.push_back(
                        {centre, reach, reach + std::max(o.influence, 0.5 * radius), half * Vec3d{1.0, 1.0, 1.0}, {}});
                }
            },
            o.shape);
    }
    for (GaugeCentre& c : centres) c.fit = detail::gaugeFitSolve(c);
    // Smallest reach first: the blend gives earlier centres priority (obstacle_gauge.h).
    std::stable_sort(centres.begin(), centres.end(),
                     [](const GaugeCentre& a, const GaugeCentre& b) { return a.inner < b.inner; });
    return centres;
}

GaugeExpansion fitGauge(const GaugeCentre& where, const Vec3d* psi)
{
    double c[kGaugeCoefficients];
    for (int i = 0; i < kGaugeCoefficients; ++i) {
        const double* row = &where.fit[i * 3 * kGaugeFitPoints];
        c[i] = 0.0;
        for (int k = 0; k < kGaugeFitPoints; ++k)
            c[i] += row[3 * k] * psi[k].x + row[3 * k + 1] * psi[k].y + row[3 * k + 2] * psi[k].z;
    }
    GaugeExpansion e{where.centre, where.inner, where.outer, {}, {}, {}};
    for (int i = 0; i < 3; ++i) e.value[i] = c[i];
    for (int i = 0; i < 6; ++i) e.strain[i] = c[3 + i];
    for (int i = 0; i < 10; ++i) e.third[i] = c[9 + i];
    return e;
}

GaugeKernel gaugeKernel(const GaugeExpansion& e)
{
    const float s0 = float(e.inner * e.inner), s1 = float(e.outer * e.outer);
    GaugeKernel k{{float(e.centre.x), float(e.centre.y), float(e.centre.z)}, s0, 1.0f / (s1 - s0), {}, {}, {}};
    for (int i = 0; i < 3; ++i) k.value[i] = float(e.value[i]);
    for (int i = 0; i < 6; ++i) k.strain[i] = float(e.strain[i]);
    for (int i = 0; i < 10; ++i) k.third[i] = float(e.third[i]);
    return k;
}

}  // namespace windfx
