#pragma once
// Helpers that several of hrc's implementation files share, for their error
// messages. Internal (namespace hrc::detail): not part of the API. Small and
// `inline` in both modes, so that each impl header can use them whether it is
// included header-only or compiled into hrc::hrc.

#include <Eigen/Core>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace hrc::detail {

/// "%.17g": enough digits to read back the same double, as messages print numbers.
inline std::string number_g17(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// The shortest text that reads back as `x` (std::to_chars), as CSV rows print numbers.
inline std::string number_shortest(double x) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

inline bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

/// `s` as a JSON string literal, byte for byte what nlohmann::json's
/// dump(-1, ' ', ensure_ascii, error_handler_t::replace) writes, so that the
/// core's messages read as before without nlohmann (tests/test_layout.cpp
/// compares the two): ", \ and control characters escaped (\b \t \n \f \r,
/// else \u00XX); with `ensure_ascii` every non-ASCII code point as \uXXXX
/// (UTF-16 surrogate pairs above U+FFFF); invalid UTF-8 replaced by U+FFFD.
/// The decoder is Bjoern Hoehrmann's DFA, the one nlohmann uses.
inline std::string json_quote(std::string_view s, bool ensure_ascii) {
    static constexpr std::array<std::uint8_t, 400> utf8d = {{
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  // 00..1F
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  // 20..3F
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  // 40..5F
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  // 60..7F
        1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9,  // 80..9F
        7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7,  // A0..BF
        8, 8, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2,  // C0..DF
        0xA, 0x3, 0x3, 0x3, 0x3, 0x3, 0x3, 0x3, 0x3, 0x3, 0x3, 0x3, 0x3, 0x4, 0x3, 0x3,                  // E0..EF
        0xB, 0x6, 0x6, 0x6, 0x5, 0x8, 0x8, 0x8, 0x8, 0x8, 0x8, 0x8, 0x8, 0x8, 0x8, 0x8,                  // F0..FF
        0x0, 0x1, 0x2, 0x3, 0x5, 0x8, 0x7, 0x1, 0x1, 0x1, 0x4, 0x6, 0x1, 0x1, 0x1, 0x1,                  // s0..s0
        1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 1, 1, 1, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1, 1,  // s1..s2
        1, 2, 1, 1, 1, 1, 1, 2, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1,  // s3..s4
        1, 2, 1, 1, 1, 1, 1, 1, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 3, 1, 3, 1, 1, 1, 1, 1, 1,  // s5..s6
        1, 3, 1, 1, 1, 1, 1, 3, 1, 3, 1, 1, 1, 1, 1, 1, 1, 3, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,  // s7..s8
    }};
    constexpr std::uint8_t accept = 0, reject = 1;
    const char* const replacement = ensure_ascii ? "\\ufffd" : "\xEF\xBF\xBD";
    std::string out = "\"";
    std::uint32_t codepoint = 0;
    std::uint8_t state = accept;
    std::size_t after_last_accept = out.size();  // out's size after the last complete code point
    std::size_t pending = 0;                     // bytes of an incomplete code point read so far
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto byte = static_cast<std::uint8_t>(s[i]);
        const std::uint8_t type = utf8d[byte];
        codepoint = state != accept ? (byte & 0x3fu) | (codepoint << 6u) : (0xFFu >> type) & byte;
        state = utf8d[256u + state * 16u + type];
        if (state == accept) {
            switch (codepoint) {
            case 0x08: out += "\\b"; break;
            case 0x09: out += "\\t"; break;
            case 0x0A: out += "\\n"; break;
            case 0x0C: out += "\\f"; break;
            case 0x0D: out += "\\r"; break;
            case 0x22: out += "\\\""; break;
            case 0x5C: out += "\\\\"; break;
            default:
                if (codepoint <= 0x1F || (ensure_ascii && codepoint >= 0x7F)) {
                    char buf[13];
                    if (codepoint <= 0xFFFF)
                        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(codepoint));
                    else
                        std::snprintf(
                            buf, sizeof buf, "\\u%04x\\u%04x",
                            static_cast<unsigned>(static_cast<std::uint16_t>(0xD7C0u + (codepoint >> 10u))),
                            static_cast<unsigned>(static_cast<std::uint16_t>(0xDC00u + (codepoint & 0x3FFu))));
                    out += buf;
                } else {
                    out += s[i];
                }
            }
            after_last_accept = out.size();
            pending = 0;
        } else if (state == reject) {
            // The byte may start a valid sequence of its own: read it again
            // unless it is the first byte of the bad sequence.
            if (pending > 0) --i;
            out.resize(after_last_accept);
            out += replacement;
            after_last_accept = out.size();
            pending = 0;
            state = accept;
        } else {
            if (!ensure_ascii) out += s[i];
            ++pending;
        }
    }
    if (state != accept) {  // the text ends inside a code point
        out.resize(after_last_accept);
        out += replacement;
    }
    return out + "\"";
}

}  // namespace hrc::detail
