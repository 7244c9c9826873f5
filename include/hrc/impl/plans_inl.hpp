#pragma once
// Definitions of hrc/detail/plans.hpp (docs/model.md §5.2, §5.3).

#include "hrc/detail/plans.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <span>
#include <string>

namespace hrc::detail {

HRC_INLINE Firsts forced_firsts(const AllocationProblem& problem) {
    Firsts first;
    for (int a = 0; a < 2; ++a) {
        const auto ua = static_cast<std::size_t>(a);
        const std::optional<TaskIndex> f = problem.agents[ua].first;
        if (!f) continue;
        first[ua] = find_problem_task(problem, *f);
        if (!first[ua])
            throw LogicError("allocation: forced first task " + std::to_string(*f) +
                             " is not the problem's (validate_problem was not called)");
    }
    return first;
}

HRC_INLINE bool firsts_conflict(const AllocationProblem& problem, const Firsts& first) {
    if (!first[0] || !first[1]) return false;
    const bool both_joint = problem.task(*first[0]).joint && problem.task(*first[1]).joint;
    return (both_joint && *first[0] != *first[1]) || (*first[0] == *first[1] && !problem.task(*first[0]).joint);
}

HRC_INLINE std::optional<Schedule> schedule(const AllocationProblem& problem, const Firsts& first,
                                            const Sequences& seq) {
    const int n = problem.size();

    // Membership: singles exactly once overall, joints exactly once per agent.
    // (Counted on the stack for the usual sizes: a small problem is solved in
    // about a microsecond, and an allocation is a noticeable part of that.)
    std::array<std::array<int, 2>, 32> small_count;  // the first n zeroed below
    std::vector<std::array<int, 2>> large_count;
    if (n > static_cast<int>(small_count.size())) large_count.resize(static_cast<std::size_t>(n));
    const std::span<std::array<int, 2>> count =
        large_count.empty() ? std::span<std::array<int, 2>>(small_count).first(static_cast<std::size_t>(n))
                            : std::span<std::array<int, 2>>(large_count);
    std::fill(count.begin(), count.end(), std::array<int, 2>{0, 0});
    for (int a = 0; a < 2; ++a)
        for (ProblemIndex t : seq[static_cast<std::size_t>(a)]) {
            if (t.value < 0 || t.value >= n) return std::nullopt;
            ++count[t.slot()][static_cast<std::size_t>(a)];
        }
    for (int t = 0; t < n; ++t) {
        const auto [h, r] = count[static_cast<std::size_t>(t)];
        if (problem.tasks[static_cast<std::size_t>(t)].joint ? (h != 1 || r != 1) : (h + r != 1)) return std::nullopt;
    }
    for (std::size_t a = 0; a < 2; ++a)
        if (first[a] && (seq[a].empty() || seq[a].front() != *first[a])) return std::nullopt;

    // Walk both sequences, synchronising on joint tasks in order.
    Schedule out;
    out.completion.resize(static_cast<std::size_t>(n));
    for (std::size_t t = 0; t < out.completion.size(); ++t) out.completion[t].task = problem.tasks[t].layout_index;
    std::array<std::size_t, 2> next = {0, 0};
    Timeline line(problem, first);
    for (;;) {
        // Each agent does its singles up to its next joint task (or the end).
        std::array<std::optional<ProblemIndex>, 2> joint;
        for (int a = 0; a < 2; ++a) {
            const auto ua = static_cast<std::size_t>(a);
            const auto& s = seq[ua];
            for (; next[ua] < s.size(); ++next[ua]) {
                const ProblemIndex t = s[next[ua]];
                const double arrival = line.arrive(a, t);
                if (problem.task(t).joint) {
                    joint[ua] = t;
                    ++next[ua];
                    break;
                }
                out.completion[t.slot()].time = arrival;
            }
        }
        if (joint[0] != joint[1]) return std::nullopt;  // different joint orders: deadlock
        if (!joint[0]) break;
        out.completion[joint[0]->slot()].time = line.meet();
    }
    for (const TaskCompletion& c : out.completion) {
        out.makespan = std::max(out.makespan, c.time);
        out.total += c.time;
    }
    return out;
}

HRC_INLINE std::optional<Plan> make_plan(const AllocationProblem& problem, const Firsts& first, const Sequences& seq) {
    std::optional<Schedule> timed = schedule(problem, first, seq);
    if (!timed) return std::nullopt;
    Plan plan;
    for (std::size_t a = 0; a < 2; ++a) {
        plan.sequence[a].reserve(seq[a].size());
        for (ProblemIndex t : seq[a]) plan.sequence[a].push_back(problem.task(t).layout_index);
    }
    plan.completion = std::move(timed->completion);
    plan.makespan = timed->makespan;
    plan.total = timed->total;
    return plan;
}

HRC_INLINE Plan valid_plan(const AllocationProblem& problem, const Firsts& first, const Sequences& seq,
                           std::string_view who) {
    std::optional<Plan> plan = make_plan(problem, first, seq);
    if (!plan) throw LogicError(std::string(who) + ": internal error, built an invalid plan");
    return std::move(*plan);
}

HRC_INLINE std::optional<Sequences> problem_sequences(const AllocationProblem& problem,
                                                      const std::vector<TaskIndex>& human,
                                                      const std::vector<TaskIndex>& robot) {
    Sequences out;
    const std::array<const std::vector<TaskIndex>*, 2> in = {&human, &robot};
    for (std::size_t a = 0; a < 2; ++a) {
        out[a].reserve(in[a]->size());
        for (TaskIndex t : *in[a]) {
            const std::optional<ProblemIndex> p = find_problem_task(problem, t);
            if (!p) return std::nullopt;
            out[a].push_back(*p);
        }
    }
    return out;
}

}  // namespace hrc::detail
