#pragma once
// Helpers that several of hrc's implementation files share, for their error
// messages. Internal (namespace hrc::detail): not part of the API. Small and
// `inline` in both modes, so that each impl header can use them whether it is
// included header-only or compiled into hrc::hrc.

#include "hrc/error.hpp"
#include "hrc/text.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace hrc::detail {

inline bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

/// One name per value of an enum: the one table behind its to_string and its
/// parser (and the list in the parser's message), so that what is written
/// reads back and the two cannot drift apart. tests/test_enum_names.cpp
/// checks every value of every enum round-trips through its table.
template <class E>
struct EnumName {
    E value;
    std::string_view name;
};

/// `value`'s name; `fallback` for one not in `names` (cast from a bad int).
template <class E, std::size_t N>
constexpr std::string_view enum_name(const std::array<EnumName<E>, N>& names, E value,
                                     std::string_view fallback = "unknown") {
    for (const auto& n : names)
        if (n.value == value) return n.name;
    return fallback;
}

/// The value called `name`, if one is.
template <class E, std::size_t N>
constexpr std::optional<E> enum_value(const std::array<EnumName<E>, N>& names, std::string_view name) {
    for (const auto& n : names)
        if (n.name == name) return n.value;
    return std::nullopt;
}

/// "a, b, c": the names in table order, for a message that lists the choices;
/// `last` before the last name ("a, b or c" with " or ").
template <class E, std::size_t N>
std::string enum_names(const std::array<EnumName<E>, N>& names, std::string_view last = ", ") {
    std::string out;
    for (std::size_t i = 0; i < N; ++i) {
        if (i > 0) out += i + 1 == N ? last : std::string_view(", ");
        out += names[i].name;
    }
    return out;
}

/// The value called `text`, or ParameterError (parameter `parameter`, if
/// any) "WHAT \"TEXT\" is not one of a, b, c": the one shape of the
/// enums' parsers, their lists from the same table as their names.
template <class E, std::size_t N>
E parse_enum(const std::array<EnumName<E>, N>& names, std::string_view text, std::string_view what,
             std::string_view parameter = {}) {
    if (const auto value = enum_value(names, text)) return *value;
    throw ParameterError(std::string(parameter),
                         std::string(what) + " \"" + std::string(text) + "\" is not one of " + enum_names(names));
}

/// `s` as a JSON string literal, byte for byte what nlohmann::json's dump
/// writes (tests/test_layout.cpp compares the two): hrc/text.hpp's
/// json_quoted, the one home.
inline std::string json_quote(std::string_view s, bool ensure_ascii) {
    return json_quoted(s, ensure_ascii ? JsonText::ascii : JsonText::utf8);
}

}  // namespace hrc::detail
