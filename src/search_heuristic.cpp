// The search allocator's heuristic: greedy insertion and local search over
// "slot plans" (docs/model.md §5 timing, docs/allocation.md).

#include "search_heuristic.hpp"

#include <algorithm>
#include <limits>

namespace hrc::detail {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double inf = std::numeric_limits<double>::infinity();

struct Cost {
    double makespan = inf;
    double total = inf;
};
bool better(const Cost& a, const Cost& b) { return lex_better(a.makespan, a.total, b.makespan, b.total); }

// Heuristic: joint order plus, per agent and segment, a list of single tasks.

struct SlotPlan {
    std::vector<int> joints;                            // problem task indices, in order
    std::array<std::vector<std::vector<int>>, 2> slot;  // [agent][segment 0..J] singles
};

std::array<std::vector<int>, 2> flatten(const SlotPlan& p) {
    std::array<std::vector<int>, 2> seq;
    for (int a = 0; a < 2; ++a) {
        for (std::size_t k = 0; k <= p.joints.size(); ++k) {
            const auto& s = p.slot[static_cast<std::size_t>(a)][k];
            seq[static_cast<std::size_t>(a)].insert(seq[static_cast<std::size_t>(a)].end(), s.begin(), s.end());
            if (k < p.joints.size()) seq[static_cast<std::size_t>(a)].push_back(p.joints[k]);
        }
    }
    return seq;
}

// Times a slot plan that may hold only some of the tasks (docs/model.md §5 timing).
Cost evaluate(const AllocationProblem& problem, const SlotPlan& p) {
    std::array<Vec2, 2> pos;
    for (int a = 0; a < 2; ++a) {
        const AgentStart& s = problem.agents[a];
        pos[a] = s.waiting ? problem.tasks[s.first].pos : s.pos;
    }
    std::array<double, 2> time = {0, 0};
    Cost cost{0, 0};
    for (std::size_t k = 0; k <= p.joints.size(); ++k) {
        for (int a = 0; a < 2; ++a) {
            for (int t : p.slot[a][k]) {
                time[a] += (problem.tasks[t].pos - pos[a]).norm() / problem.speed;
                pos[a] = problem.tasks[t].pos;
                cost.total += time[a];
                cost.makespan = std::max(cost.makespan, time[a]);
            }
            if (k < p.joints.size()) {
                time[a] += (problem.tasks[p.joints[k]].pos - pos[a]).norm() / problem.speed;
                pos[a] = problem.tasks[p.joints[k]].pos;
            }
        }
        if (k < p.joints.size()) {
            const double done = std::max(time[0], time[1]);
            time = {done, done};
            cost.total += done;
            cost.makespan = std::max(cost.makespan, done);
        }
    }
    return cost;
}

// Greedy insertion of every task at its best place, then first-improvement
// moves (relocate a single task, move a joint task in the order) until none
// helps or the deadline passes. Forced first tasks stay first.
SlotPlan heuristic_plan(const AllocationProblem& problem, Clock::time_point deadline) {
    const int n = static_cast<int>(problem.tasks.size());
    const int fh = problem.agents[0].first, fr = problem.agents[1].first;
    SlotPlan plan;
    plan.slot[0].resize(1);
    plan.slot[1].resize(1);
    // Forced tasks first.
    int forced_joint = -1;
    for (int a = 0; a < 2; ++a) {
        const int f = problem.agents[a].first;
        if (f < 0) continue;
        if (problem.tasks[f].joint)
            forced_joint = f;
        else
            plan.slot[a][0].push_back(f);
    }
    if (forced_joint >= 0) {
        plan.joints.push_back(forced_joint);
        plan.slot[0].emplace_back();
        plan.slot[1].emplace_back();
    }
    auto locked_joint = [&](std::size_t k) { return k == 0 && forced_joint >= 0; };
    // Joint tasks can be inserted at position 0 only without a forced joint,
    // and singles in segment 0 of an agent forced to a joint never.
    auto slot_open = [&](int a, std::size_t k) {
        const int f = problem.agents[a].first;
        return !(k == 0 && f >= 0 && problem.tasks[f].joint);
    };
    auto first_pos = [&](int a, std::size_t k) -> std::size_t {
        const int f = problem.agents[a].first;
        return (k == 0 && f >= 0 && !problem.tasks[f].joint) ? 1 : 0;
    };

    auto insert_joint = [&](SlotPlan& p, int t, std::size_t k) {
        p.joints.insert(p.joints.begin() + static_cast<std::ptrdiff_t>(k), t);
        // Segment k splits: the singles before the new joint stay in k; after it, k+1 starts empty.
        for (int a = 0; a < 2; ++a)
            p.slot[a].insert(p.slot[a].begin() + static_cast<std::ptrdiff_t>(k) + 1, std::vector<int>{});
    };

    // Joint tasks by nearest insertion, then singles.
    std::vector<int> order;
    for (int t = 0; t < n; ++t)
        if (problem.tasks[t].joint && t != forced_joint) order.push_back(t);
    for (int t = 0; t < n; ++t)
        if (!problem.tasks[t].joint && t != fh && t != fr) order.push_back(t);
    for (int t : order) {
        SlotPlan best_plan;
        Cost best;
        if (problem.tasks[t].joint) {
            for (std::size_t k = forced_joint >= 0 ? 1 : 0; k <= plan.joints.size(); ++k) {
                SlotPlan p = plan;
                insert_joint(p, t, k);
                const Cost c = evaluate(problem, p);
                if (better(c, best)) best = c, best_plan = std::move(p);
            }
        } else {
            for (int a = 0; a < 2; ++a)
                for (std::size_t k = 0; k <= plan.joints.size(); ++k) {
                    if (!slot_open(a, k)) continue;
                    for (std::size_t i = first_pos(a, k); i <= plan.slot[a][k].size(); ++i) {
                        SlotPlan p = plan;
                        p.slot[a][k].insert(p.slot[a][k].begin() + static_cast<std::ptrdiff_t>(i), t);
                        const Cost c = evaluate(problem, p);
                        if (better(c, best)) best = c, best_plan = std::move(p);
                    }
                }
        }
        plan = std::move(best_plan);
    }

    // Local search.
    Cost current = evaluate(problem, plan);
    bool improved = true;
    while (improved && Clock::now() < deadline) {
        improved = false;
        // Relocate each single task.
        for (int a0 = 0; a0 < 2 && !improved; ++a0)
            for (std::size_t k0 = 0; k0 <= plan.joints.size() && !improved; ++k0)
                for (std::size_t i0 = first_pos(a0, k0); i0 < plan.slot[a0][k0].size() && !improved; ++i0) {
                    SlotPlan base = plan;
                    const int t = base.slot[a0][k0][i0];
                    base.slot[a0][k0].erase(base.slot[a0][k0].begin() + static_cast<std::ptrdiff_t>(i0));
                    for (int a = 0; a < 2 && !improved; ++a)
                        for (std::size_t k = 0; k <= base.joints.size() && !improved; ++k) {
                            if (!slot_open(a, k)) continue;
                            for (std::size_t i = first_pos(a, k); i <= base.slot[a][k].size(); ++i) {
                                SlotPlan p = base;
                                p.slot[a][k].insert(p.slot[a][k].begin() + static_cast<std::ptrdiff_t>(i), t);
                                const Cost c = evaluate(problem, p);
                                if (better(c, current)) {
                                    current = c, plan = std::move(p), improved = true;
                                    break;
                                }
                            }
                        }
                }
        // Swap two joint tasks in the order.
        for (std::size_t x = 0; x < plan.joints.size() && !improved; ++x)
            for (std::size_t y = x + 1; y < plan.joints.size() && !improved; ++y) {
                if (locked_joint(x)) continue;
                SlotPlan p = plan;
                std::swap(p.joints[x], p.joints[y]);
                const Cost c = evaluate(problem, p);
                if (better(c, current)) current = c, plan = std::move(p), improved = true;
            }
    }
    return plan;
}

}  // namespace

std::array<std::vector<int>, 2> heuristic_sequences(const AllocationProblem& problem, Clock::time_point deadline) {
    return flatten(heuristic_plan(problem, deadline));
}

}  // namespace hrc::detail
