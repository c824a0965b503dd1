#include "engine/scene/second_order_keys.h"

#include "core/preset_table.h"

namespace windfx {

SecondOrderKeys parseSecondOrderKeys(const PresetTable& t, const SecondOrderKeys& fallback)
{
    SecondOrderKeys keys = fallback;
    const std::string integrator =
        t.choice("integrator", std::string(secondOrderSchemeName(keys.method.scheme)), secondOrderSchemeNames());
    keys.method.scheme = *secondOrderSchemeFromName(integrator);
    keys.method.newmark.beta = t.number("newmark_beta", keys.method.newmark.beta, Range::between(0.0, 0.5));
    keys.method.newmark.gamma = t.number("newmark_gamma", keys.method.newmark.gamma, Range::between(0.0, 1.0));
    keys.allowUnstable = t.boolean("allow_unstable", keys.allowUnstable);
    if (keys.method.scheme == SecondOrderScheme::CommonExplicit && !keys.allowUnstable) {
        t.fail("integrator",
               "\"common-explicit\" is unstable on springs for every time step (see `windfx schemes`); set "
               "allow_unstable = true to use it anyway");
    }
    if ((t.has("newmark_beta") || t.has("newmark_gamma")) && keys.method.scheme != SecondOrderScheme::Newmark) {
        t.fail(t.has("newmark_beta") ? "newmark_beta" : "newmark_gamma",
               "only used with integrator = \"newmark\", got \"" + integrator + "\"");
    }
    keys.newton.tolerance = t.number("newton_tolerance", keys.newton.tolerance, Range::between(1e-12, 0.1));
    keys.newton.maxIterations = static_cast<int>(t.integer("newton_iterations", keys.newton.maxIterations, 1, 100));
    return keys;
}

}  // namespace windfx
