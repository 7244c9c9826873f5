// The MILP allocator on GLPK (docs/model.md §5): hand-computed plans, agreement with
// the search allocator and brute force on random instances, threads, time
// limits and GLPK's error hook.

#ifdef HRC_HAS_GLPK

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#include "hrc/milp_allocator.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <thread>

using namespace hrc;

namespace {

using test::check_plan_valid;
using test::line_problem;

// A random problem with, by `kind`, no forced task (0), a forced human first
// task (1), a forced robot first task (2), the robot waiting on a joint task
// (3), both agents forced (4, may be infeasible), or a forced human first
// task while the robot waits on a joint task (5).
AllocationProblem random_case(std::mt19937_64& rng, int n, int kind) {
    AllocationProblem p = test::random_problem(rng, n, 0.35);
    std::uniform_int_distribution<int> pick(0, n - 1);
    auto wait_on_joint = [&](Agent a) {
        std::vector<int> joints;
        for (int t = 0; t < n; ++t)
            if (p.tasks[t].joint) joints.push_back(t);
        if (joints.empty()) return;
        const int t = joints[std::uniform_int_distribution<std::size_t>(0, joints.size() - 1)(rng)];
        p.agent(a).first = t;
        p.agent(a).waiting = true;
        p.agent(a).pos = p.tasks[t].pos;
    };
    if (kind == 1 || kind == 4 || kind == 5) p.agent(Agent::human).first = pick(rng);
    if (kind == 2 || kind == 4) p.agent(Agent::robot).first = pick(rng);
    if (kind == 3 || kind == 5) wait_on_joint(Agent::robot);
    return p;
}

}  // namespace

TEST_CASE("milp: one task", "[milp]") {
    auto solver = make_milp_allocator();
    CHECK(solver->name() == "milp");
    SECTION("single: the nearer agent takes it") {
        const auto p = line_problem({{3, false}}, 0, 10);
        const Plan plan = solver->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(3));
        CHECK(plan.total == Approx(3));
        CHECK(plan.of(Agent::human) == std::vector<int>{0});
        CHECK(plan.of(Agent::robot).empty());
        check_plan_valid(p, plan);
    }
    SECTION("joint: both go, the later arrival decides") {
        const auto p = line_problem({{3, true}}, 0, 10);
        const Plan plan = solver->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(7));
        CHECK(plan.total == Approx(7));
        CHECK(plan.of(Agent::human) == std::vector<int>{0});
        CHECK(plan.of(Agent::robot) == std::vector<int>{0});
        check_plan_valid(p, plan);
    }
    SECTION("no task at all") {
        const Plan plan = solver->solve(AllocationProblem{});
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == 0);
        CHECK(plan.sequence[0].empty());
        CHECK(plan.sequence[1].empty());
    }
}

TEST_CASE("milp: all single tasks split between the agents", "[milp]") {
    // Tasks at 1, 2 (near the human at 0) and 8, 9 (near the robot at 10).
    const auto p = line_problem({{1, false}, {2, false}, {8, false}, {9, false}}, 0, 10);
    for (const auto incumbent : {MilpIncumbent::search, MilpIncumbent::greedy}) {
        const Plan plan = make_milp_allocator({}, {.incumbent = incumbent})->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(2));
        CHECK(plan.total == Approx(1 + 2 + 1 + 2));
        CHECK(plan.of(Agent::human) == std::vector<int>{0, 1});
        CHECK(plan.of(Agent::robot) == std::vector<int>{3, 2});
        check_plan_valid(p, plan);
    }
}

TEST_CASE("milp: all joint tasks", "[milp]") {
    // Joint tasks at 4 and 6; human at 0, robot at 10. Either order: the first
    // completes at 6 (the later arrival), the second at 8: makespan 8, total 14.
    const auto p = line_problem({{4, true}, {6, true}}, 0, 10);
    const Plan plan = make_milp_allocator()->solve(p);
    CHECK(plan.status == SolveStatus::optimal);
    CHECK(plan.makespan == Approx(8));
    CHECK(plan.total == Approx(14));
    CHECK(plan.of(Agent::human) == plan.of(Agent::robot));
    check_plan_valid(p, plan);
    // Three joint tasks at 2, 5, 8, the agents at both ends. Starting in the
    // middle: 5 at 5, then 2 at 8 and 8 at 14 (total 27), or 8 then 2, the
    // same. Starting at an end: 2 at max(2, 8) = 8, 5 at 11, 8 at 14 (total 33).
    const auto q = line_problem({{5, true}, {2, true}, {8, true}}, 0, 10);
    const Plan plan3 = make_milp_allocator()->solve(q);
    CHECK(plan3.makespan == Approx(14));
    CHECK(plan3.total == Approx(27));
    CHECK(plan3.of(Agent::human).front() == 0);
    check_plan_valid(q, plan3);
}

// The second-objective and forced-first hand cases run for every allocator in test_allocation.cpp.

TEST_CASE("milp: a waiting agent is on its joint task whatever its position says", "[milp]") {
    // The robot waits on the joint task at 5 but its position says 10; the
    // human at 0 goes to the single at 2 and then 5: the joint completes at 5.
    auto p = line_problem({{2, false}, {5, true}}, 0, 10);
    p.agent(Agent::robot).first = 1;
    p.agent(Agent::robot).waiting = true;
    const Plan plan = make_milp_allocator()->solve(p);
    CHECK(plan.status == SolveStatus::optimal);
    CHECK(plan.of(Agent::robot).front() == 1);
    CHECK(plan.makespan == Approx(5));
    CHECK(plan.completion[0].time == Approx(2));
    check_plan_valid(p, plan);
}

TEST_CASE("milp: infeasible forced first tasks", "[milp]") {
    auto p = line_problem({{1, true}, {9, true}, {5, false}}, 0, 10);
    p.agent(Agent::human).first = 0;
    p.agent(Agent::robot).first = 1;
    CHECK(make_milp_allocator()->solve(p).status == SolveStatus::infeasible);
    p.agent(Agent::human).first = 2;
    p.agent(Agent::robot).first = 2;
    CHECK(make_milp_allocator()->solve(p).status == SolveStatus::infeasible);
    // Both agents forced to the same joint task is fine.
    p.agent(Agent::human).first = 1;
    p.agent(Agent::robot).first = 1;
    const Plan plan = make_milp_allocator()->solve(p);
    CHECK(plan.status == SolveStatus::optimal);
    check_plan_valid(p, plan);
}

TEST_CASE("milp: malformed problems and options throw hrc::Error", "[milp]") {
    auto p = line_problem({{1, false}}, 0, 10);
    p.agent(Agent::human).first = 3;
    CHECK_THROWS_AS(make_milp_allocator()->solve(p), ProblemError);
    p.agent(Agent::human).first = 0;
    p.agent(Agent::human).waiting = true;  // waiting on a single task
    CHECK_THROWS_AS(make_milp_allocator()->solve(p), ProblemError);
    p = line_problem({{1, false}}, 0, 10);
    p.speed = 0;
    CHECK_THROWS_AS(make_milp_allocator()->solve(p), ProblemError);
    CHECK_THROWS_AS(make_milp_allocator({.time_limit = 0}), ParameterError);
    CHECK_THROWS_AS(make_milp_allocator({}, {.incumbent_share = 0}), ParameterError);
}

TEST_CASE("milp agrees with search on random instances", "[milp][property]") {
    std::mt19937_64 rng(test::property_seed);
    auto milp = make_milp_allocator();
    auto search = make_search_allocator();
    std::uniform_int_distribution<int> size(1, 6), kind(0, 5);
    int solved = 0;
    for (int c = 0; c < test::property_cases; ++c) {
        const int n = size(rng), k = kind(rng);
        const AllocationProblem p = random_case(rng, n, k);
        INFO("case " << c << " n=" << n << " kind=" << k);
        const Plan a = milp->solve(p);
        const Plan b = search->solve(p);
        if (b.status == SolveStatus::infeasible) {
            CHECK(a.status == SolveStatus::infeasible);
            continue;
        }
        REQUIRE(a.status == SolveStatus::optimal);
        CHECK(a.makespan == Approx(b.makespan).margin(1e-6));
        CHECK(a.total == Approx(b.total).margin(1e-6));
        check_plan_valid(p, a);
        check_plan_valid(p, b);
        ++solved;
    }
    CHECK(solved > test::property_cases / 2);
}

TEST_CASE("milp with a greedy incumbent agrees with brute force", "[milp][property]") {
    // The greedy incumbent does not come from the search allocator, so this
    // checks the MILP on its own. Brute force is slow at n = 6: every 4th case.
    std::mt19937_64 rng(test::property_seed + 1);
    auto milp = make_milp_allocator({}, {.incumbent = MilpIncumbent::greedy});
    std::uniform_int_distribution<int> size(1, 6), kind(0, 5);
    for (int c = 0; c < test::property_cases; ++c) {
        const int n = size(rng), k = kind(rng);
        const AllocationProblem p = random_case(rng, n, k);
        if (c % 4 != 0 && n >= 5) continue;
        INFO("case " << c << " n=" << n << " kind=" << k);
        test::check_against_brute_force(p, milp->solve(p));
    }
}

TEST_CASE("milp agrees with search at 8 tasks", "[milp]") {
    std::mt19937_64 rng(test::property_seed + 8);
    auto milp = make_milp_allocator();
    auto search = make_search_allocator();
    for (int c = 0; c < 4; ++c) {
        const AllocationProblem p = random_case(rng, 8, c % 2);
        INFO("case " << c);
        const Plan a = milp->solve(p);
        const Plan b = search->solve(p);
        REQUIRE(a.status == SolveStatus::optimal);
        CHECK(a.makespan == Approx(b.makespan).margin(1e-6));
        CHECK(a.total == Approx(b.total).margin(1e-6));
        check_plan_valid(p, a);
    }
}

TEST_CASE("milp runs in two threads at once with the single-threaded results", "[milp][threads]") {
    std::mt19937_64 rng(test::property_seed + 2);
    std::vector<AllocationProblem> problems;
    for (int c = 0; c < 24; ++c) problems.push_back(random_case(rng, 4 + c % 3, c % 6));
    std::vector<Plan> expected;
    {
        auto milp = make_milp_allocator();
        for (const auto& p : problems) expected.push_back(milp->solve(p));
    }
    // Each thread has its own allocator (and so its own GLPK problem objects)
    // and solves every problem; catch nothing inside, compare outside.
    std::array<std::vector<Plan>, 2> got;
    std::array<std::thread, 2> threads;
    for (std::size_t t = 0; t < 2; ++t)
        threads[t] = std::thread([&, t] {
            auto milp = make_milp_allocator();
            for (const auto& p : problems) got[t].push_back(milp->solve(p));
        });
    for (auto& th : threads) th.join();
    for (std::size_t t = 0; t < 2; ++t) {
        REQUIRE(got[t].size() == problems.size());
        for (std::size_t i = 0; i < problems.size(); ++i) {
            INFO("thread " << t << " problem " << i);
            CHECK(got[t][i].status == expected[i].status);
            CHECK(got[t][i].makespan == Approx(expected[i].makespan).margin(1e-9));
            CHECK(got[t][i].total == Approx(expected[i].total).margin(1e-9));
            CHECK(got[t][i].sequence == expected[i].sequence);
        }
    }
}

TEST_CASE("milp under a tiny time limit still returns a valid plan", "[milp]") {
    std::mt19937_64 rng(test::property_seed + 3);
    for (const auto incumbent : {MilpIncumbent::search, MilpIncumbent::greedy}) {
        const AllocationProblem p = random_case(rng, 12, 1);
        const Plan plan = make_milp_allocator({.time_limit = 0.005}, {.incumbent = incumbent})->solve(p);
        CHECK((plan.status == SolveStatus::time_limit || plan.status == SolveStatus::optimal));
        check_plan_valid(p, plan);
        CHECK(plan.solve_seconds < 2.0);  // a sanity bound on the time limit, not a timing target
    }
}

TEST_CASE("a GLPK error throws SolverError and GLPK keeps working", "[milp]") {
    CHECK_THROWS_AS(detail::provoke_glpk_error(), SolverError);
    try {
        detail::provoke_glpk_error();
    } catch (const SolverError& e) {
        CHECK_THAT(e.what(), Catch::Contains("GLPK"));
    }
    // The thread's GLPK environment was freed; the next solve makes a new one.
    const auto p = line_problem({{1, false}, {9, false}, {5, true}}, 0, 10);
    const Plan plan = make_milp_allocator()->solve(p);
    CHECK(plan.status == SolveStatus::optimal);
    check_plan_valid(p, plan);
    // The same in a thread of its own.
    bool thrown = false;
    std::thread th([&] {
        try {
            detail::provoke_glpk_error();
        } catch (const SolverError&) {
            thrown = true;
        }
    });
    th.join();
    CHECK(thrown);
}

#endif  // HRC_HAS_GLPK
