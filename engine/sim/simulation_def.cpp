#include "engine/sim/simulation_def.h"

#include <sstream>

namespace windfx {

std::string SimulationDef::describe() const
{
    std::ostringstream os;
    os << "fps=" << fps << " substeps=" << substeps << " seed=" << seed
       << " smoke integrator=" << firstOrderSchemeName(smoke.scheme)
       << " dust integrator=" << secondOrderSchemeName(dust.method.scheme)
       << " leaves integrator=" << secondOrderSchemeName(leaves.method.scheme) << "\n"
       << wind.describe();
    if (!forces.empty()) os << "\n" << forces.describe();
    for (const EmitterEntry& e : emitters)
        os << "\n  emitter \"" << e.def.name << "\" (" << emitterShapeName(e.def.shape) << ", "
           << particleKindName(e.kind) << ")";
    return os.str();
}

}  // namespace windfx
