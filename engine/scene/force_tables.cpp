#include "engine/scene/force_tables.h"

#include <algorithm>
#include <string_view>

#include "core/preset_table.h"

namespace windfx {

namespace {

constexpr Range kCoordinate = Range::between(-1e6, 1e6);

// A fixed point, or "partner" (returns true).
bool parseOtherEnd(const PresetTable& t, std::string_view key, Vec3d& point)
{
    if (!t.has(key)) t.fail(key, "required: a point [x, y, z] in m, or \"partner\"");
    if (t.holdsString(key)) {
        const std::string s = t.string(key, "");
        if (s != "partner") t.fail(key, std::string("expected [x, y, z] or \"partner\", got \"") + s + "\"");
        return true;
    }
    point = t.vec3(key, point, kCoordinate);
    return false;
}

std::vector<std::uint16_t> parseEmitterList(const PresetTable& t, const std::vector<ForceEmitter>& emitters,
                                            bool partner, std::string_view end)
{
    std::vector<std::uint16_t> indices;
    if (!t.has("emitters")) {
        if (partner) {
            t.fail("emitters", std::string("required when ") + std::string(end) +
                                   " = \"partner\": name the emitters whose particles pair up by birth order");
        }
        for (std::size_t e = 0; e < emitters.size(); ++e)
            if (emitters[e].feelsForces) indices.push_back(static_cast<std::uint16_t>(e));
        return indices;
    }
    const std::vector<std::string> names = t.strings("emitters");
    if (names.empty()) t.fail("emitters", "expected at least one emitter name");
    std::vector<std::string> known;
    for (const ForceEmitter& e : emitters) known.push_back(e.name);
    for (const std::string& name : names) {
        const auto it = std::find(known.begin(), known.end(), name);
        if (it == known.end()) {
            const std::string hint = closestMatch(name, known);
            t.fail("emitters", std::string("no emitter is named \"") + name + "\"" +
                                   (hint.empty() ? std::string() : std::string(" (did you mean \"") + hint + "\"?)"));
        }
        const auto e = static_cast<std::uint16_t>(it - known.begin());
        if (!emitters[e].feelsForces) {
            t.fail("emitters", std::string("\"") + name + "\" emits smoke, which follows the wind and feels no forces");
        }
        if (std::find(indices.begin(), indices.end(), e) == indices.end()) indices.push_back(e);
    }
    return indices;
}

AttractorDef parseAttractor(const PresetTable& t, const std::vector<ForceEmitter>& emitters)
{
    AttractorDef a;
    a.partner = parseOtherEnd(t, "center", a.center);
    if (!t.has("strength")) t.fail("strength", "required: mu = G*M in m^3/s^2 (negative repels)");
    a.strength = t.number("strength", a.strength, Range::between(-1e12, 1e12));
    a.softening = t.number("softening", a.softening, Range{0.0, 1e6, true});
    a.emitters = parseEmitterList(t, emitters, a.partner, "center");
    t.finish();
    return a;
}

SpringDef parseSpring(const PresetTable& t, const std::vector<ForceEmitter>& emitters)
{
    SpringDef s;
    s.partner = parseOtherEnd(t, "anchor", s.anchor);
    if (!t.has("stiffness")) t.fail("stiffness", "required: K in 1/s^2 (per unit mass)");
    s.stiffness = t.number("stiffness", s.stiffness, Range::between(0.0, 1e8));
    s.restLength = t.number("rest_length", s.restLength, Range::between(0.0, 1e6));
    if (t.holdsString("damping")) {
        const std::string d = t.string("damping", "");
        if (d != "critical")
            t.fail("damping", std::string("expected a number in [0, 1e6] or \"critical\", got \"") + d + "\"");
        s.damping = criticalDamping(s.stiffness);
    } else {
        s.damping = t.number("damping", s.damping, Range::between(0.0, 1e6));
    }
    s.emitters = parseEmitterList(t, emitters, s.partner, "anchor");
    t.finish();
    return s;
}

}  // namespace

ForcesDef parseForces(const PresetTable& root, const std::vector<ForceEmitter>& emitters)
{
    ForcesDef forces;
    for (const PresetTable& t : root.tableArray("attractor")) forces.attractors.push_back(parseAttractor(t, emitters));
    for (const PresetTable& t : root.tableArray("spring")) forces.springs.push_back(parseSpring(t, emitters));
    return forces;
}

}  // namespace windfx
