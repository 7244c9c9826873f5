// Trials whose outcome is known by hand, and properties of the engine
// (docs/model.md §2, §3, §6, §7).

#include "hrc/error.hpp"
#include "hrc/simulation.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

#include <random>

using namespace hrc;

namespace {

using test::line_layout;

HumanModel straight_scripted(std::vector<TaskIndex> order) {
    HumanModel h;
    h.kind = HumanKind::scripted;
    h.script = std::move(order);
    h.motion.b = 0;
    return h;
}

TrialResult run(const Layout& layout, RobotKind robot, const HumanModel& human, std::uint64_t seed = 1,
                double dt = 0.05) {
    auto allocator = make_search_allocator();
    auto policy = make_robot(robot, layout);
    TrialOptions options;
    options.dt = dt;
    return run_trial(layout, *policy, human, seed, *allocator, options);
}

}  // namespace

TEST_CASE("simulation: a one-task layout", "[simulation]") {
    // The human walks straight to the only task, 3 units away.
    const Layout l = line_layout({{3, false}}, 0, 10);
    HumanModel human;
    human.motion.b = 0;
    for (RobotKind robot : all_robot_kinds) {
        INFO(to_string(robot));
        const TrialResult r = run(l, robot, human);
        CHECK(r.status == TrialStatus::ok);
        CHECK(r.completion_time == Approx(3.0).margin(1e-12));
        CHECK(r.human_single == 1);
        CHECK(r.robot_single == 0);
        CHECK(r.contested == 0);
        CHECK(r.single_tasks == 1);
        CHECK(r.error_rate.has_value() == (robot == RobotKind::bayesian));
        CHECK(r.error_rate_belief.has_value() == (robot == RobotKind::bayesian));
    }
    // The oracle re-plans once, at the human's first pick; nobody else does.
    CHECK(run(l, RobotKind::oracle, human).replans == 1);
    CHECK(run(l, RobotKind::fixed, human).replans == 0);
    CHECK(run(l, RobotKind::reactive, human).replans == 0);
}

TEST_CASE("simulation: a joint task completes when both are there", "[simulation]") {
    const Layout l = line_layout({{3, true}}, 0, 10);
    for (RobotKind robot : all_robot_kinds) {
        const TrialResult r = run(l, robot, straight_scripted({0}));
        CHECK(r.completion_time == Approx(7.0).margin(1e-12));
        CHECK(r.human_single + r.robot_single + r.both_single == 0);
    }
}

TEST_CASE("simulation: a scripted human following the optimal plan gives the optimum", "[simulation]") {
    std::mt19937_64 rng(test::property_seed + 3);
    auto allocator = make_search_allocator();
    int checked = 0;
    for (int c = 0; c < 40; ++c) {
        const Layout l = test::random_layout(rng, 5, 0.4);
        const Plan plan = allocator->solve(make_problem(l));
        std::vector<TaskIndex> script;
        for (int t : plan.of(Agent::human)) script.push_back(t);
        const HumanModel human = straight_scripted(script);
        for (RobotKind robot : {RobotKind::fixed, RobotKind::reactive, RobotKind::oracle}) {
            INFO("case " << c << " robot " << to_string(robot));
            const TrialResult r = run(l, robot, human);
            CHECK(r.completion_time == Approx(plan.makespan).margin(1e-9));
            ++checked;
        }
    }
    CHECK(checked == 120);
}

TEST_CASE("simulation: the fixed robot drops a task the human took", "[simulation]") {
    // Human at 0, robot at 10; singles a = 10.5, b = 3, c = -4. The optimal
    // plan: robot [a, b] (makespan 8), human [c]. The scripted human goes to b
    // first (t = 3, while the robot heads there: contested), then c (t = 10).
    const Layout l = line_layout({{10.5, false}, {3, false}, {-4, false}}, 0, 10);
    const Plan plan = make_search_allocator()->solve(make_problem(l));
    REQUIRE(plan.of(Agent::robot) == std::vector<int>{0, 1});
    REQUIRE(plan.of(Agent::human) == std::vector<int>{2});
    const TrialResult r = run(l, RobotKind::fixed, straight_scripted({1, 2}));
    CHECK(r.robot_single == 1);
    CHECK(r.human_single == 2);
    CHECK(r.contested == 1);
    // Its sequence is then empty with c left: one re-plan, which leaves c to the human.
    CHECK(r.replans == 1);
    CHECK(r.completion_time == Approx(10.0).margin(1e-12));
}

TEST_CASE("simulation: the deadlock rule", "[simulation]") {
    // Joint tasks J1 = 2 and J2 = 7; human at 0, robot at 10. The optimal plan
    // does J2 first (7, then J1 at 12). The scripted human goes to J1 and waits
    // from t = 2; the fixed robot waits on J2 from t = 3: deadlock. The robot
    // goes to J1 (t = 8), then both go to J2 (t = 13).
    const Layout l = line_layout({{2, true}, {7, true}}, 0, 10);
    const Plan plan = make_search_allocator()->solve(make_problem(l));
    REQUIRE(plan.of(Agent::robot).front() == 1);
    const HumanModel human = straight_scripted({0, 1});
    TrialResult r = run(l, RobotKind::fixed, human);
    CHECK(r.status == TrialStatus::ok);
    CHECK(r.completion_time == Approx(13.0).margin(1e-12));
    CHECK(r.replans == 1);
    // The reactive robot re-plans when the human starts to wait (t = 2, robot
    // at 8) and goes to J1 at once: J1 at 8, J2 at 13, no deadlock.
    r = run(l, RobotKind::reactive, human);
    CHECK(r.completion_time == Approx(13.0).margin(1e-12));
    CHECK(r.replans == 1);
}

TEST_CASE("simulation: fixed, reactive and oracle trials do not depend on dt", "[simulation][property]") {
    std::mt19937_64 rng(test::property_seed + 5);
    const int cases = std::max(10, test::property_cases / 10);
    for (int c = 0; c < cases; ++c) {
        const Layout l = test::random_layout(rng, 6, 0.35);
        for (RobotKind robot : {RobotKind::fixed, RobotKind::reactive, RobotKind::oracle}) {
            INFO("case " << c << " robot " << to_string(robot));
            const TrialResult a = run(l, robot, HumanModel{}, 100 + static_cast<std::uint64_t>(c), 0.05);
            const TrialResult b = run(l, robot, HumanModel{}, 100 + static_cast<std::uint64_t>(c), 0.0137);
            CHECK(a.completion_time == Approx(b.completion_time).margin(1e-9));
            CHECK(a.robot_single == b.robot_single);
            CHECK(a.human_single == b.human_single);
            CHECK(a.contested == b.contested);
            CHECK(a.replans == b.replans);
        }
    }
}

TEST_CASE("simulation: the oracle never contests a task with a human who keeps its target", "[simulation][property]") {
    std::mt19937_64 rng(test::property_seed + 7);
    const int cases = std::max(10, test::property_cases / 10);
    for (int c = 0; c < cases; ++c) {
        const Layout l = test::random_layout(rng, 6, 0.35);
        const TrialResult r = run(l, RobotKind::oracle, HumanModel{}, 200 + static_cast<std::uint64_t>(c));
        INFO("case " << c);
        CHECK(r.status == TrialStatus::ok);
        CHECK(r.contested == 0);
        CHECK(r.human_single + r.robot_single + r.both_single == r.single_tasks);
    }
}

TEST_CASE("simulation: error rate 0 for a straight-line human heading to an isolated goal", "[simulation]") {
    // Goal a straight ahead of the human, goal b far behind it.
    Layout l;
    l.human = Vec2(5, 5);
    l.robot = Vec2(9, 9);
    l.tasks = {{"a", TaskKind::single, Vec2(5, 0.5)}, {"b", TaskKind::single, Vec2(5, 9.5)}};
    const TrialResult r = run(l, RobotKind::bayesian, straight_scripted({0, 1}));
    REQUIRE(r.error_rate.has_value());
    CHECK(r.inference_steps > 10);
    CHECK(*r.error_rate == 0.0);
}

TEST_CASE("simulation: counts add up and seeds reproduce", "[simulation][property]") {
    std::mt19937_64 rng(test::property_seed + 11);
    const int cases = std::max(10, test::property_cases / 20);
    for (int c = 0; c < cases; ++c) {
        const Layout l = test::random_layout(rng, 6, 0.35);
        for (RobotKind robot : all_robot_kinds) {
            INFO("case " << c << " robot " << to_string(robot));
            const TrialResult a = run(l, robot, HumanModel{}, 300 + static_cast<std::uint64_t>(c));
            const TrialResult b = run(l, robot, HumanModel{}, 300 + static_cast<std::uint64_t>(c));
            CHECK(a.status == TrialStatus::ok);
            CHECK(a.human_single + a.robot_single + a.both_single == a.single_tasks);
            CHECK(a.contested <= a.single_tasks);
            CHECK(a.completion_time == b.completion_time);
            CHECK(a.replans == b.replans);
            // No robot beats the optimum of the whole layout.
            const double optimum = make_search_allocator()->solve(make_problem(l)).makespan;
            CHECK(a.completion_time >= optimum - 1e-9);
        }
    }
}

TEST_CASE("simulation: invalid settings are errors", "[simulation]") {
    const Layout l = line_layout({{3, false}}, 0, 10);
    auto allocator = make_search_allocator();
    auto robot = make_robot(RobotKind::fixed, l);
    TrialOptions options;
    options.dt = 0;
    CHECK_THROWS_AS(run_trial(l, *robot, HumanModel{}, 1, *allocator, options), ParameterError);
    HumanModel h;
    h.kind = HumanKind::scripted;
    CHECK_THROWS_AS(run_trial(l, *robot, h, 1, *allocator), ParameterError);  // empty script
    h.script = {0, 0};
    CHECK_THROWS_AS(run_trial(l, *robot, h, 1, *allocator), ParameterError);
    CHECK_THROWS_AS(parse_robot_kind("psychic"), ParameterError);
}

TEST_CASE("simulation: a trial that cannot finish fails at the time limit", "[simulation]") {
    // A scripted human that never goes to the joint task: it never completes.
    const Layout l = line_layout({{3, true}, {5, false}}, 0, 10);
    auto allocator = make_search_allocator();
    auto robot = make_robot(RobotKind::reactive, l);
    TrialOptions options;
    options.time_limit = 50;
    const TrialResult r = run_trial(l, *robot, straight_scripted({1}), 1, *allocator, options);
    CHECK(r.status == TrialStatus::failed);
}

TEST_CASE("simulation: external decisions and copies at decision points", "[simulation]") {
    std::mt19937_64 rng(test::property_seed + 13);
    auto allocator = make_search_allocator();
    for (int c = 0; c < 20; ++c) {
        const Layout l = test::random_layout(rng, 5, 0.4);
        for (RobotKind kind : all_robot_kinds) {
            INFO("case " << c << " robot " << to_string(kind));
            const auto robot = make_robot(kind, l);
            // The scripted order 0, 1, 2, ... as external decisions, straight motion.
            std::vector<TaskIndex> order(l.tasks.size());
            for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<TaskIndex>(i);
            const HumanModel scripted = straight_scripted(order);
            const TrialResult expected = run_trial(l, *robot, scripted, 5, *allocator);

            HumanModel external;
            external.motion.b = 0;
            Trial trial(l, *robot, external, 5, nullptr, {}, true);
            std::vector<Trial> copies;
            while (trial.advance()) {
                copies.push_back(trial);  // a copy at every decision point
                trial.decide(trial.remaining().front(), side_none);
            }
            CHECK(trial.result().completion_time == Approx(expected.completion_time).margin(1e-12));
            CHECK(trial.result().replans == expected.replans);
            CHECK(trial.result().robot_single == expected.robot_single);
            // Each copy, continued with the same choices, ends the same way.
            for (Trial& copy : copies) {
                copy.decide(copy.remaining().front(), side_none);
                while (copy.advance()) copy.decide(copy.remaining().front(), side_none);
                CHECK(copy.result().completion_time == trial.result().completion_time);
                CHECK(copy.result().replans == trial.result().replans);
            }
        }
    }
}

TEST_CASE("simulation: a caller who picks as the scripted human does, its sides drawn, meets its trial exactly",
          "[simulation]") {
    std::mt19937_64 rng(test::property_seed + 14);
    auto allocator = make_search_allocator();
    for (int c = 0; c < 20; ++c) {
        const Layout l = test::random_layout(rng, 4 + c % 3, 0.4);
        std::vector<TaskIndex> order(l.tasks.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<TaskIndex>(i);
        std::shuffle(order.begin(), order.end(), rng);
        for (RobotKind kind : all_robot_kinds) {
            INFO("case " << c << " robot " << to_string(kind));
            const auto robot = make_robot(kind, l);
            HumanModel scripted;  // curved paths (b = 0.35): each side matters
            scripted.kind = HumanKind::scripted;
            scripted.script = order;
            const std::uint64_t seed = 100 + static_cast<std::uint64_t>(c);
            const TrialResult expected = run_trial(l, *robot, scripted, seed, *allocator);

            Trial trial(l, *robot, HumanModel{}, seed, nullptr, {}, true);
            int picks = 0;
            while (trial.advance()) {
                const auto left = trial.remaining();
                const auto next = std::find_if(order.begin(), order.end(), [&](TaskIndex t) {
                    return std::find(left.begin(), left.end(), t) != left.end();
                });
                REQUIRE(next != order.end());
                CHECK_THROWS_AS(trial.decide(static_cast<TaskIndex>(l.tasks.size())), ParameterError);
                trial.decide(*next);
                ++picks;
            }
            CHECK(picks > 0);
            const TrialResult& r = trial.result();
            CHECK(r.completion_time == expected.completion_time);  // exactly: the same sides, drawn alike
            CHECK(r.replans == expected.replans);
            CHECK(r.robot_single == expected.robot_single);
            CHECK(r.human_single == expected.human_single);
            CHECK(r.contested == expected.contested);
            CHECK(r.inference_steps == expected.inference_steps);
            CHECK(r.inference_errors == expected.inference_errors);
        }
    }
}

TEST_CASE("simulation: run_trial from TrialSettings is the trial the settings describe", "[simulation]") {
    std::mt19937_64 rng(11);
    auto allocator = make_search_allocator();
    for (RobotKind kind : all_robot_kinds) {
        const Layout l = test::random_layout(rng, 6, 0.3);
        TrialSettings s;
        s.robot = kind;
        s.seed = 17;
        s.inference.beta = 2;
        s.trial.dt = 0.1;
        const auto policy = make_robot(kind, l, s.inference);
        const TrialResult expected = run_trial(l, *policy, s.human, s.seed, *allocator, s.trial);
        const TrialResult got = run_trial(l, s, *allocator);
        CHECK(got.completion_time == expected.completion_time);
        CHECK(got.replans == expected.replans);
        CHECK(got.robot_single == expected.robot_single);
        CHECK(got.inference_errors == expected.inference_errors);
    }
}

TEST_CASE("simulation: validate(TrialSettings) names the setting out of range", "[simulation]") {
    const Layout l = line_layout({{1, false}, {9, false}}, 0, 10);
    const auto parameter_of = [&](const TrialSettings& s) {
        try {
            validate(s, l);
        } catch (const ParameterError& e) {
            CHECK(std::string(e.what()).starts_with(e.parameter()));
            return e.parameter();
        }
        return std::string("(valid)");
    };
    TrialSettings s;
    CHECK(parameter_of(s) == "(valid)");
    s.human.beta_choice = -1;
    CHECK(parameter_of(s) == "beta_choice");
    s = {};
    s.human.alpha = 1.5;
    CHECK(parameter_of(s) == "alpha");
    s = {};
    s.trial.dt = 0;
    CHECK(parameter_of(s) == "dt");
    s = {};
    s.trial.time_limit = -3;
    CHECK(parameter_of(s) == "time limit");
    s = {};
    s.allocator_options.time_limit = max_allocator_time_limit * 2;
    CHECK(parameter_of(s) == "allocator time limit");
    s.allocator_options.time_limit = max_allocator_time_limit;
    CHECK(parameter_of(s) == "(valid)");
    s = {};
    s.inference.gamma = 1;
    CHECK_THROWS_AS(validate(s, l), ParameterError);
    // Numbers in full, not std::to_string's six decimals.
    s = {};
    s.human.beta_choice = -1.25e-7;
    CHECK_THROWS_WITH(validate(s, l), "beta_choice -1.25e-07 must be finite and >= 0");
}

TEST_CASE("simulation: a trial borrows the caller's layout and allocator, its copies share them", "[simulation]") {
    const Layout l = line_layout({{1, false}, {5, false}, {9, false}}, 0, 10);
    const auto robot = make_robot(RobotKind::reactive, l);
    HumanModel external;
    external.motion.b = 0;
    // An allocator that counts its solves: the trial and its copy both use this one.
    struct Counting final : Allocator {
        std::unique_ptr<Allocator> inner = make_search_allocator();
        int solves = 0;
        Plan solve(const AllocationProblem& p) override {
            ++solves;
            return inner->solve(p);
        }
        std::string_view name() const override { return "counting"; }
    } counting;
    Trial trial(l, *robot, external, 3, &counting, {}, true);
    REQUIRE(trial.advance());
    CHECK(&trial.layout() == &l);
    const int before = counting.solves;
    CHECK(before > 0);
    Trial copy = trial;
    copy.decide(0, side_none);
    while (copy.advance()) copy.decide(copy.remaining().front(), side_none);
    CHECK(counting.solves > before);
    CHECK(&copy.layout() == &l);
}

namespace {

// What a trial reports: its events and plans.
struct TrialRecorder final : TrialObserver {
    std::vector<TrialEvent> events;
    std::vector<ReplanRecord> plans;
    void on_event(const TrialEvent& e) override { events.push_back(e); }
    void on_replan(const ReplanRecord& r) override {
        plans.push_back(r);
        plans.back().human = {}, plans.back().robot = {};  // the spans die with the call
    }
    std::vector<std::pair<double, TaskIndex>> robot_targets() const {
        std::vector<std::pair<double, TaskIndex>> out;
        for (const TrialEvent& e : events)
            if (e.kind == TrialEventKind::robot_target) out.emplace_back(e.t, e.task);
        return out;
    }
};

TrialResult run_with_latency(const Layout& layout, RobotKind robot, const HumanModel& human, double latency,
                             TrialRecorder& recorder) {
    auto allocator = make_search_allocator();
    auto policy = make_robot(robot, layout);
    TrialOptions options;
    options.replan_latency = latency;
    options.observer = &recorder;
    return run_trial(layout, *policy, human, 1, *allocator, options);
}

}  // namespace

// docs/model.md §6.10, by hand. Speed 1; the human at x = 0 does A (x = 4) then
// B (x = -4), straight; the robot starts at x = 1. The initial plan sends the
// robot to A (makespan 4, against 5 the other way); the oracle's re-plan at the
// human's pick of A sends it to B; at the pick of B (t = 4) the oracle forces B
// on the human and the robot has nothing left to do: it stops.
TEST_CASE("simulation: a re-plan latency delays the oracle's plans by hand", "[simulation]") {
    const Layout l = line_layout({{4, false}, {-4, false}}, 0, 1);
    const HumanModel human = straight_scripted({0, 1});
    using Targets = std::vector<std::pair<double, TaskIndex>>;

    SECTION("0: at once") {
        TrialRecorder rec;
        const TrialResult r = run_with_latency(l, RobotKind::oracle, human, 0, rec);
        CHECK(rec.robot_targets() == Targets{{0, 0}, {0, 1}});
        CHECK(r.completion_time == Approx(12));
        CHECK(r.human_single == 2);
        CHECK(r.replans == 2);
        // The robot stopped at t = 4 at x = 1 - 4 = -3.
        CHECK(rec.events.back().robot.x() == Approx(-3));
    }
    SECTION("1 s: the robot heads for A until t = 1, stops at t = 5") {
        TrialRecorder rec;
        const TrialResult r = run_with_latency(l, RobotKind::oracle, human, 1, rec);
        CHECK(rec.robot_targets() == Targets{{0, 0}, {1, 1}});
        REQUIRE(rec.plans.size() == 3);
        CHECK((rec.plans[1].t == 1 && rec.plans[1].computed_at == 0));
        CHECK((rec.plans[2].t == 5 && rec.plans[2].computed_at == 4));
        CHECK(r.completion_time == Approx(12));
        CHECK(r.human_single == 2);
        CHECK(r.replans == 2);
        // x = 2 at t = 1, then 4 s toward B: -2 when the plan of t = 4 takes effect.
        CHECK(rec.events.back().robot.x() == Approx(-2));
    }
    SECTION("3 s: the robot reaches A first and takes it from the human") {
        // At t = 3 the robot arrives at A as the first re-plan takes effect: the
        // arrival first (A done, contested: the human was on its way), then that
        // plan (B for the robot). The human's target vanished at (3, 0): it picks
        // B, 7 units away, and the oracle's re-plan of t = 3 stops the robot at
        // t = 6 at x = 4 - 3 = 1. The human completes B at 3 + 7 = 10.
        TrialRecorder rec;
        const TrialResult r = run_with_latency(l, RobotKind::oracle, human, 3, rec);
        CHECK(rec.robot_targets() == Targets{{0, 0}, {3, 1}});
        CHECK(r.robot_single == 1);
        CHECK(r.robot_contested == 1);
        CHECK(r.human_single == 1);
        CHECK(r.contested == 1);
        CHECK(r.completion_time == Approx(10));
        CHECK(r.replans == 2);
        CHECK(rec.events.back().robot.x() == Approx(1));
    }
}

TEST_CASE("simulation: with a re-plan latency one re-plan is computed at a time, each taking effect L later",
          "[simulation][property]") {
    std::mt19937_64 rng(test::property_seed + 23);
    const int cases = std::max(10, test::property_cases / 25);
    for (int c = 0; c < cases; ++c) {
        const Layout l = test::random_layout(rng, 6, 0.3);
        const double latency = std::uniform_real_distribution<double>(0.05, 2.0)(rng);
        for (RobotKind robot : all_robot_kinds) {
            INFO("case " << c << ", " << to_string(robot) << ", latency " << latency);
            TrialRecorder rec;
            HumanModel human;
            const TrialResult r = run_with_latency(l, robot, human, latency, rec);
            CHECK(r.status == TrialStatus::ok);
            CHECK(robot_uncontested(r) + human_uncontested(r) + r.contested == r.single_tasks);
            int counted = 0;
            double previous_effect = 0;
            for (const ReplanRecord& p : rec.plans) {
                if (!p.counted) {
                    CHECK(p.t == p.computed_at);  // the initial plan: at once
                    continue;
                }
                ++counted;
                CHECK(p.t == p.computed_at + latency);
                CHECK(p.computed_at >= previous_effect);  // none computed while another was pending
                previous_effect = p.t;
            }
            // A re-plan still pending when the trial ends is counted, never taken.
            CHECK(counted <= r.replans);
            CHECK(counted >= r.replans - 1);
        }
    }
}

TEST_CASE("simulation: an external robot goes where the caller says", "[simulation]") {
    // Singles at 3 and -3, the scripted human (straight) at 0 does 3 then -3; the robot at 10.
    const Layout l = line_layout({{3, false}, {-3, false}}, 0, 10);
    auto allocator = make_search_allocator();
    const auto robot = make_robot(RobotKind::fixed, l);
    TrialOptions options;
    options.external_robot = true;
    Trial trial(l, *robot, straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(trial.advance());
    REQUIRE(trial.robot_pending());
    CHECK(trial.time() == 0);
    CHECK_THROWS_AS(trial.advance(), Error);
    CHECK_THROWS_AS(trial.decide_robot(7), ParameterError);
    trial.decide_robot(0);  // toward 3, arriving at 7; the human takes it at 3
    REQUIRE(trial.advance());
    CHECK(trial.time() == Approx(3.0).margin(1e-12));
    CHECK(trial.robot_position().x() == Approx(7.0).margin(1e-12));
    trial.decide_robot(1);  // from 7 to -3, 10 units; the human gets there first, at 9
    CHECK(!trial.advance());
    CHECK(trial.result().completion_time == Approx(9.0).margin(1e-12));
    CHECK(trial.result().human_single == 2);
    CHECK(trial.belief().empty());  // the fixed robot has none

    // Told to stand, the robot is asked again when the human next arrives at a task.
    Trial stands(l, *robot, straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(stands.advance());
    CHECK_THROWS_AS(stands.decide_robot(-2), ParameterError);
    stands.decide_robot(-1);
    REQUIRE(stands.advance());
    CHECK(stands.time() == Approx(3.0).margin(1e-12));
    CHECK(stands.robot_position().x() == 10.0);
    stands.decide_robot(-1);
    CHECK(!stands.advance());
    CHECK(stands.result().completion_time == Approx(9.0).margin(1e-12));

    // The policy watches (a bayesian one keeps its belief) but does not move the robot.
    const auto bayesian = make_robot(RobotKind::bayesian, l);
    Trial watched(l, *bayesian, straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(watched.advance());
    watched.decide_robot(0);
    REQUIRE(watched.advance());
    CHECK(watched.time() == Approx(3.0).margin(1e-12));
    CHECK(watched.robot_position().x() == Approx(7.0).margin(1e-12));
    CHECK(watched.robot_target() == -1);
    REQUIRE(watched.belief().size() == 2);
    CHECK(watched.belief()[0] == 0.0);  // task 0 is done
    CHECK(watched.belief()[1] == Approx(1.0));
    watched.decide_robot(1);
    CHECK(!watched.advance());
    CHECK(watched.result().completion_time == Approx(9.0).margin(1e-12));

    // Joint tasks at 2 and 7: the human waits on 2 from t = 2, the robot (sent to 7) from 3: a
    // deadlock, the caller's to answer; staying is answered once, then the robot is sent to 2.
    const Layout j = line_layout({{2, true}, {7, true}}, 0, 10);
    Trial both(j, *robot, straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(both.advance());
    both.decide_robot(1);
    REQUIRE(both.advance());
    CHECK(both.time() == Approx(3.0).margin(1e-12));
    CHECK(both.robot_waits_on() == 1);
    CHECK(both.human_waits_on() == 0);
    Trial leaves = both;   // a copy at the decision point
    both.decide_robot(1);  // stays: the human never leaves either, so the trial runs to its time limit
    CHECK(!both.advance());
    CHECK(both.result().status == TrialStatus::failed);
    leaves.decide_robot(0);  // to 2 (at 8, J1 done), then, asked again, to 7 with the human (13)
    REQUIRE(leaves.advance());
    CHECK(leaves.time() == Approx(8.0).margin(1e-12));
    leaves.decide_robot(1);
    CHECK(!leaves.advance());
    CHECK(leaves.result().completion_time == Approx(13.0).margin(1e-12));
}

TEST_CASE("simulation: the watching robot's belief is the bayesian robot's, and it never re-plans", "[simulation]") {
    // Both watch an external robot moved the same way, so their trials are the same;
    // the bayesian one re-plans (ignored), the watching one must not.
    struct Beliefs final : TrialObserver {
        std::vector<std::vector<double>> at_steps;
        void on_step(const TrialStep& s) override { at_steps.emplace_back(s.belief.begin(), s.belief.end()); }
    };
    std::mt19937_64 rng(test::property_seed + 41);
    auto allocator = make_search_allocator();
    HumanModel human;  // sees-robot, the paper's
    int decisions = 0, bayesian_replans = 0;
    for (int c = 0; c < 20; ++c) {
        const Layout l = test::random_layout(rng, 5, 0.4);
        const auto bayesian = make_robot(RobotKind::bayesian, l);
        const auto watching = make_watching_robot(l, true);
        Beliefs seen_b, seen_w;
        TrialOptions ob, ow;
        ob.external_robot = ow.external_robot = true;
        ob.observer = &seen_b, ow.observer = &seen_w;
        Trial tb(l, *bayesian, human, 100 + c, allocator.get(), ob);
        Trial tw(l, *watching, human, 100 + c, allocator.get(), ow);
        while (true) {
            const bool more_b = tb.advance(), more_w = tw.advance();
            REQUIRE(more_b == more_w);
            const auto bb = tb.belief(), bw = tw.belief();
            REQUIRE(std::vector<double>(bb.begin(), bb.end()) == std::vector<double>(bw.begin(), bw.end()));
            if (!more_b) break;
            REQUIRE(tb.robot_pending());
            const auto left = tb.remaining();
            const TaskIndex pick = left[static_cast<std::size_t>(decisions++) % left.size()];
            tb.decide_robot(pick), tw.decide_robot(pick);
        }
        CHECK(seen_b.at_steps == seen_w.at_steps);
        CHECK(tb.result().completion_time == tw.result().completion_time);
        CHECK(tw.result().replans == 0);  // the initial plan is not counted
        bayesian_replans += tb.result().replans;
    }
    CHECK(decisions > 40);
    CHECK(bayesian_replans > 20);
    const auto blind = make_watching_robot(test::random_layout(rng, 4, 0.3), false);
    CHECK(blind->belief().empty());
    CHECK(!blind->observes());
}

TEST_CASE("simulation: an external robot asked at the human's arrivals and at every step", "[simulation]") {
    const Layout l = line_layout({{3, false}, {-3, false}}, 0, 10);
    auto allocator = make_search_allocator();
    const auto robot = make_watching_robot(l, false);
    TrialOptions options;
    options.external_robot = true;
    options.robot_decisions = RobotDecisions::at_human_arrivals;
    Trial trial(l, *robot, straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(trial.advance());
    CHECK(trial.robot_asked() == RobotAsked::idle);
    trial.decide_robot(1);  // from 10 toward -3
    REQUIRE(trial.advance());
    CHECK(trial.robot_asked() == RobotAsked::human_arrived);  // the human completed task 0 at 3
    CHECK(trial.time() == Approx(3.0).margin(1e-12));
    CHECK(trial.robot_position().x() == Approx(7.0).margin(1e-12));
    CHECK(trial.robot_target() == 1);
    trial.decide_robot(1);  // keeps going: the human gets there first, at 9
    CHECK(!trial.advance());
    CHECK(trial.result().completion_time == Approx(9.0).margin(1e-12));
    CHECK(trial.result().human_single == 2);

    // Every step: asked each dt; keeping the target while waiting is not an answer to a later deadlock.
    options.robot_decisions = RobotDecisions::every_step;
    const Layout j = line_layout({{2, true}, {7, true}}, 0, 8);
    Trial steps(j, *robot, straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(steps.advance());
    steps.decide_robot(1);  // 7, reached at 1
    int asked = 0;
    while (steps.advance() && steps.robot_asked() == RobotAsked::step) {
        ++asked;
        CHECK(steps.time() == Approx(0.05 * asked).margin(1e-12));
        steps.decide_robot(steps.robot_target());
    }
    CHECK(steps.robot_asked() == RobotAsked::deadlock);  // the human waits on 2 from t = 2
    CHECK(steps.time() == Approx(2.0).margin(1e-12));
    CHECK(asked == 39);  // 0.05 to 1.95
    CHECK(to_string(steps.robot_asked()) == "deadlock");
}

TEST_CASE("simulation: an external robot's choices are those that can lead to the end", "[simulation]") {
    auto allocator = make_search_allocator();
    TrialOptions options;
    options.external_robot = true;
    using Choices = std::vector<TaskIndex>;

    // Joint tasks at 2 and 7: in the deadlock (the human on 2, the robot on 7) neither staying nor
    // standing can end the trial; going to 2 can.
    const Layout j = line_layout({{2, true}, {7, true}}, 0, 10);
    const auto robot = make_watching_robot(j, false);
    Trial both(j, *robot, straight_scripted({0, 1}), 1, allocator.get(), options);
    CHECK(both.robot_choices().empty());  // nothing pending yet
    REQUIRE(both.advance());
    CHECK(both.robot_choices() == Choices{0, 1, -1});  // the human moves: standing waits for its arrival
    both.decide_robot(1);
    REQUIRE(both.advance());
    REQUIRE(both.robot_asked() == RobotAsked::deadlock);
    CHECK(both.robot_choices() == Choices{0});

    // Told to stand while the human walks to joint 2: asked again when it waits there, and then
    // standing is no choice (it would wait for an arrival that never comes).
    Trial stands(j, *robot, straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(stands.advance());
    stands.decide_robot(-1);
    REQUIRE(stands.advance());
    CHECK(stands.time() == Approx(2.0).margin(1e-12));
    CHECK(stands.robot_asked() == RobotAsked::idle);
    CHECK(stands.human_waits_on() == 0);
    CHECK(stands.robot_choices() == Choices{0, 1});

    // The optimal human leaves singles at 9 and 11 to the robot (at 10): it has nothing to do, so
    // standing is no choice; stood all the same, the robot is asked again at once.
    const Layout s = line_layout({{9, false}, {11, false}}, 0, 10);
    HumanModel optimal;
    optimal.kind = HumanKind::optimal;
    optimal.motion.b = 0;
    Trial idle(s, *make_watching_robot(s, false), optimal, 1, allocator.get(), options);
    REQUIRE(idle.advance());
    CHECK(idle.robot_choices() == Choices{0, 1});
    idle.decide_robot(-1);
    REQUIRE(idle.advance());
    CHECK(idle.time() == 0.0);
    CHECK(idle.robot_asked() == RobotAsked::idle);
    idle.decide_robot(0);  // at 9 at t = 1, where the human looks again after the robot's decision
    REQUIRE(idle.advance());
    CHECK(idle.time() == Approx(1.0).margin(1e-12));
    CHECK(idle.robot_choices() == Choices{1, -1});  // its pick is to come
    idle.decide_robot(-1);                          // it picks nothing: the robot is asked again
    REQUIRE(idle.advance());
    CHECK(idle.time() == Approx(1.0).margin(1e-12));
    CHECK(idle.robot_asked() == RobotAsked::idle);
    CHECK(idle.robot_choices() == Choices{1});
    idle.decide_robot(1);
    CHECK(!idle.advance());
    CHECK(idle.result().completion_time == Approx(3.0).margin(1e-12));
    CHECK(idle.result().robot_single == 2);

    // In a deadlock among three joint tasks, neither staying nor the third: the robot would only
    // wait again.
    const Layout j3 = line_layout({{2, true}, {7, true}, {9, true}}, 0, 10);
    Trial three(j3, *make_watching_robot(j3, false), straight_scripted({0, 1, 2}), 1, allocator.get(), options);
    REQUIRE(three.advance());
    CHECK(three.robot_choices() == Choices{0, 1, 2, -1});
    three.decide_robot(1);
    REQUIRE(three.advance());
    REQUIRE(three.robot_asked() == RobotAsked::deadlock);
    CHECK(three.robot_choices() == Choices{0});
    const Layout mixed = line_layout({{2, true}, {7, true}, {-3, false}}, 0, 10);
    Trial single(mixed, *make_watching_robot(mixed, false), straight_scripted({0, 1, 2}), 1, allocator.get(), options);
    REQUIRE(single.advance());
    single.decide_robot(1);
    REQUIRE(single.advance());
    REQUIRE(single.robot_asked() == RobotAsked::deadlock);
    CHECK(single.robot_choices() == Choices{0, 2});  // a single task stays a choice

    // At the human's arrival its pick comes after the robot's decision: standing is a choice then.
    options.robot_decisions = RobotDecisions::at_human_arrivals;
    const Layout l = line_layout({{3, false}, {-3, false}}, 0, 10);
    Trial arrival(l, *make_watching_robot(l, false), straight_scripted({0, 1}), 1, allocator.get(), options);
    REQUIRE(arrival.advance());
    arrival.decide_robot(1);
    REQUIRE(arrival.advance());
    REQUIRE(arrival.robot_asked() == RobotAsked::human_arrived);
    CHECK(arrival.robot_choices() == Choices{1, -1});

    // A task ends a stand: the robot, asked at a step after it stood, is asked again the moment
    // that task is done (the human still on its way), not at the next step.
    options.robot_decisions = RobotDecisions::every_step;
    const Layout near = line_layout({{9.5, false}, {-3, false}}, 0, 10);
    Trial steps(near, *make_watching_robot(near, false), straight_scripted({1, 0}), 1, allocator.get(), options);
    REQUIRE(steps.advance());
    steps.decide_robot(-1);
    REQUIRE(steps.advance());
    REQUIRE(steps.robot_asked() == RobotAsked::step);
    steps.decide_robot(0);  // 0.5 away: done at 0.55
    while (steps.advance() && steps.robot_asked() == RobotAsked::step) steps.decide_robot(0);
    CHECK(steps.robot_asked() == RobotAsked::idle);
    CHECK(steps.time() == Approx(0.55).margin(1e-12));
}
