#include "engine/sim/schemes/implicit_kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "core/simd_dispatch.h"
#include "emitters/counter_rng.h"

namespace windfx {
namespace {

// The closed form against a double Gaussian elimination with pivoting, on drag-like matrices
// M = −D I + a perturbation (as dust's drag gives, with forces' springs and quadratic drag), and
// a non-finite input that must be counted.
TEST(ImplicitKernels, TheLinearImplicitSolveMatchesAPivotedDoubleSolve)
{
    const ImplicitKernels* paths[3];
    const std::size_t pathCount = availableImplicitKernels(paths);
    const std::size_t n = 1000;
    CounterRng rng(5, 6, 7);
    std::vector<float> m[9], cv(n), f[3], a0[3];
    for (auto& c : m) c.resize(n);
    for (int c = 0; c < 3; ++c) f[c].resize(n), a0[c].resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double drag = rng.uniform(0.0, 200.0);
        for (int e = 0; e < 9; ++e) m[e][i] = float((e % 4 == 0 ? -drag : 0.0) + rng.uniform(-0.3, 0.3) * drag);
        cv[i] = float(rng.uniform(0.0, 0.05));
        for (int c = 0; c < 3; ++c) f[c][i] = float(rng.uniform(-20, 20)), a0[c][i] = float(rng.uniform(-5, 5));
    }
    f[1][17] = std::nanf("");
    const float* const mp[9] = {m[0].data(), m[1].data(), m[2].data(), m[3].data(), m[4].data(),
                                m[5].data(), m[6].data(), m[7].data(), m[8].data()};
    const float* const fp[3] = {f[0].data(), f[1].data(), f[2].data()};
    for (std::size_t k = 0; k < pathCount; ++k) {
        SCOPED_TRACE(std::string(paths[k]->name));
        std::vector<float> a[3];
        for (int c = 0; c < 3; ++c) a[c] = a0[c], a[c].push_back(123.0f);
        float* const ap[3] = {a[0].data(), a[1].data(), a[2].data()};
        EXPECT_EQ(paths[k]->linearImplicitSolve(mp, cv.data(), fp, ap, n), 1u) << "the NaN point is counted";
        double worst = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            if (i == 17) {
                EXPECT_TRUE(std::isnan(a[1][i]));
                continue;
            }
            // (I − cv M) δ = −(a₀ − f), by elimination with partial pivoting in double.
            double J[3][4];
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) J[r][c] = (r == c ? 1.0 : 0.0) - double(cv[i]) * double(m[3 * r + c][i]);
                J[r][3] = double(f[r][i]) - double(a0[r][i]);
            }
            for (int col = 0; col < 3; ++col) {
                int pivot = col;
                for (int r = col + 1; r < 3; ++r)
                    if (std::abs(J[r][col]) > std::abs(J[pivot][col])) pivot = r;
                std::swap(J[col], J[pivot]);
                for (int r = col + 1; r < 3; ++r) {
                    const double q = J[r][col] / J[col][col];
                    for (int c = col; c < 4; ++c) J[r][c] -= q * J[col][c];
                }
            }
            double delta[3];
            for (int r = 2; r >= 0; --r) {
                double sum = J[r][3];
                for (int c = r + 1; c < 3; ++c) sum -= J[r][c] * delta[c];
                delta[r] = sum / J[r][r];
            }
            for (int c = 0; c < 3; ++c) {
                const double want = double(a0[c][i]) + delta[c];
                worst = std::max(worst, std::abs(double(a[c][i]) - want) / (std::abs(want) + 1.0));
            }
        }
        EXPECT_LT(worst, 2e-5) << "float cofactors within rounding of the pivoted double solve";
        for (int c = 0; c < 3; ++c) EXPECT_EQ(a[c][n], 123.0f) << "written past the count";
    }
}

// Every level this CPU runs is among the tables, the portable one always, best first.
TEST(ImplicitKernels, EveryLevelThisCpuRunsHasItsKernels)
{
    const ImplicitKernels* paths[3];
    const std::size_t count = availableImplicitKernels(paths);
    ASSERT_GE(count, 1u);
    EXPECT_EQ(paths[count - 1]->name, "portable");
    EXPECT_EQ(implicitKernels().name, simdLevelName(chosenSimdLevel()));
}

}  // namespace
}  // namespace windfx
