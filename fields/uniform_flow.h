#pragma once
// Uniform flow: the same wind velocity U everywhere, from the potential ψ = ½ U × x
// (∇×(½ U×x) = U). ψ grows linearly with x; its second derivatives vanish.
//
// Preset table [[wind.uniform]]
// | key      | type  | unit | default   | meaning               |
// |----------|-------|------|-----------|-----------------------|
// | velocity | vec3  | m/s  | [1, 0, 0] | the wind everywhere   |
//
//   [[wind.uniform]]
//   velocity = [2.0, 0.0, 0.3]
#include <string>

#include "core/vec3.h"
#include "fields/potential_jet.h"

namespace windfx {

class PresetTable;

struct UniformFlowDef {
    Vec3d velocity{1.0, 0.0, 0.0};  // m/s
};

UniformFlowDef parseUniformFlowDef(const PresetTable& table);

class UniformFlow {
public:
    explicit UniformFlow(const UniformFlowDef& def) : mDef(def) {}

    /// Adds ψ = ½ U × x and its derivatives for the block's points (the Hessians are zero).
    template <JetOrder Order, class T>
    void accumulate(const PositionBlock<T>& x, double /*time*/, PotentialJetBlock<T>& jet) const
    {
        const T ux = T(mDef.velocity.x) * T(0.5), uy = T(mDef.velocity.y) * T(0.5),
                uz = T(mDef.velocity.z) * T(0.5);
        for (std::size_t p = 0; p < x.count; ++p) {
            jet.psi[0][p] += uy * x.z[p] - uz * x.y[p];
            jet.psi[1][p] += uz * x.x[p] - ux * x.z[p];
            jet.psi[2][p] += ux * x.y[p] - uy * x.x[p];
            jet.grad[0][1][p] -= uz;
            jet.grad[0][2][p] += uy;
            jet.grad[1][0][p] += uz;
            jet.grad[1][2][p] -= ux;
            jet.grad[2][0][p] -= uy;
            jet.grad[2][1][p] += ux;
        }
    }

    const UniformFlowDef& def() const { return mDef; }
    std::string describe() const;

private:
    UniformFlowDef mDef;
};

}  // namespace windfx
