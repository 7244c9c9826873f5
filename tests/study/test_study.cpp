// The study's design functions and its SQLite store (include/hrc/study/, docs/study.md).

#include "hrc/study/design.hpp"
#include "hrc/study/export.hpp"
#include "hrc/study/service.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/store.hpp"
#include "hrc/study/study_store.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/random.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <thread>
#include <tuple>

using namespace hrc::study;
using hrc::csv_header;
using hrc::split_csv_record;

TEST_CASE("study: conditions alternate and colours are counterbalanced within each condition", "[study]") {
    int oracle = 0;
    std::map<std::pair<int, std::array<int, 3>>, int> seen;  // (condition, colours) -> participants
    for (int n = 0; n < 24; ++n) {
        oracle += condition_for(n) == Condition::oracle ? 1 : 0;
        const auto c = colours_for(n);
        std::array<int, 3> sorted = c;
        std::sort(sorted.begin(), sorted.end());
        CHECK(sorted == std::array<int, 3>{0, 1, 2});  // a permutation
        ++seen[{static_cast<int>(condition_for(n)), c}];
    }
    CHECK(oracle == 12);
    // 24 participants: each of the 6 permutations twice in each condition.
    CHECK(seen.size() == 12);
    for (const auto& [key, count] : seen) CHECK(count == 2);
    CHECK(robot_of(Role::predictive, Condition::oracle) == hrc::RobotKind::oracle);
    CHECK(robot_of(Role::predictive, Condition::bayesian) == hrc::RobotKind::bayesian);
    CHECK(robot_of(Role::fixed, Condition::bayesian) == hrc::RobotKind::fixed);
    CHECK(parse_condition("bayesian") == Condition::bayesian);
    CHECK_THROWS_AS(parse_condition("both"), hrc::ParameterError);
}

TEST_CASE("study: the schedule is a Latin square with no layout twice in a block", "[study]") {
    for (int layouts : {9, 15, 21}) {
        for (int number = 0; number < 12; ++number) {
            const auto s = make_schedule(layouts, number, 1000 + static_cast<std::uint64_t>(number));
            const int blocks = layouts / 3;
            REQUIRE(s.size() == static_cast<std::size_t>(3 * layouts));
            std::set<std::pair<int, int>> pairs;  // (role, layout): every layout once with every robot
            std::vector<std::vector<int>> first_role(static_cast<std::size_t>(blocks));
            for (int b = 0; b < blocks; ++b) {
                std::set<int> in_block;
                for (int k = 0; k < trials_per_block; ++k) {
                    const ScheduledTrial& t = s[static_cast<std::size_t>(b * trials_per_block + k)];
                    CHECK(t.block == b);
                    in_block.insert(t.layout);
                    pairs.insert({static_cast<int>(t.role), t.layout});
                    // three trials in a row with one robot
                    CHECK(t.role == s[static_cast<std::size_t>(b * trials_per_block + k / 3 * 3)].role);
                    if (k % 3 == 0) first_role[static_cast<std::size_t>(b)].push_back(static_cast<int>(t.role));
                }
                CHECK(in_block.size() == 9);  // no layout repeated within a block
                std::set<int> roles_(first_role[static_cast<std::size_t>(b)].begin(),
                                     first_role[static_cast<std::size_t>(b)].end());
                CHECK(roles_.size() == 3);
            }
            CHECK(pairs.size() == static_cast<std::size_t>(3 * layouts));
            // Latin square: in any three consecutive blocks each robot takes each position once.
            for (int pos = 0; pos < 3; ++pos) {
                std::set<int> at;
                for (int b = 0; b < 3; ++b)
                    at.insert(first_role[static_cast<std::size_t>(b)][static_cast<std::size_t>(pos)]);
                CHECK(at.size() == 3);
            }
        }
    }
    CHECK(make_schedule(15, 3, 7)[0].layout == make_schedule(15, 3, 7)[0].layout);  // a pure function
    // Across participants the first block starts with each robot equally often (rows cycle with the number).
    std::map<int, int> starts;
    for (int n = 0; n < 300; ++n)
        ++starts[static_cast<int>(make_schedule(15, n, static_cast<std::uint64_t>(n) * 77).front().role)];
    for (const auto& [role, count] : starts) CHECK(count > 60);
    CHECK_THROWS_AS(make_schedule(12 + 1, 0, 1), hrc::ParameterError);
    CHECK_THROWS_AS(make_schedule(6, 0, 1), hrc::ParameterError);
}

TEST_CASE("study: the bonus follows the paper's rule", "[study]") {
    // 40 achievable times 1..40 s: fastest 5% = the 2 smallest, 10% = the 4 smallest.
    std::vector<double> times(40);
    std::iota(times.begin(), times.end(), 1.0);
    CHECK(bonus_cents(times, 1.0) == 3);
    CHECK(bonus_cents(times, 0.5) == 3);  // faster than any leaf (the participant's sides differ)
    CHECK(bonus_cents(times, 1.5) == 2);
    CHECK(bonus_cents(times, 2.0) == 2);
    CHECK(bonus_cents(times, 2.5) == 1);
    CHECK(bonus_cents(times, 4.0) == 1);
    CHECK(bonus_cents(times, 4.01) == 0);
    CHECK(bonus_cents({}, 1.0) == 0);
    CHECK(bonus_cents({5.0, 3.0}, 3.0) == 3);  // unsorted input
    CHECK(bonus_cents({5.0, 3.0}, 4.0) == 0);  // 5% of 2 leaves: the fastest one only
    CHECK(bonus_cents(times, std::numeric_limits<double>::quiet_NaN()) == 0);
}

TEST_CASE("study: random ids and seeds", "[study]") {
    const std::string a = random_hex(16), b = random_hex(16);
    CHECK(a.size() == 32);
    CHECK(a != b);
    CHECK(a.find_first_not_of("0123456789abcdef") == std::string::npos);
    for (int i = 0; i < 100; ++i) CHECK(random_seed() <= hrc::max_seed);
}

TEST_CASE("study: the store commits, rolls back and survives reopening", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-study-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    const auto path = dir / "s.sqlite";
    const char* schema = "CREATE TABLE IF NOT EXISTS t (k INTEGER PRIMARY KEY, v TEXT, x REAL)";
    {
        Store store(path, schema);
        CHECK(store.run("INSERT INTO t (k, v, x) VALUES (?, ?, ?)", {std::int64_t{1}, std::string("a"), 0.5}) == 1);
        {
            Store::Transaction tx(store);
            tx.run("INSERT INTO t (k, v) VALUES (2, 'b')");
            // no commit: rolled back
        }
        CHECK(store.integer("SELECT count(*) FROM t") == 1);
        try {
            Store::Transaction tx(store);
            tx.run("INSERT INTO t (k, v) VALUES (3, 'c')");
            throw std::runtime_error("boom");
        } catch (const std::runtime_error&) {
        }
        CHECK(store.integer("SELECT count(*) FROM t") == 1);
        {
            Store::Transaction tx(store);
            tx.run("INSERT INTO t (k, v) VALUES (4, 'd')");
            CHECK(tx.integer("SELECT max(k) FROM t") == 4);
            tx.commit();
        }
        CHECK_THROWS_AS(store.run("INSERT INTO t (k) VALUES (1)"), StoreError);  // primary key
        CHECK_THROWS_AS(store.run("SELECT nonsense FROM"), StoreError);
        CHECK_FALSE(store.integer("SELECT v FROM t WHERE k = 99").has_value());
        std::string mode;
        store.query("PRAGMA journal_mode", {}, [&](Statement& s) { mode = s.text(0); });
        CHECK(mode == "wal");
        std::int64_t sync = -1;
        store.query("PRAGMA synchronous", {}, [&](Statement& s) { sync = s.integer(0); });
        CHECK(sync == 2);  // FULL
    }
    {
        Store store(path, schema, false);
        std::vector<std::string> values;
        store.query("SELECT v, x FROM t ORDER BY k", {}, [&](Statement& s) {
            values.push_back(s.text(0));
            if (s.text(0) == "a") CHECK(s.real(1) == 0.5);
            if (s.text(0) == "d") CHECK(s.is_null(1));
        });
        CHECK(values == std::vector<std::string>{"a", "d"});
        std::int64_t sync = -1;
        store.query("PRAGMA synchronous", {}, [&](Statement& s) { sync = s.integer(0); });
        CHECK(sync == 1);  // NORMAL
    }
    CHECK_THROWS_AS(Store(dir / "missing" / "x.sqlite", schema), StoreError);
    std::filesystem::remove_all(dir);
}

TEST_CASE("study: a cached statement runs again with new parameters, after a failure, and nested", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-study-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    {
        Store store(dir / "s.sqlite", "CREATE TABLE t (k INTEGER PRIMARY KEY, v TEXT)");
        const char* insert = "INSERT INTO t (k, v) VALUES (?, ?)";
        // append, not "v" + ...: GCC 12 warns falsely (-Wrestrict) about the latter.
        for (std::int64_t k = 1; k <= 100; ++k) store.run(insert, {k, std::string("v").append(std::to_string(k))});
        CHECK(store.integer("SELECT count(*) FROM t") == 100);
        CHECK(store.integer("SELECT sum(k) FROM t") == 5050);
        // A failed step leaves the statement usable.
        CHECK_THROWS_AS(store.run(insert, {std::int64_t{7}, std::string("again")}), StoreError);
        CHECK(store.run(insert, {std::int64_t{101}, std::string("v101")}) == 1);
        // The last use's parameters do not stay bound: unbound is NULL.
        const char* count_v = "SELECT count(*) FROM t WHERE v IS ?";
        CHECK(store.integer(count_v, {std::string("v3")}) == 1);
        CHECK(store.integer(count_v) == 0);
        // The same SQL while a use of it is still stepping: a second statement.
        const char* below = "SELECT k FROM t WHERE k <= ? ORDER BY k";
        std::vector<std::int64_t> outer, inner;
        store.query(below, {std::int64_t{3}}, [&](Statement& s) {
            outer.push_back(s.integer(0));
            store.query(below, {std::int64_t{2}}, [&](Statement& t) { inner.push_back(t.integer(0)); });
        });
        CHECK(outer == std::vector<std::int64_t>{1, 2, 3});
        CHECK(inner == std::vector<std::int64_t>{1, 2, 1, 2, 1, 2});
        // And both go back to the cache: the next uses still answer.
        CHECK(store.integer("SELECT count(*) FROM t WHERE k <= ?", {std::int64_t{50}}) == 50);
        store.query(below, {std::int64_t{1}}, [&](Statement& s) { CHECK(s.integer(0) == 1); });
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("study: group commit keeps every unit from many threads, and undoes a failing one alone", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-study-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    {
        Store store(dir / "g.sqlite", "CREATE TABLE t (k INTEGER PRIMARY KEY, v INTEGER NOT NULL)");
        std::vector<std::thread> threads;
        std::atomic<int> errors{0};
        for (int th = 0; th < 8; ++th)
            threads.emplace_back([&, th] {
                for (int i = 0; i < 50; ++i) {
                    const std::int64_t k = th * 1000 + i;
                    try {
                        // Two statements as one unit; every 10th unit's second one breaks the key.
                        store.commit_unit({{"INSERT INTO t (k, v) VALUES (?, 1)", {k}},
                                           {"INSERT INTO t (k, v) VALUES (?, 2)", {i % 10 == 0 ? k : k + 500}}});
                    } catch (const StoreError&) {
                        ++errors;
                    }
                }
            });
        for (auto& t : threads) t.join();
        CHECK(errors == 8 * 5);
        CHECK(store.integer("SELECT count(*) FROM t") == 8 * 45 * 2);  // the failing units left nothing
        CHECK(store.integer("SELECT count(*) FROM t WHERE k % 1000 % 10 = 0 AND k % 1000 < 50") == 0);
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("study: the export writes the trial rows of older hrcs with their missing fields empty", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-study-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    const auto path = dir / "s.sqlite";
    // Three bayesian trials: as this hrc writes its row, as an hrc before
    // avoid_penalty did, and as one before error_rate_belief too; in a
    // database of version 0 (the fixture's tables, emptied), migrated when opened.
    const std::string now = "0,bayesian,bayesian,\"a,b\",7,1.05,0.35,inf,12.5,4,2,2,0,2,2,0,3,0.25,0.375,ok";
    const std::string no_penalty = "0,bayesian,bayesian,\"a,b\",9,1.05,0.35,12.5,4,2,2,0,2,2,0,3,0.25,0.375,ok";
    const std::string before = "0,bayesian,bayesian,\"a,b\",8,1.05,0.35,11,4,1,3,0,1,3,0,2,0.5,failed";
    std::filesystem::copy_file(std::filesystem::path(HRC_SOURCE_DIR) / "tests/fixtures/study/choices.sqlite", path);
    {
        Store store(path, "");
        for (const char* table : {"decisions", "samples", "trials", "preferences", "survey", "attempts",
                                  "participants", "visitors"})
            store.run(std::string("DELETE FROM ") + table);
        store.run("INSERT INTO participants (id, number, seed, condition, colour_fixed, colour_reactive, "
                  "colour_predictive, created) VALUES ('p', 0, 1, 'bayesian', 'red', 'green', 'blue', 0)");
        for (const auto& [seq, seed, time, row] : {std::tuple{1, 7, 12.5, now}, std::tuple{2, 9, 12.5, no_penalty},
                                                   std::tuple{3, 8, 11.0, before}})
            store.run("INSERT INTO trials (participant, seq, practice, robot, colour, layout, seed, attempt, "
                      "completion_time, bonus_cents, task_order, csv_row, finished) "
                      "VALUES ('p', ?, 0, 'bayesian', 'blue', 'a,b', ?, 0, ?, 0, '', ?, 0)",
                      {std::int64_t{seq}, std::int64_t{seed}, time, row});
    }
    export_study(path, dir / "out", false);
    std::ifstream in(dir / "out" / "trials.csv");
    std::string header, first, second, third;
    std::getline(in, header);
    std::getline(in, first);
    std::getline(in, second);
    std::getline(in, third);
    // The study's own columns after the trial's (attempt 0 here: no attempts rows).
    CHECK(header == csv_header(false) + ",attempts,restarts,speed");
    CHECK(first == now + ",0,,");
    CHECK(second == "0,bayesian,bayesian,\"a,b\",9,1.05,0.35,,12.5,4,2,2,0,2,2,0,3,0.25,0.375,ok,0,,");
    CHECK(third == "0,bayesian,bayesian,\"a,b\",8,1.05,0.35,,11,4,1,3,0,1,3,0,2,0.5,,failed,0,,");
    for (const std::string& row : {first, second, third})
        CHECK(split_csv_record(row).size() == split_csv_record(header).size());
    std::filesystem::remove_all(dir);
}

namespace {

/// Plays the running trial to its end: each decision the first remaining task.
nlohmann::json play_trial(StudyService& service, const std::string& id, nlohmann::json segment) {
    // Each decision's response time as a page would measure it: 500 ms + 10 per step.
    while (segment["pending"].get<bool>())
        segment = service.act(id, "decide",
                              {{"seq", segment["seq"]},
                               {"step", segment["step"]},
                               {"task", segment["remaining"][0]},
                               {"response_ms", 500 + 10 * segment["step"].get<int>()}});
    return segment;
}

}  // namespace

TEST_CASE("study: every attempt, its cause and speed, and the session's times are in the export", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-study-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    // Small stimuli (tests/study/test_enrolment.cpp): the paper's decision trees take most of a minute under ASan.
    const Stimuli stimuli = load_stimuli(std::filesystem::path(HRC_SOURCE_DIR) / "tests/fixtures/study-small", 2);
    {
        StudyStore store(dir / "s.sqlite");
        StudyOptions options;
        options.condition = Condition::bayesian;  // not a pilot
        StudyService service(store, stimuli, options);
        const std::string id = service.create_participant()["participant"];
        service.act(id, "consent", {{"consent", true}});
        service.act(id, "attention", {{"single", "orange"}, {"joint", "cyan"}});
        for (int seq = 0; seq < practice_trials; ++seq)
            play_trial(service, id, service.act(id, "trial", {{"seq", seq}})["segment"]);
        // The first main trial: started, restarted by a reload, by a lost
        // connection, by a client that does not say, then played.
        const int seq = practice_trials;
        CHECK_THROWS_WITH(service.act(id, "trial", {{"seq", seq}, {"cause", "page"}, {"speed", 10}}),
                          Catch::Contains("only a pilot study"));
        CHECK_THROWS_WITH(service.act(id, "trial", {{"seq", seq}, {"cause", "bored"}}), Catch::Contains("cause"));
        service.act(id, "trial", {{"seq", seq}, {"cause", "page"}, {"speed", 1}});
        service.act(id, "trial", {{"seq", seq}, {"cause", "page"}});
        service.act(id, "trial", {{"seq", seq}, {"cause", "connection"}});
        const auto started = service.act(id, "trial", {{"seq", seq}});
        CHECK(started["attempt"] == 4);
        play_trial(service, id, started["segment"]);
        // The next: once, at once.
        play_trial(service, id, service.act(id, "trial", {{"seq", seq + 1}, {"cause", "page"}})["segment"]);
        CHECK(service.state(id)["pilot"] == false);
    }
    {
        // A pilot server: another speed is run and recorded.
        StudyStore store(dir / "p.sqlite");
        StudyOptions options;
        options.condition = Condition::oracle;
        options.pilot = true;
        StudyService service(store, stimuli, options);
        const std::string id = service.create_participant()["participant"];
        CHECK(service.state(id)["pilot"] == true);
        service.act(id, "consent", {{"consent", true}});
        service.act(id, "attention", {{"single", "orange"}, {"joint", "cyan"}});
        for (int seq = 0; seq < practice_trials; ++seq)
            play_trial(service, id, service.act(id, "trial", {{"seq", seq}, {"speed", 8}})["segment"]);
        play_trial(service, id, service.act(id, "trial", {{"seq", practice_trials}, {"speed", 2.5}})["segment"]);
        CHECK_THROWS_WITH(service.act(id, "trial", {{"seq", practice_trials + 1}, {"speed", 5000}}),
                          Catch::Contains("speed"));
    }
    export_study(dir / "s.sqlite", dir / "s", false);
    export_study(dir / "p.sqlite", dir / "p", false);
    const auto rows = [](const std::filesystem::path& path) {
        std::ifstream in(path);
        std::vector<std::vector<std::string>> out;
        for (std::string line; std::getline(in, line);) out.push_back(split_csv_record(line));
        return out;
    };
    const auto trials = rows(dir / "s" / "trials.csv");
    REQUIRE(trials.size() == 3);
    const std::size_t n = trials[0].size();
    CHECK(std::vector<std::string>(trials[0].end() - 3, trials[0].end()) ==
          std::vector<std::string>{"attempts", "restarts", "speed"});
    CHECK(std::vector<std::string>(trials[1].end() - 3, trials[1].end()) ==
          std::vector<std::string>{"4", "reload;connection;unknown", "1"});
    CHECK(std::vector<std::string>(trials[2].end() - 3, trials[2].end()) == std::vector<std::string>{"1", "", "1"});
    CHECK(trials[1].size() == n);
    const auto pilot = rows(dir / "p" / "trials.csv");
    REQUIRE(pilot.size() == 2);
    CHECK(pilot[1].back() == "2.5");
    // The session: created <= consented; not finished yet, so no length.
    const auto people = rows(dir / "s" / "participants.csv");
    REQUIRE(people.size() == 2);
    CHECK(std::vector<std::string>(people[0].begin() + 8, people[0].begin() + 12) ==
          std::vector<std::string>{"created", "consented", "finished", "session_seconds"});
    CHECK(std::stod(people[1][8]) <= std::stod(people[1][9]));
    CHECK(people[1][10].empty());
    CHECK(people[1][11].empty());
    // Each decision's response time after hrc fit's columns: the finished attempts' (step k: 500 + 10 k).
    const auto choices = rows(dir / "s" / "choices.csv");
    REQUIRE(choices.size() > 2);
    CHECK(choices[0].back() == "response_ms");
    for (std::size_t i = 1; i < choices.size(); ++i)
        CHECK(choices[i].back() == std::to_string(500 + 10 * std::stoi(choices[i][5])));
    std::filesystem::remove_all(dir);
}

TEST_CASE("study: a database of an earlier hrc gains the newer columns", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-study-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    {
        // The attempts table as an hrc before cause and speed made it.
        Store store(dir / "old.sqlite",
                    "CREATE TABLE attempts (participant TEXT NOT NULL, seq INTEGER NOT NULL, attempt INTEGER NOT NULL, "
                    "status TEXT NOT NULL, started REAL NOT NULL, PRIMARY KEY (participant, seq, attempt));");
        store.run("INSERT INTO attempts VALUES ('p', 4, 1, 'interrupted', 0), ('p', 4, 2, 'finished', 1)");
        CHECK_FALSE(has_column(store, "attempts", "cause"));
    }
    { StudyStore migrated(dir / "old.sqlite"); }
    { StudyStore again(dir / "old.sqlite"); }  // twice: nothing more to do
    Store store(dir / "old.sqlite", "");
    CHECK(has_column(store, "attempts", "cause"));
    CHECK(has_column(store, "attempts", "speed"));
    CHECK(has_column(store, "trials", "error_rate"));  // the tables it lacked, made
    CHECK(store.integer("SELECT count(*) FROM attempts WHERE cause IS NULL AND speed IS NULL") == 2);
    CHECK(store.integer("PRAGMA user_version") == study_schema_version);
    std::filesystem::remove_all(dir);
}

TEST_CASE("study: the rate limit of new participants is a token bucket", "[study]") {
    RateLimit limit(2, 3);  // a burst of 3, then 2 per second
    CHECK(limit.take(10));
    CHECK(limit.take(10));
    CHECK(limit.take(10));
    CHECK_FALSE(limit.take(10));
    CHECK(limit.wait(10) == Approx(0.5));
    CHECK_FALSE(limit.take(10.4));  // 0.8 of a token
    CHECK(limit.take(10.5));
    CHECK_FALSE(limit.take(10.5));
    CHECK(limit.take(100));  // refilled to the burst, not beyond
    CHECK(limit.take(100));
    CHECK(limit.take(100));
    CHECK_FALSE(limit.take(100));
    CHECK_FALSE(limit.take(99));  // a clock that goes back gives nothing, and takes nothing
    CHECK(limit.wait(99) == Approx(0.5));
    CHECK(limit.take(100.5));
}
