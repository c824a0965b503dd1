#include "engine/sim/schemes/second_order_scheme.h"

#include <utility>

#include "core/named_values.h"

namespace windfx {

namespace {

using S = SecondOrderScheme;
const std::pair<S, std::string_view> kSchemes[] = {
    {S::ForwardEuler, "forward-euler"},
    {S::SymplecticEuler, "symplectic-euler"},
    {S::StaggeredSymplecticEuler, "staggered-symplectic-euler"},
    {S::CommonExplicit, "common-explicit"},
    {S::RK3, "rk3"},
    {S::RK4, "rk4"},
    {S::BackwardEuler, "backward-euler"},
    {S::Trapezoidal, "trapezoidal"},
    {S::ImplicitCompromise, "implicit-compromise"},
    {S::CentralDifferencing, "central-differencing"},
    {S::StaggeredImplicitExplicit, "staggered-implicit-explicit"},
    {S::Newmark, "newmark"},
};

}  // namespace

std::optional<NewmarkParameters> SecondOrderMethod::newmarkForm() const
{
    switch (scheme) {
        case S::CommonExplicit:
            return NewmarkParameters{0.0, 0.0};
        case S::Trapezoidal:
            return NewmarkParameters{0.25, 0.5};
        case S::CentralDifferencing:
            return NewmarkParameters{0.0, 0.5};
        case S::Newmark:
            return newmark;
        default:
            return std::nullopt;
    }
}

bool SecondOrderMethod::staggered() const
{
    return scheme == S::StaggeredSymplecticEuler || scheme == S::StaggeredImplicitExplicit;
}

bool SecondOrderMethod::implicit() const
{
    if (auto form = newmarkForm()) return form->gamma != 0.0 || form->beta != 0.0;
    return scheme == S::BackwardEuler || scheme == S::ImplicitCompromise || scheme == S::StaggeredImplicitExplicit;
}

bool SecondOrderMethod::positionImplicit() const
{
    if (auto form = newmarkForm()) return form->beta != 0.0;
    return scheme == S::BackwardEuler || scheme == S::ImplicitCompromise;
}

std::string_view secondOrderSchemeName(SecondOrderScheme scheme) { return nameOf<S>(kSchemes, scheme); }

std::optional<SecondOrderScheme> secondOrderSchemeFromName(std::string_view name)
{
    return valueNamed<S>(kSchemes, name);
}

std::vector<std::string> secondOrderSchemeNames() { return namesOf<S>(kSchemes); }

const std::vector<SecondOrderScheme>& allSecondOrderSchemes()
{
    static const std::vector<SecondOrderScheme> all = [] {
        std::vector<SecondOrderScheme> v;
        for (const auto& [s, n] : kSchemes) v.push_back(s);
        return v;
    }();
    return all;
}

}  // namespace windfx
