// The keys study (hrc serve --control keys; docs/study.md "The keys study"):
// a participant steering by samples in batches, on a clock the test moves;
// bad and out-of-order batches refused by name and nothing taken from them;
// and every exported trial replayed from trajectories.csv by hrc's engine
// gives the trial's row exactly.
#include "hrc/study/export.hpp"
#include "hrc/study/service.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/study_store.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/simulation.hpp"
#include "hrc/text.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

using namespace hrc::study;
using nlohmann::json;

namespace {

std::vector<std::vector<std::string>> csv_rows(const std::filesystem::path& path) {
    std::ifstream in(path);
    std::vector<std::vector<std::string>> out;
    for (std::string line; std::getline(in, line);) out.push_back(hrc::split_csv_record(line));
    return out;
}

/// A participant who steers: to the nearest remaining task at the layout's
/// speed, a sample every 1/60 s, five to a batch; standing on a joint task
/// until it is done. The clock moves with the samples, from the end of the
/// ready cue (the trial's clock starts after it), each batch arriving as a
/// real page's would: 0.1 to 0.4 s after its last sample (the network), and
/// now and then 2.4 s (a 503 waited out and the batch sent again) or 3.5 s
/// (that and a background tab's throttled timer), within keys_clock_lag.
struct Steerer {
    StudyService& service;
    std::string id;
    double& clock;

    json play(int seq) {
        const json started = service.act(id, "trial", {{"seq", seq}});
        const json layout = started["layout"];
        const double speed = layout["speed"];
        double x = layout["human"][0], y = layout["human"][1], t = 0;
        json segment = started["segment"];
        const double start_clock = clock + started["ready"].get<double>();
        for (int batch = 0; segment["pending"].get<bool>(); ++batch) {
            REQUIRE(batch < 100000);
            // The nearest remaining task.
            std::map<std::string, std::pair<double, double>> where;
            for (const auto& task : layout["tasks"]) where[task["id"]] = {task["pos"][0], task["pos"][1]};
            double gx = x, gy = y, best = 1e300;
            for (const auto& id_ : segment["remaining"]) {
                const auto [tx, ty] = where[id_.get<std::string>()];
                const double d = std::hypot(tx - x, ty - y);
                if (d < best) best = d, gx = tx, gy = ty;
            }
            json samples = json::array();
            for (int k = 0; k < 5; ++k) {
                t += 1.0 / 60;
                const double d = std::hypot(gx - x, gy - y), step = speed / 60;
                if (d > 0.2) x += (gx - x) / d * step, y += (gy - y) / d * step;  // in the disc: stands
                samples.push_back({t, x, y});
            }
            const double delay = batch % 41 == 20 ? 2.4 : batch % 97 == 60 ? 3.5 : 0.1 + 0.05 * (batch % 7);
            clock = std::max(clock, start_clock + t + delay);  // a late batch's successors catch up
            segment = service.act(id, "samples", {{"seq", seq}, {"batch", batch}, {"samples", samples}});
        }
        return segment;
    }
};

}  // namespace

TEST_CASE("keys study: steering through practice and trials, replayed exactly from the export", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-keys-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    const auto stimuli_dir = std::filesystem::path(HRC_SOURCE_DIR) / "tests/fixtures/study-small";
    const Stimuli stimuli = load_stimuli(stimuli_dir, 2);
    double clock = 1.7e9;
    {
        StudyStore store(dir / "k.sqlite");
        StudyOptions options;
        options.control = Control::keys;
        options.clock = [&] { return clock; };
        StudyService service(store, stimuli, options);
        const std::string id = service.create_participant()["participant"];
        CHECK(service.state(id)["control"] == "keys");
        service.act(id, "consent", {{"consent", true}});
        service.act(id, "attention", {{"single", "orange"}, {"joint", "cyan"}});
        Steerer who{service, id, clock};
        for (int seq = 0; seq < practice_trials; ++seq) CHECK(who.play(seq).contains("finished"));

        const int seq = practice_trials;
        const json started = service.act(id, "trial", {{"seq", seq}});
        CHECK(started["reach_radius"] == hrc::default_reach_radius);
        CHECK(started["ready"] == keys_ready_seconds);
        const double hx = started["layout"]["human"][0], hy = started["layout"]["human"][1];
        // The trial's clock starts after the ready cue: at its end, a sample
        // 1.5 s in is ahead (it would be within the 1 s allowed of a clock
        // started with the answer).
        clock += keys_ready_seconds;
        CHECK_THROWS_WITH(
            service.act(id, "samples",
                        {{"seq", seq}, {"batch", 0}, {"samples", json::array({json::array({1.5, hx, hy})})}}),
            Catch::Contains("ahead of the trial's clock"));
        // Refused, by name, and nothing of them taken: a decision, a batch out of
        // order, a sample not after the one before, one too fast, one ahead of the clock.
        CHECK_THROWS_WITH(service.act(id, "decide", {{"seq", seq}, {"step", 0}, {"task", "a"}}),
                          Catch::Contains("steers"));
        const json one = json::array({json::array({0.05, hx, hy})});
        CHECK_THROWS_WITH(service.act(id, "samples", {{"seq", seq}, {"batch", 1}, {"samples", one}}),
                          Catch::Contains("batch 1 is not the next one (0)"));
        clock += 0.1;
        CHECK_THROWS_WITH(
            service.act(id, "samples",
                        {{"seq", seq}, {"batch", 0}, {"samples", json::array({json::array({0.0, hx, hy})})}}),
            Catch::Contains("sample 1 (t = 0)"));
        CHECK_THROWS_WITH(
            service.act(id, "samples",
                        {{"seq", seq}, {"batch", 0}, {"samples", json::array({json::array({0.05, hx + 1, hy})})}}),
            Catch::Contains("faster than the layout's speed"));
        CHECK_THROWS_WITH(
            service.act(id, "samples",
                        {{"seq", seq}, {"batch", 0}, {"samples", json::array({json::array({5.0, hx, hy})})}}),
            Catch::Contains("ahead of the trial's clock"));
        CHECK_THROWS_WITH(
            service.act(id, "samples",
                        {{"seq", seq}, {"batch", 0}, {"samples", json::array({json::array({0.05, "x", hy})})}}),
            Catch::Contains("three numbers"));
        CHECK_THROWS_WITH(service.act(id, "samples", {{"seq", seq}, {"batch", 0}, {"samples", json::array()}}),
                          Catch::Contains("1 to 500"));
        // The good batch is still batch 0.
        service.act(id, "samples", {{"seq", seq}, {"batch", 0}, {"samples", one}});
        // A page whose clock stopped (issue 35): t = 0.3 s after 10.2 s of the
        // server's clock is refused, and nothing of it taken; a batch within
        // keys_clock_lag of the server's clock is not.
        clock += 10.1;
        CHECK_THROWS_WITH(
            service.act(id, "samples",
                        {{"seq", seq}, {"batch", 1}, {"samples", json::array({json::array({0.3, hx, hy})})}}),
            Catch::Contains("reaches only t = 0.3 s, 10.") &&
                Catch::Contains("more than 4 s behind the trial's clock"));
        const double just_within = 10.2 - hrc::study::keys_clock_lag + 0.05;
        CHECK_THROWS_WITH(
            service.act(
                id, "samples",
                {{"seq", seq}, {"batch", 1}, {"samples", json::array({json::array({just_within - 0.1, hx, hy})})}}),
            Catch::Contains("behind the trial's clock"));
        CHECK(service
                  .act(id, "samples",
                       {{"seq", seq}, {"batch", 1}, {"samples", json::array({json::array({just_within, hx, hy})})}})
                  .contains("frames"));
        // Then the trial is played again (a reload: a new attempt).

        for (int k = 0; k < 3; ++k) CHECK(who.play(seq + k).contains("finished"));
    }
    export_study(dir / "k.sqlite", dir / "out", false);
    const auto trials = csv_rows(dir / "out" / "trials.csv");
    const auto samples = csv_rows(dir / "out" / "trajectories.csv");
    REQUIRE(trials.size() == 4);
    REQUIRE(samples.size() > 100);
    CHECK(samples[0] == std::vector<std::string>{"participant", "trial", "layout", "robot", "seed", "t", "x", "y"});
    const auto column = [&](const std::string& name) {
        return static_cast<std::size_t>(std::find(trials[0].begin(), trials[0].end(), name) - trials[0].begin());
    };
    // Each trial: its samples (the first at t = 0) against its robot, as hrc simulate --human trajectory runs them.
    std::map<std::string, hrc::Layout> layouts;
    for (const auto& l : stimuli.main) layouts[l.name] = l.layout;
    auto allocator = hrc::make_search_allocator();
    for (std::size_t i = 1; i < trials.size(); ++i) {
        const std::string trial = std::to_string(i);
        hrc::HumanModel human;
        human.kind = hrc::HumanKind::trajectory;
        std::string layout, robot;
        for (const auto& row : samples)
            if (row[1] == trial) {
                layout = row[2], robot = row[3];
                human.trajectory.push_back({std::stod(row[5]), hrc::Vec2(std::stod(row[6]), std::stod(row[7]))});
            }
        INFO("trial " << trial << " layout " << layout << " robot " << robot);
        REQUIRE(!human.trajectory.empty());
        CHECK(human.trajectory.front().t == 0);
        CHECK(trials[i][column("layout")] == layout);
        CHECK(trials[i][column("robot")] == robot);
        const auto policy = hrc::make_robot(hrc::parse_robot_kind(robot), layouts.at(layout));
        const hrc::TrialResult r = hrc::run_trial(layouts.at(layout), *policy, human, 1, *allocator);
        CHECK(hrc::number(r.completion_time) == trials[i][column("completion_time")]);
        CHECK(std::to_string(r.replans) == trials[i][column("replans")]);
        CHECK(std::to_string(r.contested) == trials[i][column("contested")]);
        CHECK(std::to_string(r.robot_single) == trials[i][column("robot_single")]);
        CHECK((r.error_rate ? hrc::number(*r.error_rate) : std::string()) == trials[i][column("error_rate")]);
    }
    // The choices: each next task reached, in hrc fit's format.
    const auto choices = csv_rows(dir / "out" / "choices.csv");
    CHECK(choices.size() > 3);
    // One study per database: a keys database is not a choices study.
    {
        StudyStore store(dir / "k.sqlite");
        CHECK_THROWS_WITH(StudyService(store, stimuli, StudyOptions{}), Catch::Contains("--control keys"));
        StudyOptions oracle;
        oracle.control = Control::keys;
        oracle.condition = Condition::oracle;
        CHECK_THROWS_WITH(StudyService(store, stimuli, oracle), Catch::Contains("oracle"));
    }
    std::filesystem::remove_all(dir);
}
