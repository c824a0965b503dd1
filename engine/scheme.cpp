#include "engine/scheme.h"

namespace windfx {

namespace {
constexpr std::pair<Scheme, std::string_view> kSchemes[] = {
    {Scheme::Euler, "euler"}, {Scheme::RK2, "rk2"}, {Scheme::RK3, "rk3"}, {Scheme::RK4, "rk4"}};
}

std::string_view schemeName(Scheme scheme)
{
    for (const auto& [s, name] : kSchemes)
        if (s == scheme) return name;
    return "unknown";
}

std::optional<Scheme> schemeFromName(std::string_view name)
{
    for (const auto& [s, n] : kSchemes)
        if (n == name) return s;
    return std::nullopt;
}

std::vector<std::string> schemeNames()
{
    std::vector<std::string> names;
    for (const auto& [s, n] : kSchemes) names.emplace_back(n);
    return names;
}

}  // namespace windfx
