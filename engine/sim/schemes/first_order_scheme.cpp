#include "engine/sim/schemes/first_order_scheme.h"

#include "core/named_values.h"

namespace windfx {

namespace {
constexpr std::pair<FirstOrderScheme, std::string_view> kSchemes[] = {{FirstOrderScheme::Euler, "euler"},
                                                                      {FirstOrderScheme::RK2, "rk2"},
                                                                      {FirstOrderScheme::RK3, "rk3"},
                                                                      {FirstOrderScheme::RK4, "rk4"}};
}

std::string_view firstOrderSchemeName(FirstOrderScheme scheme) { return nameOf<FirstOrderScheme>(kSchemes, scheme); }

std::optional<FirstOrderScheme> firstOrderSchemeFromName(std::string_view name)
{
    return valueNamed<FirstOrderScheme>(kSchemes, name);
}

std::vector<std::string> firstOrderSchemeNames() { return namesOf<FirstOrderScheme>(kSchemes); }

}  // namespace windfx
