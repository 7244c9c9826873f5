// hrc/trial_setup.hpp: the parameter table, the one check of which human and
// robot take which parameter (against a brute force over every kind), and
// TrialSetup against the engine run by hand.

#include "hrc/allocator_factory.hpp"
#include "hrc/trial_setup.hpp"

#include "test_support.hpp"

#include <set>
#include <string>

using namespace hrc;

namespace {

// Which humans take a parameter, written out by hand from docs/model.md §3 (not from the table).
bool takes_by_hand(std::string_view p, HumanKind k) {
    const bool chooser = k == HumanKind::boltzmann || k == HumanKind::sees_robot || k == HumanKind::steering;
    const bool sampled = k == HumanKind::steering || k == HumanKind::trajectory;
    if (p == "alpha") return k == HumanKind::epsilon;
    if (p == "order") return k == HumanKind::scripted;
    if (p == "trajectory") return k == HumanKind::trajectory;
    if (p == "beta_choice" || p == "beta_choice spread") return chooser;
    if (p == "avoidance penalty") return k == HumanKind::sees_robot || k == HumanKind::steering;
    if (p == "step beta" || p == "change rate") return k == HumanKind::steering;
    if (p == "reach radius") return sampled;
    if (p == "bezier a" || p == "bezier b" || p == "straight" || p == "bezier_b spread") return !sampled;
    return true;
}

}  // namespace

TEST_CASE("trial setup: the table's names are unique in every spelling and found back", "[trial_setup]") {
    for (Spelling s : {Spelling::library, Spelling::cli, Spelling::python}) {
        std::set<std::string_view> seen;
        for (const TrialParameter& p : trial_parameters()) {
            const std::string_view name = spelled(p, s);
            INFO(name);
            CHECK(seen.insert(name).second);
            CHECK(find_trial_parameter(name, s) == &p);
        }
    }
    CHECK(find_trial_parameter("--beta-choice", Spelling::cli)->name == "beta_choice");
    CHECK(find_trial_parameter("time_limit", Spelling::python)->option == "--trial-time-limit");
    CHECK(find_trial_parameter("nobody") == nullptr);
    CHECK_THROWS_AS(trial_parameter("nobody"), LogicError);
}

TEST_CASE("trial setup: a numeric parameter's get and set reach the settings' field", "[trial_setup]") {
    for (const TrialParameter& p : trial_parameters()) {
        if (!p.set) continue;
        INFO(p.name);
        TrialSettings s;
        const TrialSettings before = s;
        p.set(s, 7);
        CHECK(p.get(s) == 7);
        CHECK(p.get(before) != 7);  // a field of its own: the defaults are not 7
        // Exactly one parameter's value changed.
        int changed = 0;
        for (const TrialParameter& q : trial_parameters())
            if (q.get && q.get(s) != q.get(before)) ++changed;
        CHECK(changed == 1);
    }
    TrialSettings s;
    trial_parameter("beta_choice").set(s, 2.5);
    trial_parameter("time limit").set(s, 12);
    trial_parameter("headings").set(s, 16);
    CHECK(s.human.beta_choice == 2.5);
    CHECK(s.trial.time_limit == 12);
    CHECK(s.inference.headings == 16);
}

TEST_CASE("trial setup: a parameter the human does not take is refused, by brute force", "[trial_setup]") {
    for (const TrialParameter& p : trial_parameters()) {
        if (p.bayesian) continue;
        for (HumanKind k : all_human_kinds) {
            // An experiment runs neither the scripted nor the trajectory human (each needs one layout's input).
            if (p.experiment && (k == HumanKind::scripted || k == HumanKind::trajectory)) continue;
            INFO(p.name << " with the " << to_string(k) << " human");
            // What the human needs given too, so that only the parameter itself can be refused.
            std::vector<std::string_view> given = {p.name};
            if (k == HumanKind::scripted && p.name != "order") given.push_back("order");
            if (k == HumanKind::trajectory && p.name != "trajectory") given.push_back("trajectory");
            bool refused = false;
            try {
                if (p.experiment) {
                    ExperimentSettings e;
                    e.human.kind = k;
                    check_parameters_apply(e, given, Spelling::cli);
                } else {
                    TrialSettings s;
                    s.human.kind = k;
                    check_parameters_apply(s, given, Spelling::cli);
                }
            } catch (const ParameterError& e) {
                refused = true;
                CHECK(e.parameter() == p.name);
                CHECK(std::string(e.what()).starts_with(std::string(p.option) + ": "));
            }
            CHECK(refused == !takes_by_hand(p.name, k));
        }
    }
}

TEST_CASE("trial setup: the refusals' words, by hand, in each front-end's terms", "[trial_setup]") {
    TrialSettings s;  // the sees-robot human, the fixed robot
    const std::string_view alpha[] = {"alpha"};
    CHECK_THROWS_WITH(check_parameters_apply(s, alpha, Spelling::cli),
                      "--alpha: only the epsilon human has alpha (--human is sees-robot; add --human epsilon)");
    CHECK_THROWS_WITH(check_parameters_apply(s, alpha, Spelling::python),
                      "alpha: only the epsilon human has alpha (human is sees-robot; add human=\"epsilon\")");
    const std::string_view gamma[] = {"gamma"};
    CHECK_THROWS_WITH(check_parameters_apply(s, gamma, Spelling::cli),
                      "--gamma: only the bayesian robot infers goals (--robot is fixed)");
    CHECK_THROWS_WITH(check_parameters_apply(s, gamma, Spelling::python, {"a Python policy", false}),
                      "gamma: only the bayesian robot infers goals (robot is a Python policy)");
    CHECK_NOTHROW(check_parameters_apply(s, gamma, Spelling::python, {"the agent", true}));
    s.robot = RobotKind::bayesian;
    CHECK_NOTHROW(check_parameters_apply(s, gamma, Spelling::cli));
    s.human.kind = HumanKind::steering;
    const std::string_view b[] = {"bezier b"};
    CHECK_THROWS_WITH(check_parameters_apply(s, b, Spelling::cli),
                      "--bezier-b: the steering human does not move on Bezier paths (docs/model.md §3.10)");
    s.human.kind = HumanKind::scripted;
    CHECK_THROWS_WITH(check_parameters_apply(s, {}, Spelling::cli),
                      "--human scripted needs --order: every task id once, in order");
    CHECK_THROWS_WITH(check_parameters_apply(s, {}, Spelling::python),
                      "human=\"scripted\" needs order: every task id once, in order");
    ExperimentSettings e;
    e.human.kind = HumanKind::scripted;
    const std::string_view order[] = {"order"};
    CHECK_THROWS_WITH(check_parameters_apply(e, order, Spelling::cli),
                      Catch::StartsWith("--order: an experiment runs many layouts"));
}

TEST_CASE("trial setup: a library error in each front-end's terms", "[trial_setup]") {
    const ParameterError limit("time limit", "time limit 0 must be > 0 seconds");
    CHECK(spelled_message(limit, Spelling::cli) == "--trial-time-limit 0 must be > 0 seconds");
    CHECK(spelled_message(limit, Spelling::python) == "time_limit 0 must be > 0 seconds");
    CHECK(spelled_message(limit, Spelling::library) == "time limit 0 must be > 0 seconds");
    const ParameterError other("nobody", "nobody knows");
    CHECK(spelled_message(other, Spelling::cli) == "nobody knows");
}

TEST_CASE("trial setup: a re-plan latency below the engine's instant is refused", "[trial_setup]") {
    TrialOptions o;
    o.replan_latency = 1e-12;
    CHECK_THROWS_WITH(validate(o), Catch::StartsWith("replan latency 1e-12 must be 0 or at least 1e-9"));
    o.replan_latency = 1e-9;
    CHECK_NOTHROW(validate(o));
    o.replan_latency = 0;
    CHECK_NOTHROW(validate(o));
    // And a trial at the smallest latency allowed runs to its end (no chain of re-plans at one instant).
    std::mt19937_64 rng(5);
    const Layout l = hrc::test::random_layout(rng, 6, 0.3);
    TrialSettings s;
    s.robot = RobotKind::reactive;
    s.trial.replan_latency = 1e-9;
    TrialSetup setup(l, s);
    CHECK(setup.run().status == TrialStatus::ok);
}

TEST_CASE("trial setup: the same trial as the engine run by hand, every robot and allocator", "[trial_setup]") {
    std::mt19937_64 rng(hrc::test::property_seed);
    const int cases = std::max(3, hrc::test::property_cases / 100);  // the MILP makes each slow
    for (int c = 0; c < cases; ++c) {
        const Layout l = hrc::test::random_layout(rng, 3 + c % 5, 0.3);
        for (RobotKind robot : all_robot_kinds) {
            for (AllocatorKind kind : {AllocatorKind::search, AllocatorKind::milp}) {
                if (!allocator_available(kind)) continue;
                TrialSettings s;
                s.robot = robot;
                s.seed = 100 + static_cast<std::uint64_t>(c);
                s.allocator = kind;
                s.human.kind = c % 2 ? HumanKind::boltzmann : HumanKind::sees_robot;
                TrialSetup setup(l, s);
                const TrialResult& got = setup.run();
                auto allocator = kind == AllocatorKind::search ? make_search_allocator() : make_allocator(kind);
                const auto policy = make_robot(robot, l, s.inference);
                const TrialResult want = run_trial(l, *policy, s.human, s.seed, *allocator, s.trial);
                INFO("case " << c << ", robot " << to_string(robot) << ", allocator " << to_string(kind));
                CHECK(got.completion_time == want.completion_time);
                CHECK(got.robot_single == want.robot_single);
                CHECK(got.contested == want.contested);
                CHECK(got.replans == want.replans);
                CHECK(setup.robot_name() == to_string(robot));
                CHECK(setup.allocator().name() == allocator->name());
            }
        }
    }
}

TEST_CASE("trial setup: a borrowed allocator and a policy of the caller's", "[trial_setup]") {
    std::mt19937_64 rng(11);
    const Layout l = hrc::test::random_layout(rng, 5, 0.4);
    auto allocator = make_search_allocator();
    const auto reactive = make_robot(RobotKind::reactive, l);
    TrialSettings s;  // names the fixed robot: the caller's policy runs instead
    TrialParts parts;
    parts.robot = reactive.get();
    parts.allocator = allocator.get();
    TrialSetup setup(l, s, parts);
    CHECK(&setup.allocator() == allocator.get());
    CHECK(setup.robot_name() == "reactive");
    TrialSettings r = s;
    r.robot = RobotKind::reactive;
    TrialSetup built_in(l, r);
    CHECK(setup.run().completion_time == built_in.run().completion_time);
    // A moved setup keeps its trial working (the trial lives on the heap).
    TrialSetup moved = TrialSetup(l, r);
    CHECK(moved.run().completion_time == built_in.trial().result().completion_time);
}

TEST_CASE("trial setup: bad settings are refused before anything runs", "[trial_setup]") {
    std::mt19937_64 rng(3);
    const Layout l = hrc::test::random_layout(rng, 4, 0.5);
    TrialSettings s;
    s.human.beta_choice = -1;
    CHECK_THROWS_WITH(TrialSetup(l, s), "beta_choice -1 must be finite and >= 0");
    s = {};
    s.inference.gamma = 2;
    CHECK_THROWS_AS(TrialSetup(l, s), ParameterError);
    s = {};
    s.allocator_options.time_limit = 0;
    CHECK_THROWS_AS(TrialSetup(l, s), ParameterError);
    s = {};
    s.human.kind = HumanKind::trajectory;
    s.human.trajectory = {{0.0, l.human}};
    s.human.trajectory_open = true;
    s.robot = RobotKind::oracle;
    CHECK_THROWS_WITH(TrialSetup(l, s), Catch::Contains("oracle"));
#if !HRC_HAS_GLPK
    s = {};
    s.allocator = AllocatorKind::milp;
    CHECK_THROWS_AS(TrialSetup(l, s), InputError);
#endif
}

TEST_CASE("trial setup: the planning state of a running trial", "[trial_setup]") {
    // Human at 0, robot at 10, a single task at 3 and a joint one at 6 on a line.
    const Layout l = hrc::test::line_layout({{3.0, false}, {6.0, true}}, 0, 10);
    TrialSettings s;
    s.human.kind = HumanKind::scripted;
    s.human.script = {0, 1};
    s.human.motion.b = 0;
    TrialParts parts;
    parts.external_decisions = true;
    TrialSetup setup(l, s, parts);
    Trial& trial = setup.trial();
    REQUIRE(trial.advance());  // the human's first pick, at t = 0
    LayoutState at_start = planning_state(trial);
    CHECK(at_start.done.empty());
    CHECK(*at_start.position[0] == l.human);
    CHECK(*at_start.position[1] == l.robot);
    CHECK(!at_start.first[0]);
    trial.decide(0, Side::left);
    REQUIRE(trial.advance());  // at the single task (t = 3), which is done: the next pick
    const LayoutState later = planning_state(trial);
    CHECK(later.done == std::vector<TaskIndex>{0});
    CHECK(later.position[0]->x() == Approx(3));
    trial.decide(1, Side::left);
    while (trial.advance()) {
    }
    CHECK(planning_state(trial).done.size() == 2);
}
