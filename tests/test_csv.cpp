// The RFC 4180 CSV reader (hrc/io/csv.hpp) and the readers built on it: the
// trajectory CSV, the experiment rows of merge/resume, the run settings.
// Checked against hand-written RFC 4180 cases (R's write.csv, CRLF, a BOM,
// quoted line breaks), a brute-force round-trip over random fields, and the
// seed bound that keeps seeds exact in R, pandas and jq.

#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/random.hpp"
#include "hrc/io/merge.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/summary.hpp"
#include "hrc/io/trial_files.hpp"
#include "hrc/io/trajectory_csv.hpp"
#include "hrc/io/trial_csv.hpp"

#include <catch2/catch.hpp>

#include <optional>
#include <random>
#include <string>
#include <vector>

using namespace hrc;

namespace {

struct Seen {
    std::vector<std::vector<std::string>> fields;
    std::vector<std::size_t> lines;
    std::vector<std::string> raw;
    std::vector<bool> terminated;
};

Seen read_all(std::string_view text, CsvOptions options = {}) {
    Seen s;
    read_csv(
        text, "t.csv",
        [&](const CsvRecord& r) {
            s.fields.push_back(r.fields);
            s.lines.push_back(r.line);
            s.raw.emplace_back(r.raw);
            s.terminated.push_back(r.terminated);
        },
        options);
    return s;
}

using Fields = std::vector<std::string>;

}  // namespace

TEST_CASE("csv: plain records, LF and CRLF, blank lines, a last line without a break", "[csv]") {
    const Seen s = read_all("a,b,c\r\n1,,3\n\n4,5,6");
    REQUIRE(s.fields.size() == 3);
    CHECK(s.fields[0] == Fields{"a", "b", "c"});
    CHECK(s.fields[1] == Fields{"1", "", "3"});
    CHECK(s.fields[2] == Fields{"4", "5", "6"});
    CHECK(s.lines == std::vector<std::size_t>{1, 2, 4});
    CHECK(s.raw[0] == "a,b,c");  // without the CRLF
    CHECK(s.terminated == std::vector<bool>{true, true, false});
    // A trailing comma is a last empty field.
    CHECK(read_all("a,\n").fields[0] == Fields{"a", ""});
    CHECK(read_all("a,").fields[0] == Fields{"a", ""});
    CHECK(read_all("").fields.empty());
}

TEST_CASE("csv: quotes as R's write.csv and RFC 4180 write them", "[csv]") {
    const Seen s =
        read_all("\"\",\"t\",\"x\"\r\n\"1\",\"a,b\",\"say \"\"hi\"\"\"\r\n\"2\",\"two\nlines\",\"\"\r\n3,x,y\n");
    REQUIRE(s.fields.size() == 4);
    CHECK(s.fields[0] == Fields{"", "t", "x"});
    CHECK(s.fields[1] == Fields{"1", "a,b", "say \"hi\""});
    CHECK(s.fields[2] == Fields{"2", "two\nlines", ""});
    CHECK(s.lines == std::vector<std::size_t>{1, 2, 3, 5});  // the quoted line break counts
    CHECK(s.raw[1] == "\"1\",\"a,b\",\"say \"\"hi\"\"\"");
}

TEST_CASE("csv: a UTF-8 BOM is skipped, only at the start", "[csv]") {
    const Seen s = read_all("\xEF\xBB\xBFt,x\n1,2\n");
    CHECK(s.fields[0] == Fields{"t", "x"});
    CHECK(read_all("t\n\xEF\xBB\xBFx\n").fields[1] == Fields{"\xEF\xBB\xBFx"});
}

TEST_CASE("csv: malformed quoting is an error naming the line", "[csv]") {
    CHECK_THROWS_WITH(read_all("a,b\nx,y\"z\n"), Catch::Contains("t.csv:2: a quote inside the unquoted field"));
    CHECK_THROWS_WITH(read_all("a\n\"x\"y\n"), Catch::Contains("t.csv:2: text \"y\" after a closing quote"));
    CHECK_THROWS_WITH(read_all("a\n\"open\nstill\n"), Catch::Contains("t.csv:2: a quoted field is not closed"));
    CHECK(read_all("\"x\"\r").fields[0] == Fields{"x"});  // a CR at the very end ends the line
}

TEST_CASE("csv: a torn quoted last record is reported, not an error, when allowed", "[csv]") {
    CsvOptions options;
    options.allow_torn_end = true;
    const Seen s = read_all("a,b\n1,\"cut", options);
    REQUIRE(s.fields.size() == 2);
    CHECK(s.fields[1] == Fields{"1", "cut"});
    CHECK_FALSE(s.terminated[1]);
}

TEST_CASE("csv: csv_quote then the reader gives the fields back (random fields)", "[csv]") {
    std::mt19937_64 rng(2016);
    const std::string alphabet = "ab,\"\r\n \xEF\xBB\xBF";
    for (int trial = 0; trial < 2000; ++trial) {
        Fields fields(1 + rng() % 4);
        for (auto& f : fields)
            for (std::size_t n = rng() % 6; n > 0; --n) f += alphabet[rng() % alphabet.size()];
        std::string line;
        for (std::size_t i = 0; i < fields.size(); ++i) {
            if (i > 0) line += ',';
            line += csv_quote(fields[i]);
        }
        INFO(line);
        CHECK(split_csv_record(line) == fields);
    }
    CHECK(csv_quote("plain") == "plain");
    CHECK(csv_quote("a,b") == "\"a,b\"");
    CHECK(csv_quote("q\"") == "\"q\"\"\"");
}

TEST_CASE("csv: the two quoting rules differ only at a BOM and at edge spaces", "[csv]") {
    for (std::string_view f : {"plain", "a,b", "q\"", "two\nlines", "cr\r", ""})
        CHECK(csv_quote(f, CsvQuoting::bom) == csv_quote(f, CsvQuoting::edge_spaces));
    CHECK(csv_quote("\xEF\xBB\xBFx") == "\"\xEF\xBB\xBFx\"");
    CHECK(csv_quote("\xEF\xBB\xBFx", CsvQuoting::edge_spaces) == "\xEF\xBB\xBFx");
    CHECK(csv_quote(" x") == " x");
    CHECK(csv_quote(" x", CsvQuoting::edge_spaces) == "\" x\"");
    CHECK(csv_quote("x ", CsvQuoting::edge_spaces) == "\"x \"");
}

TEST_CASE("csv: syntax errors name the line and the field; each field's line", "[csv]") {
    const auto error_of = [](std::string_view text, CsvOptions options = {}) -> std::optional<CsvSyntaxError> {
        try {
            read_csv(text, "t.csv", [](const CsvRecord&) {}, options);
        } catch (const CsvSyntaxError& e) {
            return e;
        }
        return std::nullopt;
    };
    using Kind = CsvSyntaxError::Kind;
    auto e = error_of("a,b\nc,d\"x\n");
    REQUIRE(e);
    CHECK((e->kind == Kind::quote_in_unquoted_field && e->line == 2 && e->column == 2 && e->text == "d"));
    e = error_of("a,\"b\nb\"x,c\n");
    REQUIRE(e);
    CHECK((e->kind == Kind::text_after_closing_quote && e->line == 2 && e->column == 2 && e->text == "x,c"));
    e = error_of("a\n\"b\n");
    REQUIRE(e);
    CHECK((e->kind == Kind::unclosed_quote && e->line == 2 && e->column == 1));
    // A lone CR is text of its field, or an error with strict_line_ends.
    CHECK_FALSE(error_of("a\rb,c\n"));
    CsvOptions strict;
    strict.strict_line_ends = true;
    CHECK_FALSE(error_of("a,b\r\nc,d\r\n", strict));
    for (std::string_view text : {"a\rb,c\n", "a,\"b\"\rc\n", "a,b\r"}) {
        e = error_of(text, strict);
        REQUIRE(e);
        CHECK((e->kind == Kind::lone_carriage_return && e->line == 1));
        CHECK_THAT(e->what(), Catch::Matchers::Contains("t.csv:1: a carriage return"));
    }

    std::vector<std::vector<std::size_t>> lines;
    read_csv("a,\"two\nlines\",b\nc\n", "t.csv", [&](const CsvRecord& r) { lines.push_back(r.field_lines); });
    CHECK(lines == std::vector<std::vector<std::size_t>>{{1, 1, 2}, {3}});
    CHECK(std::string(csv_field_error("t.csv", 3, 2, "x", "bad").what()) == "t.csv:3: column 2 (x): bad");
    CHECK(std::string(csv_field_error("t.csv", 3, 2, "", "bad").what()) == "t.csv:3: column 2: bad");
}

TEST_CASE("csv: the trajectory reader reads R's write.csv output, CRLF and a BOM", "[csv]") {
    const Trajectory plain = parse_trajectory_csv(std::string_view("t,x,y\n0,1,2\n0.5,1.5,2\n"), "plain");
    for (const char* text :
         {"\"t\",\"x\",\"y\"\r\n\"0\",1,2\r\n0.5,\"1.5\",2\r\n", "\xEF\xBB\xBFt,x,y\n0,1,2\n0.5,1.5,2",
          "\"\",\"t\",\"x\",\"y\"\n\"1\",0,1,2\n\"2\",0.5,1.5,2\n"}) {
        INFO(text);
        const Trajectory t = parse_trajectory_csv(std::string_view(text), "r");
        REQUIRE(t.size() == plain.size());
        for (std::size_t i = 0; i < t.size(); ++i) {
            CHECK(t[i].t == plain[i].t);
            CHECK(t[i].pos == plain[i].pos);
        }
    }
    CHECK_THROWS_WITH(parse_trajectory_csv(std::string_view("t,x,y\n0,\"1,2\n"), "q.csv"),
                      Catch::Contains("q.csv:2: a quoted field is not closed"));
    // Binary bytes in a message are escaped, not echoed.
    try {
        parse_trajectory_csv(std::string_view("\x01\x02\xff,x\n"), "bin");
        FAIL("no error");
    } catch (const InputError& e) {
        const std::string what = e.what();
        CHECK(what.find('\x01') == std::string::npos);
        CHECK(what.find("\\x01\\x02\\xff") != std::string::npos);
    }
}

TEST_CASE("csv: trial rows for merge and resume", "[csv]") {
    const std::string header = csv_header(false);
    const std::string text = header + "\r\n0,oracle,fixed,\"a,b\",7,1.05,0.35,inf,18.5,3,1,2,0,1,1,1,4,,,ok\r\n1,oracle,fixed,c,8,1";
    const TrialCsv csv = parse_trial_csv(text, "t.csv");
    CHECK(csv.header == header);
    REQUIRE(csv.rows.size() == 1);
    CHECK(csv.rows[0] == "0,oracle,fixed,\"a,b\",7,1.05,0.35,inf,18.5,3,1,2,0,1,1,1,4,,,ok");
    CHECK(csv.lines[0] == 2);
    CHECK(csv.torn);
    CHECK(trial_key(csv.rows[0]) == "0,oracle,fixed,\"a,b\"");
    TrialSpec spec;
    spec.participant = 0;
    spec.condition = "oracle";
    spec.robot = RobotKind::fixed;
    CHECK(trial_key(spec, "a,b") == trial_key(csv.rows[0]));
    CHECK_THROWS_WITH(parse_trial_csv(header + "\n1,2\n", "t.csv"),
                      Catch::Contains("t.csv:2: 2 fields, the header has 20"));
    // A file of an older hrc (no beta_choice, ... columns) is refused with what differs.
    const std::string old =
        "participant,condition,robot,layout,seed,completion_time,robot_single,human_single,both_single,contested,"
        "replans,error_rate,status";
    CHECK_THROWS_WITH(check_trial_header(old, header, "old.csv"),
                      Catch::Contains("old.csv: its header differs") &&
                          Catch::Contains("column 6 is \"completion_time\", expected \"beta_choice\""));
    CHECK_NOTHROW(check_trial_header(header, header, "t.csv"));
}

TEST_CASE("csv: the summary reads its columns by the header's names", "[csv]") {
    // Two ok fixed trials (3 and 5 s; 1 and 2 uncontested robot tasks; 1 of
    // 4 and 1 of 4 single tasks contested) and one failed, under a header
    // whose columns are in another order than csv_header's.
    const std::string header = "status,robot,contested,single_tasks,robot_uncontested,completion_time,error_rate,layout";
    const std::vector<std::string> rows = {"ok,fixed,1,4,1,3,,\"a,b\"", "ok,fixed,1,4,2,5,,c", "failed,fixed,0,4,0,1000,,c"};
    const std::string table = summary_table(header, rows);
    CHECK_THAT(table, Catch::Contains("fixed") && Catch::Contains("      3       1") &&
                          Catch::Contains("4.000 +/- 1.960") && Catch::Contains("1.500") && Catch::Contains("25.0%"));
    // Huge counts are clamped rather than overflowing the sums.
    CHECK_NOTHROW(summary_table(header, {"ok,fixed,99999999999999999999,1,99999999999999999999,1,,a"}));
    CHECK_THROWS_WITH(summary_table("robot,status", rows), Catch::Contains("no column completion_time"));
}

TEST_CASE("csv: run settings, their difference, the rows checksum", "[csv]") {
    CHECK(settings_difference(R"({"a":1,"b":{"c":[1,2]}})", R"({"a":1,"b":{"c":[1,2]}})").empty());
    CHECK(settings_difference(R"({"seed":5,"x":1})", R"({"seed":6,"x":1})") == "seed: 5 in the file, 6 now");
    CHECK(settings_difference(R"({"h":{"model":"optimal"}})", R"({"h":{"model":"epsilon"}})") ==
          R"(h.model: "optimal" in the file, "epsilon" now)");
    CHECK(settings_difference(R"({"l":[{"n":"a"}]})", R"({"l":[{"n":"a"},{"n":"b"}]})") ==
          "l: 1 entries in the file, 2 now");
    CHECK(settings_difference(R"({})", R"({"dt":0.1})") == "dt: missing in the file, 0.1 now");

    RowsHash h;
    CHECK(h.hex() == "cbf29ce484222325");  // FNV-1a offset basis: no rows
    h.add("a");
    RowsHash g;
    g.add("b");
    CHECK(h.hex() != g.hex());

    const std::string meta = R"({"settings":{"seed":1},"shard":"2/3","begin":3,"end":6,"total":9,"timings":false,)"
                             R"("rows":2,"rows_fnv1a":"0123456789abcdef"})";
    const RunMeta m = parse_meta(meta, "m.json");
    CHECK(m.shard.index == 2);
    CHECK(m.shard.count == 3);
    CHECK(m.rows == 2);
    CHECK(m.rows_fnv1a == "0123456789abcdef");
    CHECK_THROWS_WITH(parse_meta("{\"settings\":{}}", "m.json"),
                      Catch::Equals("m.json: not a valid run settings file (no \"shard\")"));
    CHECK_THROWS_WITH(parse_meta("\x7f"
                                 "ELF\x01",
                                 "m.json"),
                      Catch::Equals("m.json: not a valid run settings file (not valid JSON at byte 1)"));
    CHECK_THROWS_WITH(parse_meta(R"({"settings":{},"shard":"1/1","begin":0,"end":1,"total":1,"timings":false,)"
                                 R"("rows":2,"rows_fnv1a":"x"})",
                                 "m.json"),
                      Catch::Contains("rows is more than"));
}

TEST_CASE("csv: trial seeds are below 2^53, so doubles (R, pandas, jq) hold them exactly", "[csv][experiment]") {
    std::uint64_t max = 0;
    for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{2016}, max_seed})
        for (int p = 0; p < 200; ++p)
            for (std::optional<RobotKind> r : {std::optional<RobotKind>{}, std::optional{RobotKind::fixed},
                                               std::optional{RobotKind::reactive}, std::optional{RobotKind::oracle},
                                               std::optional{RobotKind::bayesian}}) {
                const std::uint64_t s = trial_seed(seed, p, "candidate-012", r);  // nullopt: common random numbers
                max = std::max(max, s);
                CHECK(s <= max_seed);
                CHECK(static_cast<std::uint64_t>(static_cast<double>(s)) == s);
            }
    CHECK(max > max_seed / 2);  // the top bits are used, not a small range
    ExperimentSettings settings;
    settings.seed = max_seed + 1;
    CHECK_THROWS_AS(make_trials(settings, {}), ParameterError);
}

TEST_CASE("quoted_excerpt: printable, escaped, cut", "[csv]") {
    CHECK(quoted_excerpt("abc") == "\"abc\"");
    CHECK(quoted_excerpt("a\"b\\") == "\"a\\\"b\\\\\"");
    CHECK(quoted_excerpt(std::string_view("\0\n\xc3\xa9", 4)) == "\"\\x00\\x0a\\xc3\\xa9\"");
    CHECK(quoted_excerpt("abcdef", 3) == "\"abc...\"");
}
