#pragma once
// Shared helpers for the field tests: random points, finite differences, and a sphere level set
// written to a temporary .vdb file.
#include <filesystem>
#include <string>
#include <vector>

#include "emitters/counter_rng.h"
#include "fields/wind_field.h"

namespace windfx::test {

inline std::vector<Vec3d> randomPoints(int n, Vec3d lo, Vec3d hi, std::uint64_t seed = 2024)
{
    CounterRng rng(seed, 0, 0);
    std::vector<Vec3d> points(n);
    for (Vec3d& p : points) p = {rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(lo.z, hi.z)};
    return points;
}

/// Central-difference Jacobian of the velocity with step h.
inline Eigen::Matrix3d finiteDifferenceJacobian(const WindField& wind, const Vec3d& x, double t, double h)
{
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) {
        Vec3d plus = x, minus = x;
        plus[k] += h, minus[k] -= h;
        J.col(k) = (wind.sampleAt(plus, t).velocity - wind.sampleAt(minus, t).velocity) / (2 * h);
    }
    return J;
}

/// ∇×ψ by central differences of the potential the field reports.
inline Eigen::Vector3d finiteDifferenceCurl(const WindField& wind, const Vec3d& x, double t, double h)
{
    double d[3][3];  // d[l][j] = ∂ψ_l/∂x_j
    for (int j = 0; j < 3; ++j) {
        Vec3d plus = x, minus = x;
        plus[j] += h, minus[j] -= h;
        const Vec3d diff = (1.0 / (2 * h)) * (wind.potentialAt(plus, t) - wind.potentialAt(minus, t));
        for (int l = 0; l < 3; ++l) d[l][j] = diff[l];
    }
    return {d[2][1] - d[1][2], d[0][2] - d[2][0], d[1][0] - d[0][1]};
}

/// Writes an OpenVDB sphere level set (radius, centre, voxel size) and returns its path.
std::filesystem::path writeSphereLevelSet(const std::string& name, double radius, Vec3d center, double voxel);

/// Writes a sphere level set (grid "surface") to `path`; with `velocity`, also a vec3s grid "v" of
/// that constant velocity over the level set's voxels (as Houdini writes one), on voxels of
/// `velocityVoxel` (0: the level set's own, the same transform).
void writeSphereLevelSetFile(const std::filesystem::path& path, double radius, Vec3d center, double voxel,
                             const Vec3d* velocity = nullptr, double velocityVoxel = 0.0);

}  // namespace windfx::test
