// hrc/text.hpp: numbers in messages, quoting of ids, FNV-1a, each against a
// reference (strtod, nlohmann::json, the published FNV test vectors).

#include "hrc/text.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

using namespace hrc;

TEST_CASE("number prints the shortest form that reads back exactly", "[text]") {
    CHECK(number(0.1) == "0.1");
    CHECK(number(0.1 + 0.2) == "0.30000000000000004");
    CHECK(number(5) == "5");
    CHECK(number(1e-6) == "1e-06");
    CHECK(number(-0.0) == "-0");
    CHECK(number(std::numeric_limits<double>::infinity()) == "inf");
    CHECK(number(-std::numeric_limits<double>::infinity()) == "-inf");
    std::mt19937_64 rng(test::property_seed);
    std::uniform_int_distribution<std::uint64_t> bits;
    for (int c = 0; c < 20 * test::property_cases; ++c) {
        double x;
        const std::uint64_t b = bits(rng);
        std::memcpy(&x, &b, sizeof x);
        if (!std::isfinite(x)) continue;
        const std::string s = number(x);
        INFO(s);
        CHECK(std::strtod(s.c_str(), nullptr) == x);
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", x);
        CHECK(s.size() <= std::string(buf).size());  // never longer than %.17g
    }
}

TEST_CASE("quoted and json_quoted", "[text]") {
    CHECK(double_quoted("a b") == "\"a b\"");
    CHECK(json_quoted("a\"b\\c\n") == "\"a\\\"b\\\\c\\n\"");
    CHECK(json_quoted("\x01") == "\"\\u0001\"");
    CHECK(json_quoted("caf\xC3\xA9") == "\"caf\xC3\xA9\"");
    CHECK(json_quoted("caf\xC3\xA9", JsonText::ascii) == "\"caf\\u00e9\"");
    CHECK(json_quoted("\xF0\x9F\x98\x80", JsonText::ascii) == "\"\\ud83d\\ude00\"");
    CHECK(json_quoted("a\xFF"
                      "b") ==
          "\"a\xEF\xBF\xBD"
          "b\"");  // invalid byte: U+FFFD
}

TEST_CASE("json_quoted writes what nlohmann::json writes, for any bytes", "[text]") {
    using nlohmann::json;
    std::mt19937_64 rng(test::property_seed);
    // Bytes biased towards the interesting ones: ASCII, control characters,
    // UTF-8 lead and continuation bytes, and the bytes no sequence uses.
    const std::string pool = std::string("aZ \"\\/\x01\x1f\x7f\n\t", 12) +
                             "\x80\xBF\xC0\xC1\xC2\xDF\xE0\xE1\xED\xEF\xF0\xF1\xF4\xF5\xFF\x9F\xA0\x8F\x90";
    std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1), length(0, 12);
    for (int c = 0; c < 200 * test::property_cases; ++c) {
        std::string s;
        for (std::size_t i = length(rng); i > 0; --i) s += pool[pick(rng)];
        INFO(json(s).dump(-1, ' ', true, json::error_handler_t::replace));
        CHECK(json_quoted(s) == json(s).dump(-1, ' ', false, json::error_handler_t::replace));
        CHECK(json_quoted(s, JsonText::ascii) == json(s).dump(-1, ' ', true, json::error_handler_t::replace));
    }
}

TEST_CASE("fnv1a matches the published 64-bit FNV-1a vectors", "[text]") {
    static_assert(fnv1a("") == 0xcbf29ce484222325ull);
    CHECK(fnv1a("a") == 0xaf63dc4c8601ec8cull);
    CHECK(fnv1a("foobar") == 0x85944171f73967e8ull);
    CHECK(fnv1a("bar", fnv1a("foo")) == fnv1a("foobar"));  // continues a hash
}
