#pragma once
// The search allocator's heuristic: greedy insertion and local search over
// "slot plans" (docs/model.md §5 timing, docs/allocation.md).

#include "hrc/detail/search_heuristic.hpp"

#include <algorithm>

// Its pieces are in their own namespace: in a header-only build every
// allocator's internals meet in one translation unit.
namespace hrc::detail::heuristic {

struct Cost {
    double makespan = inf;
    double total = inf;
};
inline bool better(const Cost& a, const Cost& b) { return lex_better(a.makespan, a.total, b.makespan, b.total); }

// Heuristic: joint order plus, per agent and segment, a list of single tasks.

struct SlotPlan {
    std::vector<ProblemIndex> joints;                            // in order
    std::array<std::vector<std::vector<ProblemIndex>>, 2> slot;  // [agent][segment 0..J] singles
};

HRC_INLINE Sequences flatten(const SlotPlan& p) {
    Sequences seq;
    for (int a = 0; a < 2; ++a) {
        for (std::size_t k = 0; k <= p.joints.size(); ++k) {
            const auto& s = p.slot[static_cast<std::size_t>(a)][k];
            seq[static_cast<std::size_t>(a)].insert(seq[static_cast<std::size_t>(a)].end(), s.begin(), s.end());
            if (k < p.joints.size()) seq[static_cast<std::size_t>(a)].push_back(p.joints[k]);
        }
    }
    return seq;
}

// Times a slot plan that may hold only some of the tasks (docs/model.md §5
// timing) from the agents' starting `line`. Inline: called for every candidate move.
inline Cost evaluate(Timeline line, const SlotPlan& p) {
    Cost cost{0, 0};
    for (std::size_t k = 0; k <= p.joints.size(); ++k) {
        for (int a = 0; a < 2; ++a) {
            for (ProblemIndex t : p.slot[static_cast<std::size_t>(a)][k]) {
                const double done = line.arrive(a, t);
                cost.total += done;
                cost.makespan = std::max(cost.makespan, done);
            }
            if (k < p.joints.size()) line.arrive(a, p.joints[k]);
        }
        if (k < p.joints.size()) {
            const double done = line.meet();
            cost.total += done;
            cost.makespan = std::max(cost.makespan, done);
        }
    }
    return cost;
}

// Greedy insertion of every task at its best place, then first-improvement
// moves (relocate a single task, move a joint task in the order) until none
// helps or the deadline passes. Forced first tasks stay first.
HRC_INLINE SlotPlan plan(const AllocationProblem& problem, std::chrono::steady_clock::time_point deadline) {
    using Clock = std::chrono::steady_clock;
    const Firsts first = forced_firsts(problem);
    const Timeline start(problem, first);
    auto evaluate = [&start](const SlotPlan& p) { return heuristic::evaluate(start, p); };
    SlotPlan plan;
    plan.slot[0].resize(1);
    plan.slot[1].resize(1);
    // Forced tasks first.
    std::optional<ProblemIndex> forced_joint;
    for (std::size_t a = 0; a < 2; ++a) {
        if (!first[a]) continue;
        if (problem.task(*first[a]).joint)
            forced_joint = first[a];
        else
            plan.slot[a][0].push_back(*first[a]);
    }
    if (forced_joint) {
        plan.joints.push_back(*forced_joint);
        plan.slot[0].emplace_back();
        plan.slot[1].emplace_back();
    }
    auto locked_joint = [&](std::size_t k) { return k == 0 && forced_joint; };
    // Joint tasks can be inserted at position 0 only without a forced joint,
    // and singles in segment 0 of an agent forced to a joint never.
    auto slot_open = [&](int a, std::size_t k) {
        const std::optional<ProblemIndex>& f = first[static_cast<std::size_t>(a)];
        return !(k == 0 && f && problem.task(*f).joint);
    };
    auto first_pos = [&](int a, std::size_t k) -> std::size_t {
        const std::optional<ProblemIndex>& f = first[static_cast<std::size_t>(a)];
        return (k == 0 && f && !problem.task(*f).joint) ? 1 : 0;
    };

    auto insert_joint = [&](SlotPlan& p, ProblemIndex t, std::size_t k) {
        p.joints.insert(p.joints.begin() + static_cast<std::ptrdiff_t>(k), t);
        // Segment k splits: the singles before the new joint stay in k; after it, k+1 starts empty.
        for (int a = 0; a < 2; ++a)
            p.slot[a].insert(p.slot[a].begin() + static_cast<std::ptrdiff_t>(k) + 1, std::vector<ProblemIndex>{});
    };

    // Joint tasks by nearest insertion, then singles.
    std::vector<ProblemIndex> order;
    for (int i = 0; i < problem.size(); ++i)
        if (const ProblemIndex t{i}; problem.task(t).joint && t != forced_joint) order.push_back(t);
    for (int i = 0; i < problem.size(); ++i)
        if (const ProblemIndex t{i}; !problem.task(t).joint && t != first[0] && t != first[1]) order.push_back(t);
    for (ProblemIndex t : order) {
        SlotPlan best_plan;
        Cost best;
        if (problem.task(t).joint) {
            for (std::size_t k = forced_joint ? 1 : 0; k <= plan.joints.size(); ++k) {
                SlotPlan p = plan;
                insert_joint(p, t, k);
                const Cost c = evaluate(p);
                if (better(c, best)) best = c, best_plan = std::move(p);
            }
        } else {
            for (int a = 0; a < 2; ++a)
                for (std::size_t k = 0; k <= plan.joints.size(); ++k) {
                    if (!slot_open(a, k)) continue;
                    for (std::size_t i = first_pos(a, k); i <= plan.slot[a][k].size(); ++i) {
                        SlotPlan p = plan;
                        p.slot[a][k].insert(p.slot[a][k].begin() + static_cast<std::ptrdiff_t>(i), t);
                        const Cost c = evaluate(p);
                        if (better(c, best)) best = c, best_plan = std::move(p);
                    }
                }
        }
        plan = std::move(best_plan);
    }

    // Local search.
    Cost current = evaluate(plan);
    bool improved = true;
    while (improved && Clock::now() < deadline) {
        improved = false;
        // Relocate each single task.
        for (int a0 = 0; a0 < 2 && !improved; ++a0)
            for (std::size_t k0 = 0; k0 <= plan.joints.size() && !improved; ++k0)
                for (std::size_t i0 = first_pos(a0, k0); i0 < plan.slot[a0][k0].size() && !improved; ++i0) {
                    SlotPlan base = plan;
                    const ProblemIndex t = base.slot[a0][k0][i0];
                    base.slot[a0][k0].erase(base.slot[a0][k0].begin() + static_cast<std::ptrdiff_t>(i0));
                    for (int a = 0; a < 2 && !improved; ++a)
                        for (std::size_t k = 0; k <= base.joints.size() && !improved; ++k) {
                            if (!slot_open(a, k)) continue;
                            for (std::size_t i = first_pos(a, k); i <= base.slot[a][k].size(); ++i) {
                                SlotPlan p = base;
                                p.slot[a][k].insert(p.slot[a][k].begin() + static_cast<std::ptrdiff_t>(i), t);
                                const Cost c = evaluate(p);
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
                const Cost c = evaluate(p);
                if (better(c, current)) current = c, plan = std::move(p), improved = true;
            }
    }
    return plan;
}

}  // namespace hrc::detail::heuristic

namespace hrc::detail {

HRC_INLINE Sequences heuristic_sequences(const AllocationProblem& problem,
                                         std::chrono::steady_clock::time_point deadline) {
    return heuristic::flatten(heuristic::plan(problem, deadline));
}

}  // namespace hrc::detail
