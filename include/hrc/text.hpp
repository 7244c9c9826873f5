#pragma once
// Small text helpers shared by the library's messages and files: numbers in
// error messages and CSV cells, quoting of ids, and the FNV-1a hash of names
// and rows. One home for each, so that every message prints a value the same
// way.

#include "hrc/error.hpp"
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

namespace hrc {

/// `x` in the shortest form that reads back to the same double ("0.1",
/// "1e-06", "inf", "nan", "-0"): what error messages and the trial CSV print.
inline std::string number(double x) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

/// `number(x)`, but -0 written as 0: the cells of the trajectory, belief and
/// choices CSV (and their messages). Two forms because the files shipped so:
/// the trial CSV has always kept the sign of a zero, these never did.
inline std::string format_number(double x) { return number(x == 0 ? 0.0 : x); }

/// `s` between double quotes, as is (a CSV header cell, a name in a message
/// that cannot hold line breaks). Not `quoted`: argument-dependent lookup would
/// pick std::quoted for a std::string.
inline std::string double_quoted(std::string_view s) {
    std::string q;  // not "\"" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
    q.reserve(s.size() + 2);
    q += '"';
    q += s;
    q += '"';
    return q;
}

/// How json_quoted writes characters beyond ASCII.
enum class JsonText {
    utf8,   ///< as UTF-8
    ascii,  ///< as \uXXXX escapes (surrogate pairs beyond the BMP)
};

/// `s` as a JSON string literal, for ids in one-line messages: arbitrary bytes
/// (a command-line id need not be UTF-8) stay one readable line. Quotes,
/// backslashes and control characters are escaped; each maximal invalid UTF-8
/// sequence becomes U+FFFD. The same text as nlohmann::json's dump with
/// error_handler_t::replace (ensure_ascii for JsonText::ascii).
inline std::string json_quoted(std::string_view s, JsonText text = JsonText::utf8) {
    static constexpr char hex[] = "0123456789abcdef";
    std::string out = "\"";
    auto escape = [&](std::uint32_t u) {
        out += "\\u";
        for (int shift = 12; shift >= 0; shift -= 4) out += hex[(u >> shift) & 15];
    };
    auto put = [&](std::uint32_t cp, std::string_view bytes) {
        switch (cp) {
            case '"': out += "\\\""; return;
            case '\\': out += "\\\\"; return;
            case '\b': out += "\\b"; return;
            case '\f': out += "\\f"; return;
            case '\n': out += "\\n"; return;
            case '\r': out += "\\r"; return;
            case '\t': out += "\\t"; return;
            default: break;
        }
        if (cp < 0x20 || (text == JsonText::ascii && cp >= 0x7f)) {
            if (cp <= 0xffff) {
                escape(cp);
            } else {
                escape(0xd800 + ((cp - 0x10000) >> 10));
                escape(0xdc00 + ((cp - 0x10000) & 0x3ff));
            }
        } else {
            out += bytes;
        }
    };
    constexpr std::uint32_t replacement = 0xfffd;
    constexpr std::string_view replacement_utf8 = "\xEF\xBF\xBD";
    std::size_t i = 0;
    while (i < s.size()) {
        const auto b0 = static_cast<unsigned char>(s[i]);
        // The length of the sequence b0 starts and the range of its second byte
        // (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF).
        std::size_t len = 0;
        unsigned char lo = 0x80, hi = 0xbf;
        if (b0 < 0x80)
            len = 1;
        else if (b0 >= 0xc2 && b0 <= 0xdf)
            len = 2;
        else if (b0 == 0xe0)
            len = 3, lo = 0xa0;
        else if (b0 == 0xed)
            len = 3, hi = 0x9f;
        else if (b0 >= 0xe1 && b0 <= 0xef)
            len = 3;
        else if (b0 == 0xf0)
            len = 4, lo = 0x90;
        else if (b0 == 0xf4)
            len = 4, hi = 0x8f;
        else if (b0 >= 0xf1 && b0 <= 0xf3)
            len = 4;
        if (len == 0) {  // a byte no sequence starts with
            put(replacement, replacement_utf8);
            ++i;
            continue;
        }
        std::uint32_t cp = len == 1 ? b0 : len == 2 ? (b0 & 0x1fu) : len == 3 ? (b0 & 0x0fu) : (b0 & 0x07u);
        std::size_t k = 1;
        for (; k < len && i + k < s.size(); ++k) {
            const auto b = static_cast<unsigned char>(s[i + k]);
            if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xbf)) break;
            cp = (cp << 6) | (b & 0x3fu);
        }
        if (k < len) {  // cut short: one U+FFFD for the valid prefix, the next byte starts afresh
            put(replacement, replacement_utf8);
            i += k;
            continue;
        }
        put(cp, s.substr(i, len));
        i += len;
    }
    return out + "\"";
}

/// FNV-1a, 64 bits: a stable hash of names and rows (seeds, file checksums)
/// that does not change between compilers or runs, unlike std::hash.
inline constexpr std::uint64_t fnv1a_offset = 0xcbf29ce484222325ull;
inline constexpr std::uint64_t fnv1a_prime = 0x100000001b3ull;
/// Continues hash `h` with the bytes of `s`.
inline constexpr std::uint64_t fnv1a(std::string_view s, std::uint64_t h = fnv1a_offset) {
    for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * fnv1a_prime;
    return h;
}

}  // namespace hrc
