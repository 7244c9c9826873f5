#pragma once
// Shared helpers for hrc's tests: property-test settings, random instances,
// and a brute-force reference allocator.

#include "hrc/allocation.hpp"
#include "hrc/layout.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace hrc::test {

extern int property_cases;
extern std::uint64_t property_seed;

inline constexpr double inf = std::numeric_limits<double>::infinity();

inline std::string source_path(const std::string& rel) { return std::string(HRC_SOURCE_DIR) + "/" + rel; }

/// A random problem: n tasks uniform in [0,10]^2, each joint with probability
/// p_joint, agents uniform too.
inline AllocationProblem random_problem(std::mt19937_64& rng, int n, double p_joint) {
    std::uniform_real_distribution<double> coord(0.0, 10.0);
    std::bernoulli_distribution joint(p_joint);
    AllocationProblem p;
    for (int i = 0; i < n; ++i) p.tasks.push_back({Vec2(coord(rng), coord(rng)), joint(rng), i});
    p.agent(Agent::human).pos = Vec2(coord(rng), coord(rng));
    p.agent(Agent::robot).pos = Vec2(coord(rng), coord(rng));
    return p;
}

/// Tasks on the x axis (position, joint?), the human and the robot on it too.
inline AllocationProblem line_problem(std::vector<std::pair<double, bool>> tasks, double human_x, double robot_x) {
    AllocationProblem p;
    for (std::size_t i = 0; i < tasks.size(); ++i)
        p.tasks.push_back({Vec2(tasks[i].first, 0.0), tasks[i].second, static_cast<TaskIndex>(i)});
    p.agent(Agent::human).pos = Vec2(human_x, 0);
    p.agent(Agent::robot).pos = Vec2(robot_x, 0);
    return p;
}

/// The plan is valid and its reported times are those of a re-simulation.
inline void check_plan_valid(const AllocationProblem& problem, const Plan& plan) {
    const auto s = schedule_plan(problem, plan.sequence[0], plan.sequence[1]);
    REQUIRE(s.has_value());
    CHECK(s->makespan == Approx(plan.makespan).margin(1e-9));
    CHECK(s->total == Approx(plan.total).margin(1e-9));
    REQUIRE(s->completion.size() == plan.completion.size());
    for (std::size_t i = 0; i < s->completion.size(); ++i) {
        CHECK(s->completion[i].task == plan.completion[i].task);
        CHECK(s->completion[i].time == Approx(plan.completion[i].time).margin(1e-9));
    }
}

/// Every allocator this build has, by name: hand cases run for each.
inline std::vector<std::pair<std::string, std::unique_ptr<Allocator>>> every_allocator() {
    std::vector<std::pair<std::string, std::unique_ptr<Allocator>>> all;
    all.emplace_back("search", make_search_allocator());
#if HRC_HAS_GLPK
    all.emplace_back("milp", make_milp_allocator());
#endif
    return all;
}

struct BruteForceResult {
    bool feasible = false;
    double makespan = 0;
    double total = 0;
};

/// Calls f(human, robot, schedule) for every valid pair of sequences: each
/// single task in one of them, every joint task in both, in every order.
template <class F>
void for_each_plan(const AllocationProblem& problem, F&& f) {
    const int n = static_cast<int>(problem.tasks.size());
    std::vector<int> joints, singles;
    for (int t = 0; t < n; ++t) (problem.tasks[t].joint ? joints : singles).push_back(t);
    const int ns = static_cast<int>(singles.size());
    for (std::uint32_t mask = 0; mask < (1u << ns); ++mask) {
        std::vector<int> h = joints, r = joints;
        for (int s = 0; s < ns; ++s) (mask >> s & 1u ? h : r).push_back(singles[s]);
        std::sort(h.begin(), h.end());
        do {
            std::sort(r.begin(), r.end());
            do {
                if (const auto sched = schedule_plan(problem, h, r)) f(h, r, *sched);
            } while (std::next_permutation(r.begin(), r.end()));
        } while (std::next_permutation(h.begin(), h.end()));
    }
}

/// Every plan there is: each subset of single tasks for the human, every
/// order of each agent's tasks; schedule_plan rejects the invalid ones.
inline BruteForceResult brute_force(const AllocationProblem& problem) {
    BruteForceResult best;
    for_each_plan(problem, [&](const std::vector<int>&, const std::vector<int>&, const Schedule& sched) {
        if (!best.feasible || lex_better(sched.makespan, sched.total, best.makespan, best.total))
            best = {true, sched.makespan, sched.total};
    });
    return best;
}

/// A solver's plan against the brute force: infeasible exactly when no plan
/// exists, else optimal, valid, and with the brute force's makespan and total.
inline void check_against_brute_force(const AllocationProblem& problem, const Plan& plan) {
    const BruteForceResult expected = brute_force(problem);
    if (!expected.feasible) {
        CHECK(plan.status == SolveStatus::infeasible);
        return;
    }
    REQUIRE(plan.status == SolveStatus::optimal);
    CHECK(plan.makespan == Approx(expected.makespan).margin(1e-6));
    CHECK(plan.total == Approx(expected.total).margin(1e-6));
    check_plan_valid(problem, plan);
}

/// Tasks on the x axis (position, joint?), named "t0", "t1", ..., the human
/// and the robot on it too: a layout whose trials can be worked out by hand.
inline Layout line_layout(std::vector<std::pair<double, bool>> tasks, double human_x, double robot_x) {
    Layout l;
    l.name = "line";
    l.human = Vec2(human_x, 0);
    l.robot = Vec2(robot_x, 0);
    for (std::size_t i = 0; i < tasks.size(); ++i) {
        std::string id = "t";
        id += std::to_string(i);  // not "t" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
        l.tasks.push_back({id, tasks[i].second ? TaskKind::joint : TaskKind::single, Vec2(tasks[i].first, 0.0)});
    }
    return l;
}

/// random_problem as a layout, named "random", tasks "t0", "t1", ...
inline Layout random_layout(std::mt19937_64& rng, int n, double p_joint) {
    const AllocationProblem p = random_problem(rng, n, p_joint);
    Layout l;
    l.name = "random";
    l.human = p.agent(Agent::human).pos;
    l.robot = p.agent(Agent::robot).pos;
    for (std::size_t i = 0; i < p.tasks.size(); ++i) {
        std::string id = "t";
        id += std::to_string(i);  // not "t" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
        l.tasks.push_back({id, p.tasks[i].joint ? TaskKind::joint : TaskKind::single, p.tasks[i].pos});
    }
    return l;
}

/// Tasks on distinct points of a small integer grid (side x side), agents on
/// grid points too: many plans tie, which exercises the tie rule.
inline AllocationProblem grid_problem(std::mt19937_64& rng, int n, double p_joint, int side) {
    std::vector<Vec2> points;
    for (int x = 0; x < side; ++x)
        for (int y = 0; y < side; ++y) points.emplace_back(x, y);
    std::shuffle(points.begin(), points.end(), rng);
    std::bernoulli_distribution joint(p_joint);
    std::uniform_int_distribution<int> coord(0, side - 1);
    AllocationProblem p;
    for (int i = 0; i < n; ++i) p.tasks.push_back({points[static_cast<std::size_t>(i)], joint(rng), i});
    p.agent(Agent::human).pos = Vec2(coord(rng), coord(rng));
    p.agent(Agent::robot).pos = Vec2(coord(rng), coord(rng));
    return p;
}

/// Every optimal plan of a problem, and the canonical one (docs/model.md §5):
/// makespan within makespan_tie of the least, total within total_tie of the least
/// among those, then the smallest (human sequence, robot sequence).
struct BruteForceOptima {
    bool feasible = false;
    int count = 0;  // optimal plans
    std::array<std::vector<int>, 2> canonical;
};

inline BruteForceOptima brute_force_optima(const AllocationProblem& problem) {
    struct Candidate {
        double makespan, total;
        std::array<std::vector<int>, 2> seq;
    };
    std::vector<Candidate> all;
    for_each_plan(problem, [&](const std::vector<int>& h, const std::vector<int>& r, const Schedule& sched) {
        all.push_back({sched.makespan, sched.total, {h, r}});
    });
    BruteForceOptima out;
    if (all.empty()) return out;
    out.feasible = true;
    double makespan = all.front().makespan;
    for (const auto& c : all) makespan = std::min(makespan, c.makespan);
    double total = std::numeric_limits<double>::infinity();
    for (const auto& c : all)
        if (c.makespan <= makespan + makespan_tie) total = std::min(total, c.total);
    bool first = true;
    for (const auto& c : all) {
        if (c.makespan > makespan + makespan_tie || c.total > total + total_tie) continue;
        ++out.count;
        if (first || c.seq < out.canonical) out.canonical = c.seq;
        first = false;
    }
    return out;
}

}  // namespace hrc::test
