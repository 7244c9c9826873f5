// Layouts in code (docs/model.md §1.2): validation and its messages, which
// quote ids as JSON without nlohmann_json (the core may not use it). The
// quoting is checked byte for byte against nlohmann_json itself, the library
// hrc::io writes files with.

#include "hrc/error.hpp"
#include "hrc/impl/util.hpp"
#include "hrc/layout.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <random>
#include <string>

using namespace hrc;

namespace {

std::string nlohmann_quote(const std::string& s, bool ensure_ascii) {
    return nlohmann::json(s).dump(-1, ' ', ensure_ascii, nlohmann::json::error_handler_t::replace);
}

/// Bytes that exercise the UTF-8 decoder: ASCII, escapes, control bytes,
/// lead and continuation bytes, overlong and surrogate starts, 4-byte forms.
std::string random_bytes(std::mt19937_64& rng) {
    static const unsigned char alphabet[] = {'a',  '"',  '\\', '\n', '\t', 0x00, 0x01, 0x1f, 0x7f, 0x80, 0xbf,
                                             0xc0, 0xc2, 0xdf, 0xe0, 0xed, 0xef, 0xf0, 0xf4, 0xf5, 0xff, 0xa0,
                                             0x9f, 0x8f, 0x90, 0xbd, 0xbb};
    std::uniform_int_distribution<std::size_t> length(0, 12), pick(0, sizeof alphabet - 1);
    std::string s(length(rng), ' ');
    for (char& c : s) c = static_cast<char>(alphabet[pick(rng)]);
    return s;
}

Layout two_tasks() {
    Layout l;
    l.tasks = {{"a", TaskKind::single, {1, 1}}, {"b", TaskKind::joint, {2, 2}}};
    return l;
}

}  // namespace

TEST_CASE("json_quote writes what nlohmann_json writes", "[layout]") {
    for (const std::string s : {"", "plain", "q\"uote\\", "tab\tnl\n\x01", "caf\xc3\xa9", "\xf0\x9f\x98\x80 smile",
                                "bad \xff byte", "cut \xe2\x82", "\xe2\x82 cut then ok", "\xed\xa0\x80 surrogate",
                                "\xc0\xaf overlong", "\x7f del"}) {
        for (bool ascii : {true, false}) {
            INFO("text " << quoted_excerpt(s) << " ensure_ascii " << ascii);
            CHECK(detail::json_quote(s, ascii) == nlohmann_quote(s, ascii));
        }
    }
    std::mt19937_64 rng(test::property_seed);
    for (int c = 0; c < 20 * test::property_cases; ++c) {
        const std::string s = random_bytes(rng);
        for (bool ascii : {true, false}) {
            const std::string ours = detail::json_quote(s, ascii), theirs = nlohmann_quote(s, ascii);
            if (ours != theirs) FAIL("text " << quoted_excerpt(s) << ": " << ours << " != " << theirs);
        }
    }
}

TEST_CASE("validate_layout names the culprit", "[layout]") {
    CHECK_NOTHROW(validate_layout(two_tasks()));
    Layout l = two_tasks();
    l.tasks[1].id = l.tasks[0].id;  // "a" (not assigned from a literal: GCC 12's false -Wrestrict, bug 105329)
    CHECK_THROWS_WITH(validate_layout(l, "f.json"), "f.json: tasks[1].id \"a\" is a duplicate");
    l = two_tasks();
    l.tasks[1].id = "caf\xc3\xa9";
    l.tasks[1].pos = l.tasks[0].pos;
    CHECK_THROWS_WITH(validate_layout(l),
                      "layout: tasks[1] \"caf\\u00e9\" at [1, 1] coincides with tasks[0] \"a\" (tasks must be at "
                      "least 1e-6 apart)");
    l = two_tasks();
    l.speed = 0;
    CHECK_THROWS_AS(validate_layout(l), InputError);
    l = two_tasks();
    l.tasks.clear();
    CHECK_THROWS_WITH(validate_layout(l), "layout: tasks is empty: a layout needs at least one task");
    CHECK(find_task(two_tasks(), "b") == 1);
    CHECK(find_task(two_tasks(), "c") == -1);
}

TEST_CASE("task_index finds ids and throws on an unknown one", "[layout]") {
    Layout l;
    l.name = "two";
    l.tasks = {{"a", TaskKind::single, {0, 0}}, {"b", TaskKind::joint, {1, 1}}};
    CHECK(task_index(l, "a") == 0);
    CHECK(task_index(l, "b") == 1);
    CHECK(find_task(l, "c") == -1);
    try {
        task_index(l, "c");
        FAIL("no exception");
    } catch (const InputError& e) {
        CHECK(std::string(e.what()) == "layout \"two\" has no task \"c\" (its tasks: \"a\", \"b\")");
    }
}
