#pragma once
// A fixed table of enum values and the names presets and the command line use for them.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace windfx {

template <class E>
using NamedValues = std::span<const std::pair<E, std::string_view>>;

template <class E>
std::string_view nameOf(NamedValues<E> table, E value)
{
    for (const auto& [v, name] : table)
        if (v == value) return name;
    return "unknown";
}

template <class E>
std::optional<E> valueNamed(NamedValues<E> table, std::string_view name)
{
    for (const auto& [v, n] : table)
        if (n == name) return v;
    return std::nullopt;
}

template <class E>
std::vector<std::string> namesOf(NamedValues<E> table)
{
    std::vector<std::string> names;
    for (const auto& entry : table) names.emplace_back(entry.second);
    return names;
}

}  // namespace windfx
