#include "fields/uniform_flow.h"

#include <sstream>

#include "core/preset_table.h"

namespace windfx {

UniformFlowDef parseUniformFlowDef(const PresetTable& table)
{
    UniformFlowDef def;
    def.velocity = table.vec3("velocity", def.velocity, Range::between(-1e4, 1e4));
    table.finish();
    return def;
}

std::string UniformFlow::describe() const
{
    std::ostringstream os;
    os << "uniform flow U=" << mDef.velocity << " m/s";
    return os.str();
}

}  // namespace windfx
