#pragma once
// The preset's [[attractor]] and [[spring]] tables, read into the simulation's ForcesDef
// (engine/sim/particles/forces.h, which tables their keys), with each force's `emitters` resolved
// to emitter indices.
#include <string>
#include <vector>

#include "engine/sim/particles/forces.h"

namespace windfx {

class PresetTable;

/// What parsing needs to know of each emitter of the scene, by index.
struct ForceEmitter {
    std::string name;
    bool feelsForces = false;  // second-order kinds; smoke follows the wind and feels none
};

/// Parses every [[attractor]] and [[spring]] of a preset's root table, resolving emitter names.
ForcesDef parseForces(const PresetTable& root, const std::vector<ForceEmitter>& emitters);

}  // namespace windfx
