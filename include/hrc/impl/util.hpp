#pragma once
// Helpers that several of hrc's implementation files share, for their error
// messages. Internal (namespace hrc::detail): not part of the API. Small and
// `inline` in both modes, so that each impl header can use them whether it is
// included header-only or compiled into hrc::hrc.

#include "hrc/text.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

namespace hrc::detail {

inline bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

/// `s` as a JSON string literal, byte for byte what nlohmann::json's dump
/// writes (tests/test_layout.cpp compares the two): hrc/text.hpp's
/// json_quoted, the one home.
inline std::string json_quote(std::string_view s, bool ensure_ascii) {
    return json_quoted(s, ensure_ascii ? JsonText::ascii : JsonText::utf8);
}

}  // namespace hrc::detail
