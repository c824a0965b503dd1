#include "fields/obstacle_gauge.h"

#include <Eigen/Dense>
#include <algorithm>
#include <optional>

namespace windfx {

Vec3d GaugeCentre::fitPoint(int k) const
{
    const double i = (k % 5 - 2) * 0.5, j = ((k / 5) % 5 - 2) * 0.5;
    const double l = grounded ? (k / 25) * 0.25 : (k / 25 - 2) * 0.5;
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

// Whether coefficient c multiplies a term odd in y_z: K_z; S_ab with one z; T_abc with one or
// three.
static bool oddInZ(int c)
{
    auto zs = [](std::initializer_list<int> axes) {
        int n = 0;
        for (int a : axes) n += a == 2;
        return n;
    };
    if (c < 3) return c == 2;
    if (c < 9) {
        for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b)
                if (3 + hessianIndex(a, b) == c) return zs({a, b}) % 2 == 1;
    }
    const int* t = kTriples[c - 9];
    return zs({t[0], t[1], t[2]}) % 2 == 1;
}

// The least-squares solve c = M⁺ ψ over the fit lattice, ψ stacked as (ψ_x, ψ_y, ψ_z) per point.
// 375 equations for 19 unknowns; the lattice has five points per axis, so M has full rank. A
// grounded centre's even columns are zero, and the minimum-norm solve gives them zero.
static std::vector<double> gaugeFitSolve(const GaugeCentre& c)
{
    Eigen::MatrixXd M(3 * kGaugeFitPoints, kGaugeCoefficients);
    double row[kGaugeCoefficients];
    for (int k = 0; k < kGaugeFitPoints; ++k)
        for (int a = 0; a < 3; ++a) {
            gradientRow(c.fitPoint(k) - c.centre, a, row);
            for (int j = 0; j < kGaugeCoefficients; ++j) M(3 * k + a, j) = c.grounded && !oddInZ(j) ? 0.0 : row[j];
        }
    const Eigen::MatrixXd solve = M.completeOrthogonalDecomposition().pseudoInverse();
    std::vector<double> fit(solve.size());
    for (int i = 0; i < kGaugeCoefficients; ++i)
        for (int j = 0; j < 3 * kGaugeFitPoints; ++j) fit[i * 3 * kGaugeFitPoints + j] = solve(i, j);
    return fit;
}

}  // namespace detail

std::shared_ptr<const std::vector<double>> gaugeFitSolve(const GaugeCentre& c)
{
    return std::make_shared<const std::vector<double>>(detail::gaugeFitSolve(c));
}

GaugeCentre gaugeCentre(Vec3d centre, const Vec3d& halfSize, double radius, double d0, bool hasGround,
                        double groundHeight, double groundRamp, bool solve)
{
    double reach = radius + d0;
    double outer = reach + std::max(d0, 0.5 * radius);
    Vec3d fitHalf = halfSize + (0.5 * d0) * Vec3d{1.0, 1.0, 1.0};
    // An obstacle whose ramp zone meets the ground's, or whose blend cannot end above the
    // ground, is centred on the ground, with its mirror image (obstacle_gauge.h): a gradient
    // with a tangential part on the ground would let wind through it. One clear of the ground
    // is centred on itself, its blend ending above the ground. Either way the centre's ball of
    // full weight covers the whole ramp zone.
    bool grounded = false;
    if (hasGround) {
        const double room = centre.z - groundHeight;
        grounded = centre.z - halfSize.z - d0 < groundHeight + groundRamp || room < reach + 0.25 * d0;
        if (!grounded) outer = std::min(outer, room);
    }
    if (grounded) {
        const double top = std::max(centre.z + halfSize.z - groundHeight, 0.0);
        reach = length(Vec3d{halfSize.x, halfSize.y, top}) + d0;
        outer = reach + std::max(d0, 0.5 * radius);
        fitHalf.z = top + 0.5 * d0;
        centre.z = groundHeight;
    }
    GaugeCentre c{centre, reach, outer, fitHalf, grounded, {}};
    if (solve) c.fit = gaugeFitSolve(c);
    return c;
}

std::optional<GaugeCentre> gaugeCentre(const Obstacle& o, bool hasGround, double groundHeight, double groundRamp)
{
    Vec3d centre, halfSize;
    if (!obstacleBox(o, centre, halfSize)) return std::nullopt;
    const auto* sphere = std::get_if<SphereObstacle>(&o.shape);
    const double radius = sphere ? sphere->radius : length(halfSize);  // the bounding sphere
    return gaugeCentre(centre, halfSize, radius, o.rampDistance(), hasGround, groundHeight, groundRamp);
}

std::vector<Vec3d> residualSamples(const Obstacle& o)
{
    Vec3d centre, half;
    if (!obstacleBox(o, centre, half)) return {};
    // A 5 × 5 grid on each face of the bounding box (edges and corners included), each point
    // taken onto the surface along the distance's gradient.
    std::vector<Vec3d> points;
    for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        for (double side : {-1.0, 1.0})
            for (int i = 0; i < 5; ++i)
                for (int j = 0; j < 5; ++j) {
                    Vec3d p = centre;
                    p[axis] += side * half[axis];
                    p[u] += half[u] * (i - 2) * 0.5;
                    p[v] += half[v] * (j - 2) * 0.5;
                    for (int step = 0; step < 20; ++step) {
                        const DistanceSample d = o.distanceAt(p);
                        const double g2 = dot(d.gradient, d.gradient);
                        if (!(g2 > 1e-12) || std::abs(d.distance) < 1e-9) break;
                        p = p - (d.distance / g2) * d.gradient;
                    }
                    points.push_back(p);
                }
    }
    return points;
}

double breezeResidual(const GaugeCentre& c, const std::vector<Vec3d>& surface)
{
    double worst = 0.0;
    std::vector<Vec3d> psi(kGaugeFitPoints);
    for (int k = 0; k < (c.grounded ? 2 : 3); ++k) {
        Vec3d half{0.0, 0.0, 0.0};
        half[k] = 0.5;  // ψ = ½ e_k × (x − g): a breeze of 1 m/s along axis k
        for (int i = 0; i < kGaugeFitPoints; ++i) psi[i] = cross(half, c.fitPoint(i) - c.centre);
        const GaugeExpansion e = fitGauge(c, psi.data());
        for (const Vec3d& x : surface) {
            if (c.grounded && x.z < c.centre.z) continue;  // under the ground
            const Vec3d y = x - c.centre;
            const double yy[3] = {y.x, y.y, y.z};
            detail::ThirdOrderJet<double> P;
            detail::expansionJet<false>(e, yy, P);
            const Vec3d rest = cross(half, y) - Vec3d{P.g[0], P.g[1], P.g[2]};
            worst = std::max(worst, length(rest));
        }
    }
    return worst;
}

GaugeExpansion fitGauge(const GaugeCentre& where, const Vec3d* psi)
{
    double c[kGaugeCoefficients];
    for (int i = 0; i < kGaugeCoefficients; ++i) {
        const double* row = &(*where.fit)[i * 3 * kGaugeFitPoints];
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
