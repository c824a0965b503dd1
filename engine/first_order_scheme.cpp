#include "engine/first_order_scheme.h"

namespace windfx {

namespace {
constexpr std::pair<FirstOrderScheme, std::string_view> kSchemes[] = {{FirstOrderScheme::Euler, "euler"},
                                                                      {FirstOrderScheme::RK2, "rk2"},
                                                                      {FirstOrderScheme::RK3, "rk3"},
                                                                      {FirstOrderScheme::RK4, "rk4"}};
}

std::string_view firstOrderSchemeName(FirstOrderScheme scheme)
{
    for (const auto& [s, name] : kSchemes)
        if (s == scheme) return name;
    return "unknown";
}

std::optional<FirstOrderScheme> firstOrderSchemeFromName(std::string_view name)
{
    for (const auto& [s, n] : kSchemes)
        if (n == name) return s;
    return std::nullopt;
}

std::vector<std::string> firstOrderSchemeNames()
{
    std::vector<std::string> names;
    for (const auto& [s, n] : kSchemes) names.emplace_back(n);
    return names;
}

}  // namespace windfx
