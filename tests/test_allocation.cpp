// Allocation: hand-computed plans, plan re-simulation, and the search
// allocator against brute force on random instances (docs/model.md §5).

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>

using namespace hrc;

namespace {

using test::check_plan_valid;
using test::line_problem;

}  // namespace

TEST_CASE("schedule_plan times a plan by hand", "[allocation]") {
    // Human at 0, robot at 10; single at 2, joint at 5, single at 8.
    const auto p = line_problem({{2, false}, {5, true}, {8, false}}, 0, 10);
    // Human: s0 (t=2), j1 (arrives 5); robot: s2 (t=2), j1 (arrives 5): j1 at 5.
    auto s = schedule_plan(p, {0, 1}, {2, 1});
    REQUIRE(s);
    CHECK(s->completion[0].time == Approx(2));
    CHECK(s->completion[1].time == Approx(5));
    CHECK(s->completion[2].time == Approx(2));
    CHECK(s->makespan == Approx(5));
    CHECK(s->total == Approx(9));
    // Human does both singles: 2, then 8 (t=8), then back to 5 (t=11); robot waits at 5.
    s = schedule_plan(p, {0, 2, 1}, {1});
    REQUIRE(s);
    CHECK(s->completion[2].time == Approx(8));
    CHECK(s->completion[1].time == Approx(11));
    CHECK(s->total == Approx(21));
    // Invalid plans.
    CHECK_FALSE(schedule_plan(p, {0, 1}, {1}));        // single 2 missing
    CHECK_FALSE(schedule_plan(p, {0, 1, 2}, {2, 1}));  // single 2 twice
    CHECK_FALSE(schedule_plan(p, {0, 1}, {2}));        // joint 1 only in one sequence
    CHECK_FALSE(schedule_plan(p, {0, 1, 7}, {2, 1}));  // index out of range
}

TEST_CASE("schedule_plan rejects joint tasks in different orders", "[allocation]") {
    const auto p = line_problem({{2, true}, {5, true}}, 0, 10);
    CHECK(schedule_plan(p, {0, 1}, {0, 1}));
    CHECK_FALSE(schedule_plan(p, {0, 1}, {1, 0}));
}

TEST_CASE("schedule_plan honours forced first tasks and waiting", "[allocation]") {
    auto p = line_problem({{2, false}, {5, true}}, 0, 10);
    p.agent(Agent::human).first = 1;
    CHECK_FALSE(schedule_plan(p, {0, 1}, {1}));
    CHECK(schedule_plan(p, {1, 0}, {1}));
    // The robot waits on the joint task: it is there at time 0 whatever its position says.
    p.agent(Agent::human).first.reset();
    p.agent(Agent::robot).first = 1;
    p.agent(Agent::robot).waiting = true;
    const auto s = schedule_plan(p, {1, 0}, {1});
    REQUIRE(s);
    CHECK(s->completion[1].time == Approx(5));
    CHECK(s->completion[0].time == Approx(8));
}

// Mixing the two kinds of index does not compile.
static_assert(!std::is_convertible_v<int, ProblemIndex>);
static_assert(!std::is_convertible_v<ProblemIndex, TaskIndex>);
static_assert(std::is_same_v<decltype(Plan{}.of(Agent::human)), const std::vector<TaskIndex>&>);

namespace {

// Layout tasks 3, 7 and 9 of a larger layout remain: single at 2, joint at 5,
// single at 8 on the x axis; human at 0, robot at 10.
AllocationProblem gapped_problem() {
    auto p = line_problem({{2, false}, {5, true}, {8, false}}, 0, 10);
    p.tasks[0].layout_index = 3;
    p.tasks[1].layout_index = 7;
    p.tasks[2].layout_index = 9;
    return p;
}

}  // namespace

TEST_CASE("every allocator: a problem's plan is in layout indices", "[allocation][search][milp]") {
    auto p = gapped_problem();
    p.agent(Agent::robot).first = 3;  // layout task 3, the single at 2
    // By hand: the robot reaches 2 at 8 and the joint task at 11; the human
    // does the single at 8 (t = 8) and meets it there: makespan 11, total 27.
    for (auto& [name, solver] : test::every_allocator()) {
        INFO(name);
        const Plan plan = solver->solve(p);
        REQUIRE(plan.status == SolveStatus::optimal);
        CHECK(plan.of(Agent::human) == std::vector<TaskIndex>{9, 7});
        CHECK(plan.of(Agent::robot) == std::vector<TaskIndex>{3, 7});
        CHECK(plan.makespan == Approx(11));
        CHECK(plan.total == Approx(27));
        REQUIRE(plan.completion.size() == 3);
        CHECK(plan.completion[0].task == 3);
        CHECK(plan.completion[0].time == Approx(8));
        CHECK(plan.completion[1].task == 7);
        CHECK(plan.completion[1].time == Approx(11));
        CHECK(plan.completion[2].task == 9);
        CHECK(plan.completion[2].time == Approx(8));
        check_plan_valid(p, plan);
    }
    CHECK(schedule_plan(p, {9, 7}, {3, 7}));
    CHECK_FALSE(schedule_plan(p, {2, 7}, {3, 7}));  // 2 is a problem position, not a layout task here
    CHECK(find_problem_task(p, 7) == ProblemIndex{1});
    CHECK_FALSE(find_problem_task(p, 1));
}

TEST_CASE("validate_problem: layout indices and forced tasks", "[allocation]") {
    auto p = gapped_problem();
    CHECK_NOTHROW(validate_problem(p));
    p.tasks[1].layout_index = 3;  // not above the previous one
    CHECK_THROWS_WITH(validate_problem(p), Catch::Contains("tasks[1]") && Catch::Contains("layout order"));
    p = gapped_problem();
    p.tasks[0].layout_index = -1;
    CHECK_THROWS_AS(validate_problem(p), ProblemError);
    p = gapped_problem();
    p.agent(Agent::human).first = 0;  // a problem position, not one of the layout tasks 3, 7, 9
    CHECK_THROWS_WITH(validate_problem(p), Catch::Contains("human first task 0 is not one of the problem's tasks"));
    CHECK_THROWS_AS(make_search_allocator()->solve(p), ProblemError);
    p.agent(Agent::human).first = 3;
    p.agent(Agent::human).waiting = true;  // on a single task
    CHECK_THROWS_WITH(validate_problem(p), Catch::Contains("waits"));
}

TEST_CASE("search: one task", "[allocation][search]") {
    auto solver = make_search_allocator();
    SECTION("single: the nearer agent takes it") {
        const auto p = line_problem({{3, false}}, 0, 10);
        const Plan plan = solver->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(3));
        CHECK(plan.of(Agent::human) == std::vector<int>{0});
        CHECK(plan.of(Agent::robot).empty());
    }
    SECTION("joint: both go, the later arrival decides") {
        const auto p = line_problem({{3, true}}, 0, 10);
        const Plan plan = solver->solve(p);
        CHECK(plan.makespan == Approx(7));
        CHECK(plan.total == Approx(7));
        CHECK(plan.of(Agent::human) == std::vector<int>{0});
        CHECK(plan.of(Agent::robot) == std::vector<int>{0});
    }
}

TEST_CASE("search: all single tasks split between the agents", "[allocation][search]") {
    // Tasks at 1, 2 (near the human at 0) and 8, 9 (near the robot at 10).
    const auto p = line_problem({{1, false}, {2, false}, {8, false}, {9, false}}, 0, 10);
    const Plan plan = make_search_allocator()->solve(p);
    CHECK(plan.makespan == Approx(2));
    CHECK(plan.total == Approx(1 + 2 + 1 + 2));
    CHECK(plan.of(Agent::human) == std::vector<int>{0, 1});
    CHECK(plan.of(Agent::robot) == std::vector<int>{3, 2});
    check_plan_valid(p, plan);
}

TEST_CASE("search: all joint tasks", "[allocation][search]") {
    // Joint tasks at 4 and 6; human at 0, robot at 10. Order 4,6: 4 done at
    // max(4, 6) = 6, then 6 at 8; order 6,4: 6 at max(6,4) = 6, then 4 at 8.
    // Both have makespan 8 and total 14.
    const auto p = line_problem({{4, true}, {6, true}}, 0, 10);
    const Plan plan = make_search_allocator()->solve(p);
    CHECK(plan.makespan == Approx(8));
    CHECK(plan.total == Approx(14));
    check_plan_valid(p, plan);
}

TEST_CASE("every allocator: the second objective makes the idle agent not dawdle", "[allocation][search][milp]") {
    // The joint task at 5 completes at 5 whatever the robot does first; the
    // single task at 9 is done at 1 by the robot on its way, not later.
    const auto p = line_problem({{9, false}, {5, true}}, 0, 10);
    for (auto& [name, solver] : test::every_allocator()) {
        INFO(name);
        const Plan plan = solver->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(5));
        CHECK(plan.completion[0].time == Approx(1));
        CHECK(plan.total == Approx(6));
        check_plan_valid(p, plan);
    }
}

TEST_CASE("every allocator: a forced first task that makes the plan worse", "[allocation][search][milp]") {
    // Human at 0, robot at 10; singles at 1 and 9. Best: each takes its near one,
    // makespan 1. Forcing the human to the far task at 9 first: the human reaches
    // it at 9; the robot takes the task at 1 (arrives at 9): makespan 9, total 18.
    for (auto& [name, solver] : test::every_allocator()) {
        INFO(name);
        auto p = line_problem({{1, false}, {9, false}}, 0, 10);
        CHECK(solver->solve(p).makespan == Approx(1));
        p.agent(Agent::human).first = 1;
        const Plan plan = solver->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(9));
        CHECK(plan.total == Approx(18));
        CHECK(plan.of(Agent::human).front() == 1);
        check_plan_valid(p, plan);
    }
}

TEST_CASE("search: infeasible forced first tasks", "[allocation][search]") {
    auto p = line_problem({{1, true}, {9, true}, {5, false}}, 0, 10);
    p.agent(Agent::human).first = 0;
    p.agent(Agent::robot).first = 1;
    CHECK(make_search_allocator()->solve(p).status == SolveStatus::infeasible);
    p.agent(Agent::human).first = 2;
    p.agent(Agent::robot).first = 2;
    CHECK(make_search_allocator()->solve(p).status == SolveStatus::infeasible);
}

TEST_CASE("search: malformed problems throw hrc::Error", "[allocation][search]") {
    auto p = line_problem({{1, false}}, 0, 10);
    p.agent(Agent::human).first = 3;
    CHECK_THROWS_AS(make_search_allocator()->solve(p), ProblemError);
    p.agent(Agent::human).first = 0;
    p.agent(Agent::human).waiting = true;  // waiting on a single task
    CHECK_THROWS_AS(make_search_allocator()->solve(p), Error);
    p = line_problem({{1, false}}, 0, 10);
    p.speed = 0;
    CHECK_THROWS_AS(make_search_allocator()->solve(p), ProblemError);
    CHECK_THROWS_AS(make_search_allocator({.time_limit = 0}), ParameterError);
}

TEST_CASE("search agrees with brute force on random instances", "[allocation][search][property]") {
    std::mt19937_64 rng(test::property_seed);
    auto solver = make_search_allocator();
    std::uniform_int_distribution<int> size(1, 6);
    for (int c = 0; c < test::property_cases; ++c) {
        AllocationProblem p = test::random_problem(rng, size(rng), 0.35);
        const int n = static_cast<int>(p.tasks.size());
        // A third of the cases force a human first task, a sixth also a robot one,
        // a sixth make the robot wait on a joint task.
        std::uniform_int_distribution<int> pick(0, n - 1), kind(0, 5);
        const int k = kind(rng);
        if (k <= 1) p.agent(Agent::human).first = pick(rng);
        if (k == 1) p.agent(Agent::robot).first = pick(rng);
        if (k == 2) {
            const int t = pick(rng);
            if (p.tasks[t].joint) {
                p.agent(Agent::robot).first = t;
                p.agent(Agent::robot).waiting = true;
                p.agent(Agent::robot).pos = p.tasks[t].pos;
            }
        }
        INFO("case " << c << " n=" << n << " kind=" << k);
        test::check_against_brute_force(p, solver->solve(p));
    }
}

TEST_CASE("search returns the heuristic's valid plan at 40 tasks", "[allocation][search]") {
    std::mt19937_64 rng(7);
    AllocationProblem p = test::random_problem(rng, 40, 0.33);
    const Plan plan = make_search_allocator({.time_limit = 0.2})->solve(p);
    CHECK(plan.status == SolveStatus::heuristic);  // too big for the exact search: not tried
    check_plan_valid(p, plan);
    CHECK(plan.solve_seconds < 5.0);  // a sanity bound on the time limit, not a timing target
}

TEST_CASE("search under a tiny time limit returns a valid plan with status time_limit", "[allocation][search]") {
    std::mt19937_64 rng(8);
    AllocationProblem p = test::random_problem(rng, 18, 0.3);  // exact, but takes longer than 1 ms
    const Plan plan = make_search_allocator({.time_limit = 1e-3})->solve(p);
    CHECK(plan.status == SolveStatus::time_limit);
    check_plan_valid(p, plan);
}

namespace {

// A random case for the tie rule: no forced task, forced human (and robot)
// first tasks, or the robot waiting on a joint task.
void force_random(std::mt19937_64& rng, AllocationProblem& p, int kind) {
    const int n = static_cast<int>(p.tasks.size());
    std::uniform_int_distribution<int> pick(0, n - 1);
    if (kind == 1 || kind == 2) p.agent(Agent::human).first = pick(rng);
    if (kind == 2) p.agent(Agent::robot).first = pick(rng);
    if (kind == 3) {
        const int t = pick(rng);
        if (p.tasks[t].joint) {
            p.agent(Agent::robot).first = t;
            p.agent(Agent::robot).waiting = true;
        }
    }
}

}  // namespace

TEST_CASE("every allocator returns the canonical plan among equally good ones",
          "[allocation][search][milp][property]") {
    // Brute force lists every optimal plan; the allocators must return the one
    // of the tie rule (docs/model.md §5). Grid instances tie often; after a
    // joint task both agents stand on the same point, so swapping their
    // segments ties in every instance with singles after a joint task.
    std::mt19937_64 rng(test::property_seed + 12);
    std::uniform_int_distribution<int> size(1, 6), kind(0, 3), grid(0, 1);
    auto allocators = test::every_allocator();
#if HRC_HAS_GLPK
    // GLPK's own plan, canonicalised by a second search rather than taken from the incumbent.
    allocators.emplace_back("milp, greedy incumbent", make_milp_allocator({}, {.incumbent = MilpIncumbent::greedy}));
#endif
    int tied = 0;
    for (int c = 0; c < test::property_cases; ++c) {
        const int n = size(rng), k = kind(rng);
        AllocationProblem p = grid(rng) ? test::grid_problem(rng, n, 0.4, 3) : test::random_problem(rng, n, 0.4);
        force_random(rng, p, k);
        const auto expected = test::brute_force_optima(p);
        if (expected.count > 1) ++tied;
        for (auto& [name, solver] : allocators) {
            INFO("case " << c << " n=" << n << " kind=" << k << " allocator " << name << " optimal plans "
                         << expected.count);
            const Plan plan = solver->solve(p);
            if (!expected.feasible) {
                CHECK(plan.status == SolveStatus::infeasible);
                continue;
            }
            REQUIRE(plan.status == SolveStatus::optimal);
            CHECK(plan.sequence == expected.canonical);
        }
    }
    CHECK(tied > test::property_cases / 5);  // the rule was exercised
}

TEST_CASE("every allocator: the tie rule by hand", "[allocation][search][milp]") {
    // Human at (0,0), robot at (10,0); the joint task 0 at (5,0), singles 1 at
    // (5,1) and 2 at (5,-1). Best: meet at the joint task (5 s), then one single
    // each (6 s): makespan 6, total 17, and which agent takes which single is a
    // tie. The human's sequence [0, 1] comes before [0, 2]: the human takes 1.
    AllocationProblem p;
    p.tasks = {{Vec2(5, 0), true, 0}, {Vec2(5, 1), false, 1}, {Vec2(5, -1), false, 2}};
    p.agent(Agent::human).pos = Vec2(0, 0);
    p.agent(Agent::robot).pos = Vec2(10, 0);
    for (auto& [name, solver] : test::every_allocator()) {
        INFO(name);
        const Plan plan = solver->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(6));
        CHECK(plan.total == Approx(17));
        CHECK(plan.of(Agent::human) == std::vector<int>{0, 1});
        CHECK(plan.of(Agent::robot) == std::vector<int>{0, 2});
    }
}
