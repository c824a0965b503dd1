// windfx schemes: runs every second-order scheme on the notes' test equations and prints what
// it measured (scheme_measurement.h). Nothing in the table is typed in: each figure comes from
// running the scheme's step code now.
#include <cmath>
#include <cstdio>
#include <string>

#include "core/errors.h"
#include "engine/cli/commands.h"
#include "engine/cli/json_writer.h"
#include "engine/sim/schemes/scheme_measurement.h"

namespace windfx::cli {

namespace {

std::string formatOrder(const std::optional<double>& order, bool exact)
{
    if (exact) return "exact";
    if (!order) return "-";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", *order);
    return buf;
}

std::string formatLimit(const std::optional<double>& limit)
{
    if (!limit) return "always";
    if (*limit == 0.0) return "never";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", *limit);
    return buf;
}

void writeOrder(JsonWriter& json, const char* key, const std::optional<double>& order)
{
    json.key(key);
    order ? json.value(*order) : json.value(std::nan(""));  // null when exact
}

void writeLimit(JsonWriter& json, const char* key, const std::optional<double>& limit)
{
    json.key(key);
    limit ? json.value(*limit) : json.value(std::nan(""));  // null when unconditional
}

void printText(const std::vector<SchemeMeasurement>& all, const NewmarkParameters& newmark)
{
    std::printf("Second-order schemes on the lecture notes' test equations, measured now in double precision.\n");
    std::printf("Orders: from errors at dt, dt/2, dt/4 over 1 s. Limits: largest dt*rate before failing, by\n");
    std::printf("bisection (\"always\" = none up to %g, \"never\" = failing at %g). Amplitude: change per period\n",
                kLargestLimitTried, kSmallestLimitTried);
    std::printf("at 64 steps per period. newmark uses beta = %g, gamma = %g.\n\n", newmark.beta, newmark.gamma);
    std::printf("%-28s %-17s | %-33s | %-21s | %s\n", "", "a = g", "a = -Kx (spring)", "a = -Dv (damping)",
                "damped spring");
    std::printf("%-28s %-8s %-8s | %-8s %-8s %-15s | %-10s %-10s | %-8s %-8s\n", "scheme", "order x", "order v",
                "order x", "order v", "stable dt*sqrtK", "monotone", "stable", "order x", "order v");
    for (const SchemeMeasurement& m : all) {
        const char* name = secondOrderSchemeName(m.method.scheme).data();
        std::printf("%-28s %-8s %-8s | %-8s %-8s %-7s %+8.1e | %-10s %-10s | %-8s %-8s\n", name,
                    formatOrder(m.constantAcceleration.orderX, m.constantAcceleration.exactX).c_str(),
                    formatOrder(m.constantAcceleration.orderV, m.constantAcceleration.exactV).c_str(),
                    formatOrder(m.spring.orderX, m.spring.exactX).c_str(),
                    formatOrder(m.spring.orderV, m.spring.exactV).c_str(),
                    formatLimit(m.limits.springStability).c_str(), m.springAmplitudeChangePerPeriod,
                    formatLimit(m.limits.dampingMonotone).c_str(), formatLimit(m.limits.dampingStability).c_str(),
                    formatOrder(m.dampedSpring.orderX, m.dampedSpring.exactX).c_str(),
                    formatOrder(m.dampedSpring.orderV, m.dampedSpring.exactV).c_str());
    }
    std::printf("\nSmoke (first-order motion) uses euler, rk2, rk3 or rk4; see docs/INTEGRATORS.md.\n");
}

void printJson(const std::vector<SchemeMeasurement>& all)
{
    JsonWriter json;
    json.beginArray();
    for (const SchemeMeasurement& m : all) {
        json.beginObject();
        json.key("scheme").value(secondOrderSchemeName(m.method.scheme));
        if (m.method.scheme == SecondOrderScheme::Newmark) {
            json.key("beta").value(m.method.newmark.beta);
            json.key("gamma").value(m.method.newmark.gamma);
        }
        json.key("constant_acceleration").beginObject();
        writeOrder(json, "order_x", m.constantAcceleration.orderX);
        writeOrder(json, "order_v", m.constantAcceleration.orderV);
        json.key("exact_x").value(m.constantAcceleration.exactX);
        json.key("exact_v").value(m.constantAcceleration.exactV);
        json.endObject();
        json.key("spring").beginObject();
        writeLimit(json, "stability_limit", m.limits.springStability);
        json.key("amplitude_change_per_period").value(m.springAmplitudeChangePerPeriod);
        writeOrder(json, "order_x", m.spring.orderX);
        writeOrder(json, "order_v", m.spring.orderV);
        json.endObject();
        json.key("damping").beginObject();
        writeLimit(json, "monotone_limit", m.limits.dampingMonotone);
        writeLimit(json, "stability_limit", m.limits.dampingStability);
        json.endObject();
        json.key("damped_spring").beginObject();
        writeOrder(json, "order_x", m.dampedSpring.orderX);
        writeOrder(json, "order_v", m.dampedSpring.orderV);
        json.endObject();
        json.endObject();
    }
    json.endArray();
    std::printf("%s\n", json.str().c_str());
}

}  // namespace

int schemesCommand(const SchemesOptions& options)
{
    if (!(options.newmarkBeta >= 0.0 && options.newmarkBeta <= 0.5)) {
        throw InputError("--newmark-beta " + std::to_string(options.newmarkBeta) + ": expected a number in [0, 0.5]");
    }
    if (!(options.newmarkGamma >= 0.0 && options.newmarkGamma <= 1.0)) {
        throw InputError("--newmark-gamma " + std::to_string(options.newmarkGamma) + ": expected a number in [0, 1]");
    }
    std::vector<SchemeMeasurement> all;
    for (SecondOrderScheme scheme : allSecondOrderSchemes()) {
        SecondOrderMethod method;
        method.scheme = scheme;
        method.newmark = {options.newmarkBeta, options.newmarkGamma};
        all.push_back(measureScheme(method));
    }
    options.json ? printJson(all) : printText(all, {options.newmarkBeta, options.newmarkGamma});
    return 0;
}

}  // namespace windfx::cli
