#pragma once
// The preset tables of the particle kinds and their time stepping, read into the simulation's
// definitions (engine/sim/): [smoke], [dust], [leaves] (each with its collision keys) and
// [time_step]. The keys, units, defaults and ranges are tabled where each definition is declared
// (smoke_kind.h, dust_kind.h, leaf_kind.h, collisions.h, step_controller.h) and in
// docs/PRESETS.md, which tests/engine/scene/presets_doc_test.cpp checks against these readers.
#include "engine/sim/kinds/dust_kind.h"
#include "engine/sim/kinds/leaf_kind.h"
#include "engine/sim/kinds/smoke_kind.h"
#include "engine/sim/particles/collisions.h"
#include "engine/sim/schemes/step_controller.h"

namespace windfx {

class PresetTable;

SmokeDef parseSmokeDef(const PresetTable& table);
DustDef parseDustDef(const PresetTable& table);
LeafDef parseLeafDef(const PresetTable& table);
TimeStepSettings parseTimeStepSettings(const PresetTable& table);
/// Reads collision, restitution and friction from a kind's table, over `fallback`.
CollisionDef parseCollisionDef(const PresetTable& table, CollisionDef fallback);

}  // namespace windfx
