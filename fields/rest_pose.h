#pragma once
// A scalar field of a body that moves rigidly (core/motion_track.h): f(x, t) = f₀(x₀) with the
// rest-pose point x₀ = Rᵀ(x − c) + c₀, so ∇f = R ∇₀f₀ and ∇²f = R ∇₀²f₀ Rᵀ. For moving obstacles'
// distances (obstacles.h) and moving region masks (region_mask.h).
#include "core/motion_track.h"
#include "fields/scalar_jet.h"

namespace windfx {

/// Evaluates `atRest(restBlock, order, out)` at the block's points taken to the rest pose, then
/// turns its derivatives into world axes (only when `turned`: a translation leaves them).
template <class T, class AtRest>
void evaluateInRestPose(const RigidState& s, const Vec3d& restCentre, bool turned, const PositionBlock<T>& x,
                        JetOrder order, ScalarJetBlock<T>& out, AtRest&& atRest)
{
    T rest[3][kJetBlock];
    for (std::size_t p = 0; p < x.count; ++p) {
        const double y[3] = {double(x.x[p]) - s.centre.x, double(x.y[p]) - s.centre.y, double(x.z[p]) - s.centre.z};
        for (int a = 0; a < 3; ++a)
            rest[a][p] = T(s.R[0][a] * y[0] + s.R[1][a] * y[1] + s.R[2][a] * y[2] + restCentre[a]);
    }
    atRest(PositionBlock<T>{rest[0], rest[1], rest[2], x.count}, order, out);
    if (!turned) return;
    T R[3][3];
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) R[a][b] = T(s.R[a][b]);
    for (std::size_t p = 0; p < x.count; ++p) {
        const T g[3] = {out.grad[0][p], out.grad[1][p], out.grad[2][p]};
        for (int a = 0; a < 3; ++a) out.grad[a][p] = R[a][0] * g[0] + R[a][1] * g[1] + R[a][2] * g[2];
        if (order != JetOrder::Second) continue;
        T H[3][3], RH[3][3];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) H[a][b] = out.hess[hessianIndex(a, b)][p];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) RH[a][b] = R[a][0] * H[0][b] + R[a][1] * H[1][b] + R[a][2] * H[2][b];
        for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b)
                out.hess[hessianIndex(a, b)][p] = RH[a][0] * R[b][0] + RH[a][1] * R[b][1] + RH[a][2] * R[b][2];
    }
}

}  // namespace windfx
