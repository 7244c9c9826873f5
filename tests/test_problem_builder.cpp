// Problems from a layout and a state (docs/model.md §5), and the shipped example
// layouts solved exactly (the README's worked example is one of them).

#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/problem_builder.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace hrc;

namespace {

Layout small_layout() {
    Layout l;
    l.name = "small";
    l.human = Vec2(0, 0);
    l.robot = Vec2(10, 0);
    l.tasks = {
        {"a", TaskKind::single, Vec2(1, 0)}, {"b", TaskKind::joint, Vec2(5, 0)}, {"c", TaskKind::single, Vec2(9, 0)}};
    return l;
}

}  // namespace

TEST_CASE("make_problem from a layout state leaves done tasks out", "[problem_builder]") {
    const Layout l = small_layout();
    SECTION("nothing done: the layout's own problem") {
        const AllocationProblem p = make_problem(l, LayoutState{});
        REQUIRE(p.tasks.size() == 3);
        CHECK(p.tasks[1].joint);
        CHECK(p.tasks[2].layout_index == 2);
        CHECK(p.agent(Agent::robot).pos == Vec2(10, 0));
        CHECK_FALSE(p.agent(Agent::human).first.has_value());
    }
    SECTION("done tasks go; forced tasks and plans stay in layout indices") {
        LayoutState s;
        s.done = {0, 0};  // duplicates are harmless
        s.first[index(Agent::robot)] = 2;
        s.position[index(Agent::human)] = Vec2(3, 4);
        const AllocationProblem p = make_problem(l, s);
        REQUIRE(p.tasks.size() == 2);
        CHECK(p.tasks[0].layout_index == 1);
        CHECK(p.tasks[1].layout_index == 2);
        CHECK(p.agent(Agent::robot).first == std::optional<TaskIndex>(2));
        CHECK(p.agent(Agent::human).pos == Vec2(3, 4));
        CHECK(p.agent(Agent::robot).pos == Vec2(10, 0));
        const Plan plan = make_search_allocator()->solve(p);
        CHECK(plan.status == SolveStatus::optimal);
        CHECK(plan.of(Agent::robot).front() == 2);
        for (const TaskCompletion& c : plan.completion) CHECK(c.task != 0);  // done: not in the plan
    }
}

TEST_CASE("make_problem rejects impossible states", "[problem_builder]") {
    const Layout l = small_layout();
    LayoutState s;
    s.done = {0, 1, 2};
    CHECK_THROWS_AS(make_problem(l, s), ProblemError);  // nothing left
    s.done = {3};
    CHECK_THROWS_AS(make_problem(l, s), ProblemError);  // out of range
    s.done = {0};
    s.first[index(Agent::human)] = 0;
    CHECK_THROWS_WITH(make_problem(l, s), Catch::Contains("\"a\" is done"));
    s = {};
    s.first[index(Agent::human)] = 7;
    CHECK_THROWS_AS(make_problem(l, s), ProblemError);
    s = {};
    s.position[index(Agent::robot)] = Vec2(std::nan(""), 0);
    CHECK_THROWS_AS(make_problem(l, s), ProblemError);
    s = {};
    s.waiting[index(Agent::robot)] = true;  // waiting, but on no task
    CHECK_THROWS_WITH(make_problem(l, s), Catch::Contains("robot waiting"));
}

TEST_CASE("make_problem into a problem: a waiting agent, and the storage reused", "[problem_builder]") {
    // The Replanner's way (every re-plan): the same problem as the returned
    // one, whatever the problem held before, a waiting agent's task forced.
    const Layout l = small_layout();
    AllocationProblem p = make_problem(l, LayoutState{});
    p.agent(Agent::human).first = 0;  // left over from an earlier plan: must not survive
    LayoutState s;
    s.done = {2};
    s.first[index(Agent::robot)] = 1;
    s.waiting[index(Agent::robot)] = true;
    s.position[index(Agent::robot)] = Vec2(5, 0);
    make_problem(l, s, p);
    REQUIRE(p.tasks.size() == 2);
    CHECK(p.tasks[0].layout_index == 0);
    CHECK(p.tasks[1].layout_index == 1);
    CHECK_FALSE(p.agent(Agent::human).first.has_value());
    CHECK_FALSE(p.agent(Agent::human).waiting);
    CHECK(p.agent(Agent::robot).first == std::optional<TaskIndex>(1));
    CHECK(p.agent(Agent::robot).waiting);
    const AllocationProblem fresh = make_problem(l, s);
    CHECK(fresh.tasks.size() == p.tasks.size());
    CHECK(fresh.agent(Agent::robot).waiting);
    validate_problem(p);
    // The robot waits at the joint task: the human must come to it first.
    const Plan plan = make_search_allocator()->solve(p);
    REQUIRE(plan.status == SolveStatus::optimal);
    CHECK(plan.of(Agent::robot).front() == 1);
    // A done task given twice, and a first task done: the error as from the returned form.
    s.done = {1, 1};
    CHECK_THROWS_WITH(make_problem(l, s, p), Catch::Contains("\"b\" is done"));
}

TEST_CASE("require_task names what asked and the layout's ids", "[problem_builder]") {
    const Layout l = small_layout();
    CHECK(require_task(l, "c", "--done") == 2);
    CHECK_THROWS_AS(require_task(l, "zz", "--done"), InputError);
    CHECK_THROWS_WITH(require_task(l, "zz", "--done"),
                      Catch::StartsWith("--done: unknown task id \"zz\"") && Catch::Contains("\"a\", \"b\", \"c\""));
}

TEST_CASE("the example layouts load and solve to the brute-force optimum", "[problem_builder][examples]") {
    const std::filesystem::path dir = test::source_path("data/layouts/examples");
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".json") continue;
        INFO(entry.path().string());
        ++count;
        const Layout l = load_layout(entry.path());
        // Paper-like stimuli (docs/model.md §9.1): 5 or 6 tasks, in the default domain.
        CHECK(l.tasks.size() >= 5);
        CHECK(l.tasks.size() <= 6);
        for (const Task& t : l.tasks) CHECK(((t.pos.array() >= 0).all() && (t.pos.array() <= 10).all()));
        const AllocationProblem p = make_problem(l, LayoutState{});
        const auto expected = test::brute_force(p);
        const Plan plan = make_search_allocator()->solve(p);
        REQUIRE(plan.status == SolveStatus::optimal);
        CHECK(plan.makespan == Approx(expected.makespan).margin(1e-9));
        CHECK(plan.total == Approx(expected.total).margin(1e-9));
    }
    CHECK(count >= 2);
}

TEST_CASE("the README's worked example: grid.json has makespan 18 and total 57", "[problem_builder][examples]") {
    // Hand-computed in README.md: s1, s2 at 3; j2 at 8; s3 at 11; j1 at 14; j3 at 18.
    const Layout l = load_layout(test::source_path("data/layouts/examples/grid.json"));
    const Plan plan = make_search_allocator()->solve(make_problem(l, LayoutState{}));
    CHECK(plan.makespan == Approx(18.0).margin(1e-12));
    CHECK(plan.total == Approx(57.0).margin(1e-12));
}
