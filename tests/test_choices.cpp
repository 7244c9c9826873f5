// The choices CSV (docs/fitting.md): round trips, RFC 4180 quoting, line ends
// and BOM, and errors that name the line and the column of the culprit.

#include "hrc/io/choices.hpp"
#include "hrc/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>

using namespace hrc;
using Catch::Matchers::Contains;

namespace {

const std::string header =
    "participant,condition,robot,layout,seed,decision,t,human_x,human_y,remaining,robot_target,robot_target_visible,"
    "chosen";

std::vector<ChoiceRecord> read(const std::string& text) {
    std::istringstream in(text);
    return read_choices(in, "c.csv");
}

/// The message of the InputError that reading `text` throws ("" if none).
std::string error_of(const std::string& text) {
    try {
        read(text);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

ChoiceRecord sample() {
    ChoiceRecord r;
    r.participant = 7;
    r.condition = "bayesian";
    r.robot = "reactive";
    r.layout = "grid";
    r.seed = 18446744073709551615ull;  // trial seeds use all 64 bits
    r.decision = 2;
    r.t = 0.1 + 0.2;                     // 0.30000000000000004: needs all 17 digits
    r.human = Eigen::Vector2d(1.0 / 3.0, -2.5e-300);
    r.remaining = {"s1", "s3", "j1"};
    r.robot_target = "s3";
    r.robot_target_visible = true;
    r.chosen = "j1";
    return r;
}

}  // namespace

TEST_CASE("choices: header and a row are written exactly", "[choices]") {
    std::ostringstream out;
    write_choices_header(out);
    write_choice_row(out, sample());
    CHECK(out.str() == header + "\n" +
                           "7,bayesian,reactive,grid,18446744073709551615,2,0.30000000000000004,0.3333333333333333,"
                           "-2.5e-300,s1;s3;j1,s3,1,j1\n");
}

TEST_CASE("choices: write then read gives the same records, positions exact", "[choices]") {
    ChoiceRecord a = sample();
    ChoiceRecord b = sample();
    b.condition = "";  // hrc simulate has none
    b.robot = "my, \"odd\" robot";
    b.layout = " spaced ";
    b.remaining = {"x,1", "y\"2"};
    b.robot_target = "";
    b.robot_target_visible = false;
    b.chosen = "y\"2";
    b.t = 12.5;
    std::ostringstream out;
    write_choices_header(out);
    write_choice_row(out, a);
    write_choice_row(out, b);
    const auto got = read(out.str());
    REQUIRE(got.size() == 2);
    for (int i = 0; i < 2; ++i) {
        const ChoiceRecord& want = i == 0 ? a : b;
        const ChoiceRecord& r = got[static_cast<std::size_t>(i)];
        CHECK(r.participant == want.participant);
        CHECK(r.condition == want.condition);
        CHECK(r.robot == want.robot);
        CHECK(r.layout == want.layout);
        CHECK(r.seed == want.seed);
        CHECK(r.decision == want.decision);
        CHECK(r.t == want.t);
        CHECK(r.human == want.human);
        CHECK(r.remaining == want.remaining);
        CHECK(r.robot_target == want.robot_target);
        CHECK(r.robot_target_visible == want.robot_target_visible);
        CHECK(r.chosen == want.chosen);
        CHECK(r.line == i + 2);
    }
}

TEST_CASE("choices: the writer refuses ids that the format cannot hold", "[choices]") {
    std::ostringstream out;
    ChoiceRecord r = sample();
    r.remaining = {"a;b", "c"};
    CHECK_THROWS_WITH(write_choice_row(out, r), Contains("\"a;b\"") && Contains("';'"));
    r = sample();
    r.t = std::nan("");
    CHECK_THROWS_AS(write_choice_row(out, r), InputError);
    r = sample();
    r.remaining.clear();
    CHECK_THROWS_AS(write_choice_row(out, r), InputError);
}

TEST_CASE("choices: RFC 4180 quoting, CRLF, a BOM and blank lines are accepted", "[choices]") {
    const std::string text = "\xEF\xBB\xBF" + header +
                             "\r\n"
                             "\"1\",\"\",fixed,\"gr\"\"id\",5,0,0,1,2,\"a;b\",\"\",0,\"b\"\r\n"
                             "\r\n"
                             "2,\"multi\nline\",fixed,grid,5,1,1e-3,+1,2,a,a,1,a";  // no final line end
    const auto got = read(text);
    REQUIRE(got.size() == 2);
    CHECK(got[0].participant == 1);
    CHECK(got[0].condition.empty());
    CHECK(got[0].layout == "gr\"id");
    CHECK(got[0].remaining == std::vector<std::string>{"a", "b"});
    CHECK(got[0].chosen == "b");
    CHECK(got[0].line == 2);
    CHECK(got[1].condition == "multi\nline");
    CHECK(got[1].line == 4);
    CHECK(got[1].t == 1e-3);
    CHECK(got[1].human.x() == 1);
    CHECK(got[1].robot_target_visible);
}

TEST_CASE("choices: malformed input is an error naming the line and the column", "[choices]") {
    const std::string ok = "1,c,fixed,grid,5,0,0,1,2,a;b,a,1,b";
    const auto row = [&](const std::string& r) { return header + "\n" + ok + "\n" + r + "\n"; };
    CHECK_THAT(error_of(""), Contains("c.csv: empty"));
    CHECK_THAT(error_of("participant,condition\n"), Contains("c.csv:1: column 3") && Contains("expected exactly"));
    CHECK_THAT(error_of(header + ",extra\n"), Contains("c.csv:1: column 14"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,2,a;b,a,1")), Contains("c.csv:3: column 13") &&
                                                                      Contains("expected 13 fields"));
    CHECK_THAT(error_of(row("x,c,fixed,grid,5,0,0,1,2,a;b,a,1,b")),
               Contains("c.csv:3: column 1 (participant): \"x\" is not an integer"));
    CHECK_THAT(error_of(row("1,c,,grid,5,0,0,1,2,a;b,a,1,b")), Contains("c.csv:3: column 3 (robot): is empty"));
    CHECK_THAT(error_of(row("1,c,fixed,,5,0,0,1,2,a;b,a,1,b")), Contains("column 4 (layout): is empty"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,-5,0,0,1,2,a;b,a,1,b")), Contains("column 5 (seed):"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,18446744073709551616,0,0,1,2,a;b,a,1,b")),
               Contains("column 5 (seed):"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,-1,0,1,2,a;b,a,1,b")), Contains("column 6 (decision):"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,abc,1,2,a;b,a,1,b")),
               Contains("c.csv:3: column 7 (t): \"abc\" is not a number"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,-1,1,2,a;b,a,1,b")), Contains("column 7 (t): \"-1\" is negative"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,inf,2,a;b,a,1,b")), Contains("column 8 (human_x):"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,1e999,a;b,a,1,b")),
               Contains("column 9 (human_y): \"1e999\" is not finite"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1, 2,a;b,a,1,b")), Contains("column 9 (human_y):"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,2,a;;b,a,1,b")), Contains("column 10 (remaining):") &&
                                                                        Contains("empty task id"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,2,a;b;a,a,1,b")), Contains("column 10") && Contains("twice"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,2,,a,1,b")), Contains("column 10 (remaining): is empty"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,2,a;b,a,yes,b")), Contains("column 12 (robot_target_visible):"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,2,a;b,,1,b")), Contains("column 12") &&
                                                                      Contains("robot_target is empty"));
    CHECK_THAT(error_of(row("1,c,fixed,grid,5,0,0,1,2,a;b,a,1,c")),
               Contains("c.csv:3: column 13 (chosen): \"c\" is not one of the remaining tasks"));
    // RFC 4180 syntax.
    CHECK_THAT(error_of(row("1,c\"x,fixed,grid,5,0,0,1,2,a;b,a,1,b")),
               Contains("c.csv:3: column 2: a quote inside an unquoted field"));
    CHECK_THAT(error_of(row("1,\"c\"x,fixed,grid,5,0,0,1,2,a;b,a,1,b")),
               Contains("c.csv:3: column 2: unexpected \"x\" after a closing quote"));
    CHECK_THAT(error_of(header + "\n" + ok + "\n1,\"open\n\n"), Contains("c.csv:3: column 2: a quoted field") &&
                                                                     Contains("not closed"));
    CHECK_THAT(error_of(header + "\r" + ok), Contains("c.csv:1: a carriage return"));
    // A field spanning lines: the error names the line the field starts on.
    CHECK_THAT(error_of(header + "\n1,\"two\nlines\",fixed,grid,5,0,0,1,2,a;b,a,1,q\n"),
               Contains("c.csv:3: column 13 (chosen):"));
}

TEST_CASE("choices: hrc study export's response_ms column is read, checked and left out", "[choices]") {
    const std::string row = "1,oracle,fixed,two,11,0,0,0,0,n;f,,0,f";
    const auto plain = read(header + "\n" + row + "\n");
    const auto timed = read(header + ",response_ms\n" + row + ",1234.5\n" + row + ",\n");
    REQUIRE(timed.size() == 2);
    CHECK(timed[0].chosen == plain[0].chosen);
    CHECK(timed[1].remaining == plain[0].remaining);
    CHECK_THAT(error_of(header + ",response_ms\n" + row + ",soon\n"),
               Contains("c.csv:2: column 14 (response_ms)") && Contains("\"soon\" is not a number of milliseconds"));
    CHECK_THAT(error_of(header + ",response_ms\n" + row + ",-1\n"), Contains("column 14 (response_ms)"));
    CHECK_THAT(error_of(header + ",response_ms\n" + row + "\n"), Contains("expected 14 fields"));
    // Another extra column is still refused.
    CHECK_THAT(error_of(header + ",mood\n" + row + ",1\n"), Contains("\"mood\" where the line ends belongs"));
}
