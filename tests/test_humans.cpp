// The human who sees the robot, the paper's counting of contested tasks,
// participants who differ and common random numbers (docs/model.md §3, §7, §8).

#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/simulation.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace hrc;

namespace {

using test::inf;

/// Every decision of `trials` random trials, with the layout each was made on.
struct Logged {
    std::vector<Layout> layouts;
    std::vector<std::pair<std::size_t, HumanDecision>> decisions;  // layout index, decision
};

Logged log_decisions(const HumanModel& human, RobotKind robot, int trials, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Logged out;
    auto allocator = make_search_allocator();
    TrialOptions options;
    options.record_decisions = true;
    for (int k = 0; k < trials; ++k) {
        out.layouts.push_back(test::random_layout(rng, 6, 0.4));
        const Layout& l = out.layouts.back();
        auto policy = make_robot(robot, l);
        const TrialResult r = run_trial(l, *policy, human, seed + static_cast<std::uint64_t>(k), *allocator, options);
        REQUIRE(r.status == TrialStatus::ok);
        for (const HumanDecision& d : r.decisions) out.decisions.emplace_back(out.layouts.size() - 1, d);
    }
    return out;
}

/// The choice probabilities of docs/model.md §3.2, §3.9, computed here from the formula.
std::vector<double> choice_probabilities(const Layout& l, const HumanDecision& d, double beta, double penalty) {
    const bool avoid = d.robot_target_visible && d.robot_target >= 0 && d.remaining.size() > 1 &&
                       !is_joint(l.tasks[static_cast<std::size_t>(d.robot_target)]);
    std::vector<double> p;
    double sum = 0;
    for (TaskIndex t : d.remaining) {
        const double dist = (l.tasks[static_cast<std::size_t>(t)].pos - d.human).norm();
        const bool penalised = avoid && t == d.robot_target;
        const double w = penalised && penalty == inf ? 0.0 : std::exp(-beta * (dist + (penalised ? penalty : 0.0)));
        p.push_back(w);
        sum += w;
    }
    for (double& x : p) x /= sum;
    return p;
}

/// Observed against expected counts of "chose the robot's visible one-agent
/// target" and of "chose the nearest task", summed over decisions.
struct Calibration {
    double observed_visible = 0, expected_visible = 0, var_visible = 0;
    double observed_nearest = 0, expected_nearest = 0, var_nearest = 0;
    int informative = 0;  // decisions with a visible one-agent target among several tasks
};

Calibration calibrate(const Logged& log, double beta, double penalty) {
    Calibration c;
    for (const auto& [li, d] : log.decisions) {
        const Layout& l = log.layouts[li];
        const auto p = choice_probabilities(l, d, beta, penalty);
        std::size_t nearest = 0;
        for (std::size_t i = 0; i < d.remaining.size(); ++i) {
            const auto dist = [&](std::size_t k) {
                return (l.tasks[static_cast<std::size_t>(d.remaining[k])].pos - d.human).norm();
            };
            if (dist(i) < dist(nearest)) nearest = i;
        }
        c.observed_nearest += d.chosen == d.remaining[nearest] ? 1 : 0;
        c.expected_nearest += p[nearest];
        c.var_nearest += p[nearest] * (1 - p[nearest]);
        for (std::size_t i = 0; i < d.remaining.size(); ++i) {
            if (!(d.robot_target_visible && d.remaining[i] == d.robot_target && d.remaining.size() > 1 &&
                  !is_joint(l.tasks[static_cast<std::size_t>(d.robot_target)])))
                continue;
            ++c.informative;
            c.observed_visible += d.chosen == d.remaining[i] ? 1 : 0;
            c.expected_visible += p[i];
            c.var_visible += p[i] * (1 - p[i]);
        }
    }
    return c;
}

}  // namespace

TEST_CASE("humans: the sees-robot human never takes the robot's visible one-agent target", "[humans]") {
    HumanModel human;  // the default: sees-robot, infinite penalty
    REQUIRE(human.kind == HumanKind::sees_robot);
    REQUIRE(human.avoid_penalty == inf);
    for (RobotKind robot : all_robot_kinds) {
        INFO(to_string(robot));
        const Logged log = log_decisions(human, robot, 60, 11);
        int avoided = 0, last_task = 0;
        for (const auto& [li, d] : log.decisions) {
            const Layout& l = log.layouts[li];
            if (!(d.robot_target_visible && d.robot_target >= 0 &&
                  !is_joint(l.tasks[static_cast<std::size_t>(d.robot_target)])))
                continue;
            const bool there = std::find(d.remaining.begin(), d.remaining.end(), d.robot_target) != d.remaining.end();
            if (!there) continue;
            if (d.remaining.size() == 1) {
                CHECK(d.chosen == d.robot_target);  // the only task left: the human takes it
                ++last_task;
            } else {
                CHECK(d.chosen != d.robot_target);
                ++avoided;
            }
        }
        CHECK(avoided > 0);  // the situation arises, so the check above is not empty
        (void)last_task;
    }
}

TEST_CASE("humans: the blind human does take the robot's visible target sometimes", "[humans]") {
    HumanModel human;
    human.kind = HumanKind::boltzmann;
    const Logged log = log_decisions(human, RobotKind::reactive, 60, 11);
    const Calibration c = calibrate(log, human.beta_choice, 0.0);
    REQUIRE(c.informative > 20);
    CHECK(c.observed_visible > 0);
}

TEST_CASE("humans: choices follow the Boltzmann probabilities with and without a finite penalty",
          "[humans][property]") {
    // The engine's draws against the formula, recomputed here: the number of
    // decisions that chose the robot's visible target, and the nearest task,
    // are sums of independent Bernoulli draws with known probabilities.
    for (const auto& [kind, penalty] : {std::pair{HumanKind::boltzmann, 0.0}, std::pair{HumanKind::sees_robot, 1.5}}) {
        HumanModel human;
        human.kind = kind;
        human.avoid_penalty = penalty;
        human.beta_choice = 0.8;
        const Logged log = log_decisions(human, RobotKind::reactive, 400, 23);
        const Calibration c = calibrate(log, human.beta_choice, penalty);
        INFO("penalty " << penalty << ": visible " << c.observed_visible << " vs " << c.expected_visible << ", nearest "
                        << c.observed_nearest << " vs " << c.expected_nearest);
        REQUIRE(c.informative > 100);
        CHECK(std::abs(c.observed_visible - c.expected_visible) < 4 * std::sqrt(c.var_visible));
        CHECK(std::abs(c.observed_nearest - c.expected_nearest) < 4 * std::sqrt(c.var_nearest));
        // And the penalty matters: the blind probabilities do not fit the penalised draws.
        if (penalty > 0) {
            const Calibration blind = calibrate(log, human.beta_choice, 0.0);
            CHECK(std::abs(blind.observed_visible - blind.expected_visible) > 4 * std::sqrt(blind.var_visible));
        }
    }
}

TEST_CASE("humans: a target the robot takes at this instant cannot be seen yet", "[humans]") {
    // At the start the robot's first target is set at t = 0, with the human's pick.
    const Logged log = log_decisions(HumanModel{}, RobotKind::reactive, 30, 5);
    int first = 0;
    for (const auto& [li, d] : log.decisions)
        if (d.t == 0) {
            ++first;
            CHECK_FALSE(d.robot_target_visible);
            CHECK(d.robot_target >= 0);  // it has one: the initial plan's
        }
    CHECK(first == 30);

    // By hand: the human at (0,0), the robot at (6,0); one-agent tasks t0 at
    // (1,0), t1 at (4,0), t2 at (1,4). The optimal plan: the robot takes t1
    // (t = 2), the human t0 (t = 1) then t2 (t = 5). The human takes t0 first
    // (nearest; beta is huge). At t = 1 it picks again: the robot has been
    // moving to t1 since t = 0, so t1 is visible. The blind human takes the
    // nearer t1 (3 units against 4) and loses the race (the robot is there at
    // t = 2): a task the robot completes while the human moves toward it. The
    // sees-robot human takes t2 instead.
    Layout l;
    l.name = "hand";
    l.human = Vec2(0, 0);
    l.robot = Vec2(6, 0);
    l.tasks = {{"t0", TaskKind::single, Vec2(1, 0)},
               {"t1", TaskKind::single, Vec2(4, 0)},
               {"t2", TaskKind::single, Vec2(1, 4)}};
    auto allocator = make_search_allocator();
    TrialOptions options;
    options.record_decisions = true;
    for (RobotKind robot : {RobotKind::fixed, RobotKind::reactive}) {
        for (HumanKind kind : {HumanKind::sees_robot, HumanKind::boltzmann}) {
            INFO(to_string(robot) << ", " << to_string(kind));
            HumanModel human;
            human.kind = kind;
            human.beta_choice = 200;
            human.motion.b = 0;
            auto policy = make_robot(robot, l);
            const TrialResult r = run_trial(l, *policy, human, 1, *allocator, options);
            REQUIRE(r.decisions.size() >= 2);
            CHECK(r.decisions[0].chosen == 0);
            CHECK(r.decisions[1].t == Approx(1.0));
            CHECK(r.decisions[1].robot_target == 1);
            CHECK(r.decisions[1].robot_target_visible);
            CHECK(r.robot_single == 1);
            CHECK(r.human_single == 2);
            if (kind == HumanKind::sees_robot) {
                CHECK(r.decisions[1].chosen == 2);
                CHECK(r.contested == 0);
                CHECK(r.completion_time == Approx(5.0));
            } else {
                CHECK(r.decisions[1].chosen == 1);
                CHECK(r.contested == 1);
                CHECK(r.robot_contested == 1);
                CHECK(robot_uncontested(r) == 0);
                CHECK(human_uncontested(r) == 2);
            }
        }
    }
}

TEST_CASE("humans: contested tasks split by who completed them", "[humans][property]") {
    std::mt19937_64 rng(3);
    auto allocator = make_search_allocator();
    int contested = 0;
    for (int k = 0; k < 200; ++k) {
        const Layout l = test::random_layout(rng, 6, 0.3);
        for (RobotKind robot : all_robot_kinds) {
            HumanModel human;
            human.kind = k % 2 ? HumanKind::boltzmann : HumanKind::sees_robot;
            auto policy = make_robot(robot, l);
            const TrialResult r = run_trial(l, *policy, human, static_cast<std::uint64_t>(k), *allocator);
            CHECK(r.robot_contested + r.human_contested + r.both_single == r.contested);
            CHECK(robot_uncontested(r) >= 0);
            CHECK(human_uncontested(r) >= 0);
            CHECK(robot_uncontested(r) + human_uncontested(r) + r.contested == r.single_tasks);
            contested += r.contested;
        }
    }
    CHECK(contested > 0);
}

TEST_CASE("humans: participants draw their own parameters once", "[humans][experiment]") {
    ExperimentSettings s;
    s.participants = 4000;
    s.human.motion.b = 0.35;
    s.spread = {0.3, 0.2};
    double sum = 0, sum2 = 0, sum_b = 0;
    for (int p = 0; p < s.participants; ++p) {
        const ParticipantParams a = participant_params(s, p);
        const ParticipantParams again = participant_params(s, p);
        REQUIRE(a.beta_choice == again.beta_choice);
        const double z = std::log(a.beta_choice / calibrated_beta_choice_median);
        sum += z;
        sum2 += z * z;
        sum_b += std::log(a.bezier_b / 0.35);
    }
    const double n = s.participants, mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    CHECK(std::abs(mean) < 4 * 0.3 / std::sqrt(n));  // the median, 1.35 (docs/model.md §8.4)
    CHECK(sd == Approx(0.3).epsilon(0.05));
    CHECK(std::abs(sum_b / n) < 4 * 0.2 / std::sqrt(n));

    // Turning the b spread on does not change beta's draws; spread 0: all alike.
    ExperimentSettings no_b = s;
    no_b.spread.bezier_b = 0;
    CHECK(participant_params(no_b, 7).beta_choice == participant_params(s, 7).beta_choice);
    CHECK(participant_params(no_b, 7).bezier_b == 0.35);
    ExperimentSettings alike = s;
    alike.spread = {0, 0};
    CHECK(participant_params(alike, 7).beta_choice == 1.35);

    // Every trial of a participant carries its parameters.
    std::mt19937_64 rng(1);
    std::vector<NamedLayout> layouts{{"a", test::random_layout(rng, 5, 0.4)}, {"b", test::random_layout(rng, 5, 0.4)}};
    s.participants = 3;
    for (const TrialSpec& t : make_trials(s, layouts))
        CHECK(t.human.beta_choice == participant_params(s, t.participant).beta_choice);
    s.spread.beta_choice = -1;
    CHECK_THROWS_AS(make_trials(s, layouts), ParameterError);
}

TEST_CASE("humans: a fraction of participants avoid the robot, the others race it", "[humans][experiment]") {
    constexpr double inf = std::numeric_limits<double>::infinity();
    ExperimentSettings s;
    s.participants = 4000;
    ExperimentSettings all = s, some = s, more = s;
    some.spread.avoiders = 0.3;
    more.spread.avoiders = 0.6;
    int avoiders = 0;
    for (int p = 0; p < s.participants; ++p) {
        const ParticipantParams a = participant_params(some, p);
        // The uniform is drawn after the two normals: beta and b as without it.
        REQUIRE(a.beta_choice == participant_params(all, p).beta_choice);
        REQUIRE(a.bezier_b == participant_params(all, p).bezier_b);
        REQUIRE(participant_params(all, p).avoid_penalty == inf);
        REQUIRE((a.avoid_penalty == inf || a.avoid_penalty == 0));
        avoiders += a.avoid_penalty == inf;
        // One uniform per participant: an avoider at 0.3 is one at 0.6 too.
        if (a.avoid_penalty == inf) REQUIRE(participant_params(more, p).avoid_penalty == inf);
    }
    const double n = s.participants;
    CHECK(std::abs(avoiders / n - 0.3) < 4 * std::sqrt(0.3 * 0.7 / n));
    ExperimentSettings none = s;
    none.spread.avoiders = 0;
    none.human.avoid_penalty = 2;
    CHECK(participant_params(none, 3).avoid_penalty == 0);
    none.spread.avoiders = 1;
    CHECK(participant_params(none, 3).avoid_penalty == 2);
    CHECK(participant_human(s.human, {1.2, 0.3, 0}).avoid_penalty == 0);

    // A racer chooses as the blind human: the same trial, draw for draw.
    HumanModel racer = s.human, blind = s.human;
    racer.avoid_penalty = 0;
    blind.kind = HumanKind::boltzmann;
    for (RobotKind robot : {RobotKind::fixed, RobotKind::bayesian}) {
        const Logged a = log_decisions(racer, robot, 10, 77), b = log_decisions(blind, robot, 10, 77);
        REQUIRE(a.decisions.size() == b.decisions.size());
        for (std::size_t k = 0; k < a.decisions.size(); ++k) {
            CHECK(a.decisions[k].second.chosen == b.decisions[k].second.chosen);
            CHECK(a.decisions[k].second.t == b.decisions[k].second.t);
        }
    }

    ExperimentSettings bad = s;
    bad.spread.avoiders = 1.5;
    CHECK_THROWS_WITH(validate(bad), Catch::Matchers::Contains("avoiders 1.5"));
    bad.spread.avoiders = std::nan("");
    CHECK_THROWS_AS(validate(bad), ParameterError);
    bad.spread.avoiders = 0.5;
    bad.human.kind = HumanKind::boltzmann;
    try {
        validate(bad);
        FAIL("a fraction of avoiders among blind humans was accepted");
    } catch (const ParameterError& e) {
        CHECK(e.parameter() == "avoiders");
        CHECK_THAT(e.what(), Catch::Matchers::Contains("sees-robot"));
    }
}

TEST_CASE("humans: common random numbers give every robot the same person", "[humans][experiment]") {
    std::mt19937_64 rng(9);
    std::vector<NamedLayout> layouts;
    for (int k = 0; k < 6; ++k) {
        std::string name = "l";
        name += std::to_string(k);  // not "l" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
        layouts.push_back({name, test::random_layout(rng, 6, 0.4)});
    }
    ExperimentSettings s;
    s.design = Design::all;
    s.participants = 4;
    s.common_random_numbers = true;
    s.trial.record_decisions = true;
    const auto trials = make_trials(s, layouts);
    std::vector<TrialRow> rows(trials.size());
    RunCallbacks cb;
    cb.on_row = [&](std::size_t i, const TrialRow& row) { rows[i] = row; };
    run_trials(
        s, layouts, trials, 1, [] { return make_search_allocator(); }, cb);
    // Trials come participant, layout, then the four robots: the same seed and
    // the same first choice (made at t = 0, before anything differs).
    for (std::size_t i = 0; i < rows.size(); i += 4)
        for (std::size_t k = 1; k < 4; ++k) {
            CHECK(rows[i + k].spec.seed == rows[i].spec.seed);
            REQUIRE(!rows[i + k].result.decisions.empty());
            CHECK(rows[i + k].result.decisions[0].chosen == rows[i].result.decisions[0].chosen);
        }
    // Without them every robot has its own stream.
    s.common_random_numbers = false;
    const auto own = make_trials(s, layouts);
    CHECK(own[0].seed != own[1].seed);
    CHECK(trial_seed(1, 0, "a", std::nullopt) == trial_seed(1, 0, "a", std::nullopt));
    CHECK(trial_seed(1, 0, "a", std::nullopt) != trial_seed(1, 0, "a", RobotKind::fixed));
}

TEST_CASE("humans: the avoidance penalty is checked", "[humans]") {
    Layout l;
    l.tasks = {{"a", TaskKind::single, Vec2(1, 0)}};
    HumanModel h;
    h.avoid_penalty = -1;
    CHECK_THROWS_AS(validate_trial(l, h, {}), ParameterError);
    h.avoid_penalty = std::nan("");
    CHECK_THROWS_AS(validate_trial(l, h, {}), ParameterError);
    h.avoid_penalty = inf;
    CHECK_NOTHROW(validate_trial(l, h, {}));
    CHECK(parse_human_kind("sees-robot") == HumanKind::sees_robot);
    CHECK(to_string(HumanKind::sees_robot) == "sees-robot");
}

TEST_CASE("humans: parse_task_order reads a scripted order and names what is wrong", "[humans]") {
    Layout l;
    l.name = "four";
    for (const char* id : {"a", "b", "c", "d"}) l.tasks.push_back({id, TaskKind::single, Vec2(1, 1)});
    CHECK(parse_task_order(l, "c,a,d,b", "four.json") == std::vector<TaskIndex>{2, 0, 3, 1});
    const auto message = [&](std::string_view text) {
        try {
            parse_task_order(l, text, "four.json");
        } catch (const ParameterError& e) {
            CHECK(e.parameter() == "order");
            return std::string(e.what());
        }
        return std::string("(parsed)");
    };
    CHECK(message("a,b,a,c,d") == "order: task \"a\" is listed twice");
    CHECK(message("a,b,c") ==
          "order: 1 task(s) of four.json are not in it (d): a scripted human does every task, in the order given");
    CHECK(message("a,b,,c,d").starts_with("order: unknown task id \"\" (layout \"four\" has \"a\", \"b\""));
    CHECK(message("a,b,c,d,") == "(parsed)");  // a trailing comma ends the list, as std::getline splits
}
