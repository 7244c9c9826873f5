#pragma once
// Definitions of hrc/allocation.hpp: problem construction and validation,
// plan re-simulation (docs/model.md §5).

#include "hrc/allocation.hpp"
#include "hrc/detail/plans.hpp"
#include "hrc/error.hpp"
#include "hrc/impl/util.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hrc {

namespace detail {
inline constexpr std::array<EnumName<AllocatorKind>, 2> allocator_kind_names = {
    {{AllocatorKind::search, "search"}, {AllocatorKind::milp, "milp"}}};
inline constexpr std::array<EnumName<SolveStatus>, 4> solve_status_names = {{{SolveStatus::optimal, "optimal"},
                                                                             {SolveStatus::time_limit, "time_limit"},
                                                                             {SolveStatus::infeasible, "infeasible"},
                                                                             {SolveStatus::heuristic, "heuristic"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(AllocatorKind kind) {
    return detail::enum_name(detail::allocator_kind_names, kind);
}

HRC_INLINE AllocatorKind parse_allocator_kind(std::string_view text) {
    return detail::parse_enum(detail::allocator_kind_names, text, "allocator");
}

HRC_INLINE void validate(const AllocatorOptions& options) {
    const double t = options.time_limit;
    if (!(std::isfinite(t) && t > 0 && t <= max_allocator_time_limit))
        throw ParameterError("allocator time limit", "allocator time limit: " + number(t) +
                                                         " must be a number of seconds in (0, 86400]");
}

HRC_INLINE AllocationProblem make_problem(const Layout& layout) {
    AllocationProblem problem;
    problem.speed = layout.speed;
    problem.agent(Agent::human).pos = layout.human;
    problem.agent(Agent::robot).pos = layout.robot;
    problem.tasks.reserve(layout.tasks.size());
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        problem.tasks.push_back({layout.tasks[i].pos, is_joint(layout.tasks[i]), static_cast<TaskIndex>(i)});
    return problem;
}

HRC_INLINE void validate_problem(const AllocationProblem& problem) {
    if (!(std::isfinite(problem.speed) && problem.speed > 0))
        throw ProblemError("allocation problem: speed " + number(problem.speed) + " must be finite and > 0");
    const int n = problem.size();
    // Messages are built only on failure: every solve validates its problem.
    for (int i = 0; i < n; ++i) {
        const AllocationTask& t = problem.tasks[static_cast<std::size_t>(i)];
        auto where = [i] { return "allocation problem: tasks[" + std::to_string(i) + "]"; };
        if (!t.pos.allFinite()) throw ProblemError(where() + " has a non-finite position");
        if (t.layout_index < 0)
            throw ProblemError(where() + " has layout index " + std::to_string(t.layout_index) + " (must be >= 0)");
        if (i > 0 && t.layout_index <= problem.tasks[static_cast<std::size_t>(i - 1)].layout_index)
            throw ProblemError(where() + " has layout index " + std::to_string(t.layout_index) +
                               ", not above the previous task's (tasks must be in layout order)");
    }
    for (Agent a : agents) {
        const AgentStart& s = problem.agent(a);
        auto who = [a] { return "allocation problem: " + std::string(to_string(a)); };
        if (!s.pos.allFinite()) throw ProblemError(who() + " position is not finite");
        std::optional<ProblemIndex> first;
        if (s.first) {
            first = find_problem_task(problem, *s.first);
            if (!first)
                throw ProblemError(who() + " first task " + std::to_string(*s.first) +
                                   " is not one of the problem's tasks (layout indices)");
        }
        if (s.waiting && (!first || !problem.task(*first).joint))
            throw ProblemError(who() + " waits, but its first task is not a joint task");
    }
}

HRC_INLINE std::optional<ProblemIndex> find_problem_task(const AllocationProblem& problem, TaskIndex t) {
    // Tasks are in layout order (validate_problem), so a binary search finds it.
    const auto it = std::lower_bound(problem.tasks.begin(), problem.tasks.end(), t,
                                     [](const AllocationTask& task, TaskIndex v) { return task.layout_index < v; });
    if (it == problem.tasks.end() || it->layout_index != t) return std::nullopt;
    return ProblemIndex{static_cast<int>(it - problem.tasks.begin())};
}

HRC_INLINE std::string_view to_string(SolveStatus status) {
    const std::string_view name = detail::enum_name(detail::solve_status_names, status, {});
    if (name.empty()) throw LogicError("SolveStatus " + std::to_string(static_cast<int>(status)) + " has no name");
    return name;
}

HRC_INLINE SolveStatus parse_solve_status(std::string_view text) {
    return detail::parse_enum(detail::solve_status_names, text, "solve status");
}

HRC_INLINE std::optional<Schedule> schedule_plan(const AllocationProblem& problem, const std::vector<TaskIndex>& human,
                                                 const std::vector<TaskIndex>& robot) {
    validate_problem(problem);
    const std::optional<detail::Sequences> seq = detail::problem_sequences(problem, human, robot);
    if (!seq) return std::nullopt;
    return detail::schedule(problem, detail::forced_firsts(problem), *seq);
}

}  // namespace hrc
