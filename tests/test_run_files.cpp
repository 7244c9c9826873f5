// Running an experiment into a file (hrc/io/trial_files.hpp, hrc/io/merge.hpp): plans, the overwrite
// refusal, resuming against hand-made and hand-damaged files (each error names
// the file, the line or the setting), and that an interrupted and resumed run,
// or a merge of shards, gives the uninterrupted run's file byte for byte.

#include "hrc/allocation.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/merge.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/summary.hpp"
#include "hrc/io/trial_files.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace hrc;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

/// A fresh directory, removed with everything in it at the end of the test.
struct TempDir {
    fs::path path;
    TempDir() {
        std::random_device rd;
        path = fs::temp_directory_path() / ("hrc-test-run-files-" + std::to_string(rd()) + std::to_string(rd()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& name) const { return path / name; }
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void put(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << text;
}

struct Run {
    ExperimentSettings settings;
    std::vector<NamedLayout> layouts = load_layout_dir(test::source_path("data/layouts/examples"));
    AllocatorFactory make_allocator = [] { return make_search_allocator({}); };
    Run() { settings.participants = 2; }

    /// The rows of `trials`, in their order, as the run writes them.
    std::vector<std::string> rows(const std::vector<TrialSpec>& trials) const {
        std::vector<std::string> out(trials.size());
        RunCallbacks callbacks;
        callbacks.on_row = [&](std::size_t i, const TrialRow& r) { out[i] = csv_row(r, false); };
        run_trials(settings, layouts, trials, 2, make_allocator, callbacks);
        return out;
    }
    RunPlan plan(Shard shard = {}) const { return plan_run(settings, layouts, shard, false); }
    RunPlan resume(const fs::path& csv, Shard shard = {}) const {
        return plan_resume(csv, plan(shard), settings, layouts, 1, make_allocator);
    }
    /// Writes the first `n` rows of a plan as an interrupted run leaves them
    /// (checkpointed when `checkpoint`), returns all its rows.
    std::vector<std::string> write_part(const fs::path& csv, std::size_t n, bool checkpoint = true,
                                        Shard shard = {}) const {
        const RunPlan p = plan(shard);
        const auto all = rows(p.trials);
        RunFileWriter w(csv, p);
        for (std::size_t i = 0; i < n; ++i) w.append(all[i]);
        if (checkpoint) w.checkpoint();
        return all;
    }
};

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

std::string joined(const std::string& header, const std::vector<std::string>& rows) {
    std::string s = header + "\n";
    for (const auto& r : rows) s += r + "\n";
    return s;
}

}  // namespace

TEST_CASE("plan_run: a shard's trials in trial order, all to do", "[run_files]") {
    const Run run;
    const auto all = make_trials(run.settings, run.layouts);
    REQUIRE(all.size() == 2 * 3 * 3);  // participants x layouts x robots
    const RunPlan p = run.plan({2, 3});
    const auto [begin, end] = shard_range(all.size(), {2, 3});
    REQUIRE(p.trials.size() == end - begin);
    REQUIRE(p.keys.size() == p.trials.size());
    REQUIRE(p.todo.size() == p.trials.size());
    for (std::size_t i = 0; i < p.trials.size(); ++i) {
        CHECK(p.trials[i].seed == all[begin + i].seed);
        CHECK(p.keys[i] ==
              trial_key(all[begin + i], run.layouts[static_cast<std::size_t>(all[begin + i].layout)].name));
    }
    CHECK(p.meta.begin == begin);
    CHECK(p.meta.end == end);
    CHECK(p.meta.total == all.size());
    CHECK(p.meta.settings == settings_json(run.settings, run.layouts));
    CHECK(p.header == csv_header(false));
    CHECK(p.kept.empty());
    CHECK_FALSE(p.resumed);
}

TEST_CASE("check_run_file: refuses to replace a run without replace, and devices in any mode", "[run_files]") {
    const TempDir dir;
    const fs::path csv = dir / "t.csv";
    CHECK_NOTHROW(check_run_file(csv, RunFileMode::create));
    put(csv, "x\n");
    CHECK_THAT(error_of([&] { check_run_file(csv, RunFileMode::create); }),
               Contains(csv.string() + ": exists; add --resume"));
    CHECK_NOTHROW(check_run_file(csv, RunFileMode::replace));
    CHECK_NOTHROW(check_run_file(csv, RunFileMode::resume));
    fs::remove(csv);
    put(meta_path(csv), "{}");  // the settings of an earlier run, without its CSV
    CHECK_THAT(error_of([&] { check_run_file(csv, RunFileMode::create); }),
               Contains(meta_path(csv).string() + ": exists (the settings of an earlier run)"));
    for (const RunFileMode mode : {RunFileMode::create, RunFileMode::replace, RunFileMode::resume})
        CHECK_THAT(error_of([&] { check_run_file(dir.path, mode); }), Contains("must be a regular file"));
}

TEST_CASE("write_trial_csv: exactly the header and the rows, no temporary file left", "[run_files]") {
    const TempDir dir;
    write_trial_csv(dir / "t.csv", "a,b", {"1,2", "\"x,y\",3"});
    CHECK(slurp(dir / "t.csv") == "a,b\n1,2\n\"x,y\",3\n");
    CHECK_FALSE(fs::exists(dir / "t.csv.tmp"));
}

TEST_CASE("RunFileWriter: a fresh run is the header, its rows and a checkpoint that matches them", "[run_files]") {
    const TempDir dir;
    const Run run;
    const fs::path csv = dir / "t.csv";
    const RunPlan p = run.plan();
    const auto all = run.rows(p.trials);
    {
        RunFileWriter w(csv, p);
        CHECK(slurp(csv) == p.header + "\n");
        CHECK(read_meta(csv).rows == 0);
        for (const auto& r : all) w.append(r);
        w.check();
        w.finish();
        CHECK(w.rows() == all);
    }
    CHECK(slurp(csv) == joined(p.header, all));
    const RunMeta m = read_meta(csv);
    RowsHash h;
    for (const auto& r : all) h.add(r);
    CHECK(m.rows == all.size());
    CHECK(m.rows_fnv1a == h.hex());
    CHECK(m.settings == p.meta.settings);
}

TEST_CASE("plan_resume: a missing file is a fresh run", "[run_files]") {
    const TempDir dir;
    const Run run;
    const RunPlan p = run.resume(dir / "none.csv");
    CHECK_FALSE(p.resumed);
    CHECK(p.todo.size() == p.trials.size());
    CHECK(p.kept.empty());
}

TEST_CASE("plan_resume: an interrupted run resumed gives the uninterrupted file", "[run_files]") {
    const TempDir dir;
    const Run run;
    const fs::path csv = dir / "t.csv";
    // Checkpointed, not checkpointed (re-run), and with a torn last row.
    const bool checkpointed = GENERATE(true, false);
    const bool torn = GENERATE(false, true);
    const std::size_t n = 7;
    const auto all = run.write_part(csv, n, checkpointed);
    if (torn) {
        std::ofstream out(csv, std::ios::binary | std::ios::app);
        out << all[n].substr(0, all[n].size() / 2);  // no line break: cut off mid-row
    }
    const RunPlan p = run.resume(csv);
    REQUIRE(p.resumed);
    REQUIRE(p.kept == std::vector<std::string>(all.begin(), all.begin() + n));
    REQUIRE(p.todo.size() == all.size() - n);
    for (std::size_t i = 0; i < p.todo.size(); ++i) CHECK(p.todo[i].seed == p.trials[n + i].seed);
    CHECK(p.meta.rows == n);
    {
        RunFileWriter w(csv, p);
        CHECK(slurp(csv) == joined(p.header, p.kept));  // the torn row is gone
        // The rest in another order than the trials': finish sorts them.
        for (std::size_t i = all.size(); i-- > n;) w.append(all[i]);
        w.finish();
    }
    CHECK(slurp(csv) == joined(p.header, all));
    RowsHash h;
    for (const auto& r : all) h.add(r);
    CHECK(read_meta(csv).rows_fnv1a == h.hex());
    CHECK(read_meta(csv).rows == all.size());
}

TEST_CASE("plan_resume: rows out of trial order are kept, and in order after finish", "[run_files]") {
    const TempDir dir;
    const Run run;
    const fs::path csv = dir / "t.csv";
    const auto all = run.write_part(csv, 0);
    // A run that wrote rows 5, 2 (as a stop with rows finished out of order does).
    {
        RunFileWriter w(csv, run.plan());
        w.append(all[5]);
        w.append(all[2]);
        w.checkpoint();
    }
    const RunPlan p = run.resume(csv);
    CHECK(p.kept == std::vector<std::string>{all[5], all[2]});
    REQUIRE(p.todo.size() == all.size() - 2);
    RunFileWriter w(csv, p);
    for (std::size_t i = 0; i < all.size(); ++i)
        if (i != 5 && i != 2) w.append(all[i]);
    w.finish();
    CHECK(slurp(csv) == joined(p.header, all));
}

TEST_CASE("plan_resume: errors name the file, the line and what differs", "[run_files]") {
    const TempDir dir;
    const Run run;
    const fs::path csv = dir / "t.csv";
    const std::string name = csv.string();
    const auto all = run.write_part(csv, 4);
    const std::string header = csv_header(false);
    const std::string meta = slurp(meta_path(csv));
    const auto resume_error = [&] { return error_of([&] { run.resume(csv); }); };

    SECTION("another header") {
        std::string other = header;
        other.replace(0, std::string("participant").size(), "person");
        put(csv, joined(other, {all[0]}));
        CHECK_THAT(resume_error(), Contains(name + ": its header differs") && Contains("column 1 is \"person\""));
    }
    SECTION("other settings") {
        Run other;
        other.settings.seed = 2;
        CHECK_THAT(error_of([&] { other.resume(csv); }),
                   Contains(name + ": was written with other settings (seed: 1 in the file, 2 now"));
        other.settings.seed = 1;
        other.settings.human.beta_choice = 2;
        CHECK_THAT(error_of([&] { other.resume(csv); }), Contains("human.beta_choice: 1.35 in the file, 2.0 now"));
    }
    SECTION("another shard") {
        CHECK_THAT(error_of([&] { run.resume(csv, {1, 2}); }), Contains("--shard: 1/1 in the file, 1/2 now"));
    }
    SECTION("timings") {
        CHECK_THAT(error_of([&] {
                       plan_resume(csv, plan_run(run.settings, run.layouts, {}, true), run.settings, run.layouts, 1,
                                   run.make_allocator);
                   }),
                   Contains("its header differs"));  // the header has one more column, before the setting
    }
    SECTION("no settings file") {
        fs::remove(meta_path(csv));
        CHECK_THAT(resume_error(), Contains(meta_path(csv).string() + ": cannot open the run's settings file"));
    }
    SECTION("a trial of another run") {
        std::string row = all[1];
        row[0] = '9';  // participant 9 of 2
        put(csv, joined(header, {all[0], row}));
        CHECK_THAT(resume_error(), Contains(name + ":3: trial 9,") && Contains("is not in this run"));
    }
    SECTION("a trial twice") {
        put(csv, joined(header, {all[0], all[1], all[2], all[3], all[1]}));
        CHECK_THAT(resume_error(), Contains(name + ":6: trial") && Contains("appears twice"));
    }
    SECTION("rows lost after they were written") {
        put(csv, joined(header, {all[0], all[1]}));
        CHECK_THAT(resume_error(), Contains(name + ": has 2 rows, but 4 were written"));
    }
    SECTION("a checkpointed row changed: the re-run names its column") {
        auto rows = std::vector<std::string>(all.begin(), all.begin() + 4);
        const auto fields = split_csv_record(rows[2]);
        const auto names = split_csv_record(header);
        std::size_t c = 0;
        while (names[c] != "completion_time") ++c;
        std::string changed;
        for (std::size_t i = 0; i < fields.size(); ++i) {
            if (i > 0) changed += ',';
            changed += csv_quote(i == c ? "99.5" : fields[i]);
        }
        rows[2] = changed;
        put(csv, joined(header, rows));
        CHECK_THAT(resume_error(),
                   Contains(name + ":4: trial") &&
                       Contains("was changed after hrc wrote it (completion_time \"99.5\" in the file"));
    }
    SECTION("a row changed where only the checksum can tell") {
        // The allocator_ms column of a --timings run is a wall time, not re-run:
        // a change there is found by the checksum alone.
        Run timed;
        const fs::path t = dir / "timed.csv";
        const RunPlan p = plan_run(timed.settings, timed.layouts, {}, true);
        std::vector<std::string> rows(p.trials.size());
        RunCallbacks callbacks;
        callbacks.on_row = [&](std::size_t i, const TrialRow& r) { rows[i] = csv_row(r, true); };
        run_trials(timed.settings, timed.layouts, p.trials, 1, timed.make_allocator, callbacks);
        {
            RunFileWriter w(t, p);
            w.append(rows[0]);
            w.append(rows[1]);
            w.checkpoint();
        }
        put(t, joined(p.header, {rows[0], rows[1] + "5"}));  // allocator_ms, one more digit
        CHECK_THAT(error_of([&] { plan_resume(t, p, timed.settings, timed.layouts, 1, timed.make_allocator); }),
                   Contains(t.string() + ": its rows were changed after hrc wrote them (their checksum differs"));
    }
    SECTION("a row not checkpointed changed: the re-run finds it") {
        const fs::path u = dir / "u.csv";
        const auto rows = run.write_part(u, 3, false);  // no checkpoint: as after a crash
        CHECK(read_meta(u).rows == 0);
        std::string bad = rows[1];
        REQUIRE(bad.ends_with(",ok"));  // status is the last column
        bad.replace(bad.size() - 3, 3, ",failed");
        put(u, joined(header, {rows[0], bad, rows[2]}));
        CHECK_THAT(
            error_of([&] { run.resume(u); }),
            Contains(u.string() + ":3: trial") && Contains("(status \"failed\" in the file, \"ok\" from a re-run)"));
    }
    SECTION("malformed settings file") {
        put(meta_path(csv), meta.substr(0, meta.size() / 2));
        CHECK_THAT(resume_error(), Contains(meta_path(csv).string() + ": not a valid run settings file"));
    }
}

TEST_CASE("merge_shard_files: shards merge into the one-shard run's file and settings", "[run_files]") {
    const TempDir dir;
    const Run run;
    const RunPlan whole = run.plan();
    const auto all = run.rows(whole.trials);
    std::vector<fs::path> shards;
    for (int k = 1; k <= 3; ++k) {
        const fs::path s = dir / ("shard" + std::to_string(k) + ".csv");
        const RunPlan p = run.plan({k, 3});
        RunFileWriter w(s, p);
        for (const auto& r : run.rows(p.trials)) w.append(r);
        w.finish();
        shards.push_back(s);
    }
    const fs::path out = dir / "merged.csv";
    const RunMeta m = merge_shard_files({shards[2], shards[0], shards[1]}, out);
    CHECK(slurp(out) == joined(whole.header, all));
    CHECK(m.shard.index == 1);
    CHECK(m.shard.count == 1);
    CHECK(read_meta(out).rows == all.size());
    CHECK(read_meta(out).settings == whole.meta.settings);
    CHECK_FALSE(fs::exists(dir / "merged.csv.tmp"));

    // A missing shard: nothing is written, no temporary file is left.
    const fs::path out2 = dir / "merged2.csv";
    CHECK_THAT(error_of([&] { merge_shard_files({shards[0], shards[2]}, out2); }), Contains("shard 2/3 is missing"));
    CHECK_FALSE(fs::exists(out2));
    CHECK_FALSE(fs::exists(dir / "merged2.csv.tmp"));
    CHECK_FALSE(fs::exists(meta_path(out2)));
}
