#include "engine/scene/kind_tables.h"

#include "core/preset_table.h"
#include "engine/scene/second_order_keys.h"

namespace windfx {

CollisionDef parseCollisionDef(const PresetTable& table, CollisionDef fallback)
{
    CollisionDef def = fallback;
    const char* names[] = {"none", "kill", "stick", "bounce"};
    const std::string response =
        table.choice("collision", names[static_cast<int>(def.response)], {"none", "kill", "stick", "bounce"});
    for (int i = 0; i < 4; ++i)
        if (response == names[i]) def.response = static_cast<CollisionResponse>(i);
    def.restitution = table.number("restitution", def.restitution, Range::between(0.0, 1.0));
    def.friction = table.number("friction", def.friction, Range::between(0.0, 1.0));
    return def;
}

SmokeDef parseSmokeDef(const PresetTable& t)
{
    SmokeDef smoke;
    const std::string integrator =
        t.choice("integrator", std::string(firstOrderSchemeName(smoke.scheme)), firstOrderSchemeNames());
    smoke.scheme = *firstOrderSchemeFromName(integrator);
    smoke.buoyancy = t.vec3("buoyancy", smoke.buoyancy, Range::between(-1e3, 1e3));
    smoke.collision = parseCollisionDef(t, smoke.collision);
    t.finish();
    return smoke;
}

DustDef parseDustDef(const PresetTable& t)
{
    DustDef dust;
    const SecondOrderKeys keys = parseSecondOrderKeys(t, {dust.method, dust.allowUnstable, dust.newton});
    dust.method = keys.method, dust.allowUnstable = keys.allowUnstable, dust.newton = keys.newton;
    dust.drag = t.number("drag", dust.drag, Range::between(0.0, 1e6));
    dust.quadraticDrag = t.number("quadratic_drag", dust.quadraticDrag, Range::between(0.0, 1e4));
    dust.gravity = t.vec3("gravity", dust.gravity, Range::between(-1e4, 1e4));
    dust.collision = parseCollisionDef(t, dust.collision);
    dust.brownian = t.number("brownian", dust.brownian, Range::between(0.0, 1e3));
    t.finish();
    return dust;
}

LeafDef parseLeafDef(const PresetTable& t)
{
    LeafDef leaf;
    const SecondOrderKeys keys = parseSecondOrderKeys(t, {leaf.method, leaf.allowUnstable, leaf.newton});
    leaf.method = keys.method, leaf.allowUnstable = keys.allowUnstable, leaf.newton = keys.newton;
    leaf.mass = t.number("mass", leaf.mass, Range{0.0, 10.0, true});
    leaf.size = t.number("size", leaf.size, Range{0.0, 10.0, true});
    leaf.airDensity = t.number("air_density", leaf.airDensity, Range::between(0.0, 100.0));
    leaf.dragCoefficient = t.number("drag_coefficient", leaf.dragCoefficient, Range::between(0.0, 100.0));
    leaf.edgeDrag = t.number("edge_drag", leaf.edgeDrag, Range::between(0.0, 1.0));
    leaf.liftCoefficient = t.number("lift_coefficient", leaf.liftCoefficient, Range::between(0.0, 100.0));
    leaf.rotationalLift = t.number("rotational_lift", leaf.rotationalLift, Range::between(0.0, 100.0));
    leaf.torque = t.number("torque", leaf.torque, Range::between(0.0, 100.0));
    leaf.angularDamping = t.number("angular_damping", leaf.angularDamping, Range::between(0.0, 1e4));
    leaf.spin = t.number("spin", leaf.spin, Range::between(0.0, 1e3));
    leaf.gravity = t.vec3("gravity", leaf.gravity, Range::between(-1e4, 1e4));
    leaf.collision = parseCollisionDef(t, leaf.collision);
    t.finish();
    return leaf;
}

TimeStepSettings parseTimeStepSettings(const PresetTable& t)
{
    TimeStepSettings s;
    s.safety = t.number("safety", s.safety, Range{0.0, 1.0, true});
    s.springSafety = t.number("spring_safety", s.springSafety, Range{0.0, 1.0, true});
    s.landing = t.choice("landing", "even", {"even", "notes"}) == "notes" ? StepLanding::Notes : StepLanding::Even;
    s.cfl = t.number("cfl", s.cfl, Range{0.0, 100.0, true});
    s.maxStepRatio = t.number("max_step_ratio", s.maxStepRatio, Range::between(1.0, 10.0));
    s.maxStepsPerFrame = static_cast<int>(t.integer("max_steps_per_frame", s.maxStepsPerFrame, 1, 10000000));
    s.cohorts = static_cast<std::uint32_t>(t.integer("cohorts", s.cohorts, 1, 4096));
    t.finish();
    return s;
}

}  // namespace windfx
