// hrc::Replanner, the online re-planning API (docs/model.md §6): hand cases of each
// policy's rule, the deadlock rule, bad input, and the property that a
// Replanner of one's own fed the engine's inputs makes exactly the trial's plans.

#include "hrc/error.hpp"
#include "hrc/replanner.hpp"
#include "hrc/simulation.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

using namespace hrc;

namespace {

Layout line(std::vector<std::pair<double, bool>> tasks, double human_x, double robot_x) {
    return test::line_layout(std::move(tasks), human_x, robot_x);
}

ReplanInput at(double t, Vec2 human, Vec2 robot, std::vector<TaskIndex> done = {},
               HumanActivity activity = HumanActivity::moving) {
    ReplanInput in;
    in.time = t;
    in.human = human;
    in.robot = robot;
    in.done = std::move(done);
    in.human_activity = activity;
    return in;
}

struct Recorder final : TrialObserver, ReplanObserver {
    std::vector<ReplanInput> inputs;
    struct Made {
        double t, computed_at;
        bool counted;
        ReplanReason reason;
        TaskIndex human_first;
        SolveStatus status;
        std::vector<TaskIndex> human, robot;
        double makespan;
        bool operator==(const Made&) const = default;
    };
    std::vector<Made> plans;
    void on_replanner_input(const ReplanInput& in) override { inputs.push_back(in); }
    void on_replan(const ReplanRecord& r) override {
        plans.push_back({r.t, r.computed_at, r.counted, r.reason, r.human_first, r.status, {r.human.begin(), r.human.end()},
                         {r.robot.begin(), r.robot.end()}, r.makespan});
    }
};

}  // namespace

TEST_CASE("replanner: the first update makes the initial plan, uncounted", "[replanner]") {
    // Human at 0, robot at 10; single tasks at 1 and 9: each takes the near one.
    Replanner r(line({{1, false}, {9, false}}, 0, 10), RobotKind::fixed);
    ReplanOutput out;
    CHECK(r.update(at(0, {0, 0}, {10, 0}), out) == ReplanStatus::replanned);
    CHECK(out.reason == ReplanReason::initial);
    CHECK(out.replans == 0);
    CHECK(out.robot_target == 1);
    CHECK(out.robot_sequence == std::vector<TaskIndex>{1});
    CHECK(out.human_sequence == std::vector<TaskIndex>{0});
    CHECK(out.makespan == Approx(1.0));  // both 1 unit away at speed 1
    CHECK(out.total == Approx(2.0));
    CHECK(out.belief.empty());
    CHECK(out.map_goal == -1);
    // Nothing new: nothing happens.
    CHECK(r.update(at(0.5, {0.5, 0}, {9.5, 0}), out) == ReplanStatus::unchanged);
    CHECK(out.reason == ReplanReason::none);
}

TEST_CASE("replanner: the fixed robot re-plans only when its own sequence runs out", "[replanner]") {
    // Tasks at 1, 2 (near the human) and 9 (near the robot).
    Replanner r(line({{1, false}, {2, false}, {9, false}}, 0, 10), RobotKind::fixed);
    ReplanOutput out;
    r.update(at(0, {0, 0}, {10, 0}), out);
    REQUIRE(out.robot_sequence == std::vector<TaskIndex>{2});
    // The human does task 0: the fixed robot keeps its plan.
    CHECK(r.update(at(1, {1, 0}, {9, 0}, {0}), out) == ReplanStatus::unchanged);
    // The robot does its only task while task 1 remains: it re-plans (counted).
    CHECK(r.update(at(1.5, {1.5, 0}, {9, 0}, {0, 2}), out) == ReplanStatus::replanned);
    CHECK(out.reason == ReplanReason::tasks_completed);
    CHECK(out.replans == 1);
    CHECK(r.update(at(2, {2, 0}, {8.5, 0}, {0, 2, 1}), out) == ReplanStatus::finished);
    CHECK(out.robot_target == -1);
}

TEST_CASE("replanner: the reactive robot re-plans when the human arrives, not when the robot does", "[replanner]") {
    Replanner r(line({{1, false}, {3, false}, {9, false}}, 0, 10), RobotKind::reactive);
    ReplanOutput out;
    r.update(at(0, {0, 0}, {10, 0}), out);
    // The robot completes task 2 at 9: no re-plan (the human did not arrive anywhere).
    CHECK(r.update(at(1, {0.9, 0.1}, {9, 0}, {2}), out) == ReplanStatus::unchanged);
    // The human completes task 0, standing on it: a re-plan.
    CHECK(r.update(at(1.2, {1, 0}, {8.8, 0}, {2, 0}), out) == ReplanStatus::replanned);
    CHECK(out.reason == ReplanReason::human_arrived);
    CHECK(out.replans == 1);
}

TEST_CASE("replanner: the oracle re-plans once per announced goal, with it first", "[replanner]") {
    // Human at 5 between tasks at 4 and 6; robot at 7, 1 unit from 6.
    Replanner r(line({{4, false}, {6, false}}, 5, 7), RobotKind::oracle);
    ReplanOutput out;
    r.update(at(0, {5, 0}, {7, 0}), out);
    REQUIRE(out.human_sequence == std::vector<TaskIndex>{0});  // the plan sends the human to 4
    ReplanInput in = at(0, {5, 0}, {7, 0});
    in.human_goal = 1;  // but it announces 6
    CHECK(r.update(in, out) == ReplanStatus::replanned);
    CHECK(out.reason == ReplanReason::human_picked);
    CHECK(out.replans == 1);
    CHECK(out.human_sequence.front() == 1);
    in.time = 0.5;
    CHECK(r.update(in, out) == ReplanStatus::unchanged);  // the same goal again
}

TEST_CASE("replanner: the deadlock rule sends the robot to the human's joint task", "[replanner]") {
    // Joint tasks at 2 and 8. The plan sends both to 2 first; say the robot
    // went to 8 anyway and waits there while the human waits at 2.
    Replanner r(line({{2, true}, {8, true}}, 0, 10), RobotKind::fixed);
    ReplanOutput out;
    r.update(at(0, {0, 0}, {10, 0}), out);
    REQUIRE(out.robot_target >= 0);
    // Move both to their joint tasks: the robot at its own target.
    const TaskIndex robot_task = out.robot_target;
    const TaskIndex human_task = 1 - robot_task;
    ReplanInput in = at(3, r.layout().tasks[static_cast<std::size_t>(human_task)].pos,
                        r.layout().tasks[static_cast<std::size_t>(robot_task)].pos, {}, HumanActivity::waiting);
    in.robot_waiting = true;
    CHECK(r.update(in, out) == ReplanStatus::replanned);
    CHECK(out.reason == ReplanReason::deadlock);
    CHECK(out.replans == 1);
    CHECK(out.robot_target == human_task);
    CHECK(out.robot_sequence.front() == human_task);
    CHECK(out.human_sequence.front() == human_task);
}

TEST_CASE("replanner: an infeasible re-plan keeps the plan", "[replanner]") {
    // Joint tasks at 2 and 9, human at 0, robot at 10: doing 2 first ends at
    // 15, 9 first at 16, so the plan sends both to 2 first. The robot waits
    // there; the human announces 9: the two would have to do the joint tasks
    // in different orders.
    Replanner r(line({{2, true}, {9, true}}, 0, 10), RobotKind::oracle);
    ReplanOutput out;
    r.update(at(0, {0, 0}, {10, 0}), out);
    REQUIRE(out.robot_target == 0);
    REQUIRE(out.makespan == Approx(15.0));
    const std::vector<TaskIndex> before = out.robot_sequence;
    ReplanInput in = at(8, {8, 0}, {2, 0});
    in.robot_waiting = true;
    in.human_goal = 1;
    CHECK(r.update(in, out) == ReplanStatus::kept);
    CHECK(out.replans == 1);
    CHECK(out.reason == ReplanReason::human_picked);
    CHECK(out.robot_sequence == before);
    CHECK(out.robot_target == 0);
}

TEST_CASE("replanner: the bayesian robot infers the goal from observed motion", "[replanner]") {
    // Tasks up (0, 5) and right (5, 0); the human walks straight up.
    Layout l;
    l.human = {0, 0};
    l.robot = {5, 5};
    l.tasks = {{"up", TaskKind::single, {0, 5}}, {"right", TaskKind::single, {5, 0}}};
    Replanner r(l, RobotKind::bayesian);
    ReplanOutput out;
    r.update(at(0, {0, 0}, {5, 5}), out);
    REQUIRE(out.belief.size() == 2);
    CHECK(out.belief[0] == Approx(0.5));
    double before = out.belief[0];
    for (int k = 1; k <= 20; ++k) {
        r.update(at(0.1 * k, {0, 0.1 * k}, {5, 5}), out);
        CHECK(out.belief[0] > before);  // each step straight at it raises its probability
        before = out.belief[0];
        CHECK(out.belief[0] + out.belief[1] == Approx(1.0));
    }
    CHECK(out.map_goal == 0);
    CHECK(out.human_sequence.front() == 0);  // the plan follows the inference
}

TEST_CASE("replanner: input that contradicts earlier input is refused", "[replanner]") {
    Replanner r(line({{1, false}, {9, false}}, 0, 10), RobotKind::reactive);
    ReplanOutput out;
    r.update(at(1, {0, 0}, {10, 0}, {0}), out);
    CHECK_THROWS_AS(r.update(at(0.5, {0, 0}, {10, 0}, {0}), out), ParameterError);  // time goes back
    CHECK_THROWS_AS(r.update(at(2, {0, 0}, {10, 0}, {}), out), ParameterError);     // task 0 undone
    CHECK_THROWS_AS(r.update(at(2, {0, 0}, {10, 0}, {0, 7}), out), ParameterError); // no task 7
    ReplanInput nan = at(2, {0, 0}, {10, 0}, {0});
    nan.human.x() = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(r.update(nan, out), ParameterError);
    // After refusals the replanner still works.
    CHECK(r.update(at(2, {1, 0}, {9, 0}, {0, 1}), out) == ReplanStatus::finished);
}

TEST_CASE("replanner: `done` in any order, with repeats, or shortened, is read as a set", "[replanner]") {
    // The engine's `done` only grows at its end; any other list is checked in full.
    Replanner r(line({{1, false}, {5, false}, {9, false}}, 0, 10), RobotKind::fixed);
    ReplanOutput out;
    // The tasks the plan still holds: the tasks not done.
    const auto left = [&] {
        std::vector<TaskIndex> t = out.human_sequence;
        t.insert(t.end(), out.robot_sequence.begin(), out.robot_sequence.end());
        std::sort(t.begin(), t.end());
        t.erase(std::unique(t.begin(), t.end()), t.end());
        return t;
    };
    r.update(at(0, {0, 0}, {10, 0}), out);
    r.update(at(1, {1, 0}, {10, 0}, {0}), out);
    CHECK(left() == std::vector<TaskIndex>{1, 2});
    r.update(at(2, {1, 0}, {9, 0}, {2, 0, 2}), out);  // reordered, repeated, task 2 new
    CHECK(left() == std::vector<TaskIndex>{1});
    CHECK_THROWS_AS(r.update(at(3, {1, 0}, {9, 0}, {2, 1}), out), ParameterError);  // task 0 dropped
    CHECK_THROWS_AS(r.update(at(3, {1, 0}, {9, 0}, {2, 0, 2, -1}), out), ParameterError);  // appended, not a task
    // Nothing of the refused inputs stayed: the same set is no change, and task 1 is still to do.
    CHECK(r.update(at(3, {1, 0}, {9, 0}, {0, 2}), out) == ReplanStatus::unchanged);
    CHECK(left() == std::vector<TaskIndex>{1});
    CHECK(r.update(at(4, {5, 0}, {9, 0}, {0, 2, 0, 1}), out) == ReplanStatus::finished);
}

namespace {
// A user's own policy: re-plans at every observation.
class EveryStep final : public ReplanPolicy {
public:
    std::string_view name() const override { return "every-step"; }
    std::unique_ptr<ReplanPolicy> clone() const override { return std::make_unique<EveryStep>(*this); }
    bool observes() const override { return true; }
    void on_observation(ReplanContext& c, Vec2, Vec2) override { c.replan(); }
};
}  // namespace

TEST_CASE("replanner: a user's own policy runs in the engine", "[replanner]") {
    const Layout l = line({{3, false}, {7, false}}, 0, 10);
    auto allocator = make_search_allocator();
    HumanModel human;
    human.motion.b = 0;
    TrialOptions options;
    options.dt = 0.5;
    const TrialResult r = run_trial(l, EveryStep{}, human, 1, *allocator, options);
    CHECK(r.status == TrialStatus::ok);
    // The robot walks 3 units to task 1 at speed 1 (3 s) while the human does task 0 (3 s):
    // steps at 0.5, 1, ..., 2.5 each re-plan once.
    CHECK(r.completion_time == Approx(3.0));
    CHECK(r.replans == 5);
    CHECK_FALSE(r.error_rate.has_value());

    // A human model of one's own is checked like a built-in one: the options and its motion.
    const BoltzmannHuman own(1.05, true, std::numeric_limits<double>::infinity());
    TrialOptions bad = options;
    bad.dt = 0;
    CHECK_THROWS_AS(run_trial(l, EveryStep{}, own, MotionParams{}, 1, *allocator, bad), ParameterError);
    MotionParams crooked;
    crooked.b = -1;
    CHECK_THROWS_AS(run_trial(l, EveryStep{}, own, crooked, 1, *allocator, options), ParameterError);
    CHECK(run_trial(l, EveryStep{}, own, MotionParams{}, 1, *allocator, options).status == TrialStatus::ok);
}

TEST_CASE("replanner: fed the engine's inputs, a Replanner of one's own makes the trial's every plan",
          "[replanner]") {
    std::mt19937_64 rng(2016);
    int trials = 0, plans = 0;
    for (int k = 0; k < 30; ++k) {
        const Layout layout = test::random_layout(rng, 4 + k % 4, 0.4);
        // With a re-plan latency (docs/model.md §6.10) too: the same latency, the same plans.
        const double latency = k % 2 == 0 ? 0.0 : 0.35 * (k % 5);
        for (RobotKind kind : all_robot_kinds) {
            for (HumanKind hk : {HumanKind::sees_robot, HumanKind::boltzmann, HumanKind::optimal}) {
                INFO("layout " << k << " robot " << to_string(kind) << " human " << to_string(hk) << " latency "
                               << latency);
                HumanModel human;
                human.kind = hk;
                Recorder engine;
                TrialOptions options;
                options.observer = &engine;
                options.replan_latency = latency;
                auto allocator = make_search_allocator();
                const TrialResult result =
                    run_trial(layout, *make_robot(kind, layout), human, 100 + static_cast<std::uint64_t>(k),
                              *allocator, options);
                REQUIRE(result.status == TrialStatus::ok);

                ReplannerOptions own_options;
                own_options.replan_latency = latency;
                Replanner own(layout, kind, own_options);  // as a robot's code makes it
                Recorder mine;
                own.set_observer(&mine);
                ReplanOutput out;
                int counted = 0;
                for (const ReplanInput& in : engine.inputs) {
                    own.update(in, out);
                    counted += out.replans;
                }
                CHECK(mine.plans == engine.plans);
                CHECK(counted == result.replans);
                ++trials;
                plans += static_cast<int>(engine.plans.size());
            }
        }
    }
    CHECK(trials == 360);
    CHECK(plans > 2 * trials);  // re-plans happened, not just initial plans
}
