#pragma once
// Allocation problems from a layout and a state (docs/model.md §5.1). Ids in
// messages are JSON-quoted: they are arbitrary strings (a command-line id need
// not even be UTF-8), and a message stays one readable line.

#include "hrc/problem_builder.hpp"

#include "hrc/error.hpp"
#include "hrc/text.hpp"

#include <string>

namespace hrc {

HRC_INLINE void make_problem(const Layout& layout, const LayoutState& state, AllocationProblem& problem) {
    const auto n = static_cast<TaskIndex>(layout.tasks.size());
    auto in_range = [n](TaskIndex t) { return t >= 0 && t < n; };
    // Every layout task first, in layout order; a done one is marked by a
    // layout_index of -1 and dropped at the end: the problem's own storage is
    // the set of done tasks, so a re-plan allocates nothing.
    problem.tasks.clear();
    problem.speed = layout.speed;
    for (TaskIndex t = 0; t < n; ++t) {
        const Task& task = layout.tasks[static_cast<std::size_t>(t)];
        problem.tasks.push_back({task.pos, is_joint(task), t});
    }
    int left = static_cast<int>(n);
    for (TaskIndex t : state.done) {
        if (!in_range(t))
            throw ProblemError("done task index " + std::to_string(t) + " is not a task of layout " +
                               json_quoted(layout.name) + " (0.." + std::to_string(n - 1) + ")");
        TaskIndex& mark = problem.tasks[static_cast<std::size_t>(t)].layout_index;
        if (mark >= 0) mark = -1, --left;  // duplicates are harmless
    }
    if (left == 0)
        throw ProblemError("done", "done: all " + std::to_string(n) + " tasks of layout " + json_quoted(layout.name) +
                                       " are done, nothing to allocate");
    for (Agent a : agents) {
        const auto i = static_cast<std::size_t>(index(a));
        const auto who = [a] { return std::string(to_string(a)); };  // messages only: no string per plan
        AgentStart& start = problem.agent(a);
        start = AgentStart{state.position[i].value_or(a == Agent::human ? layout.human : layout.robot), std::nullopt,
                           false};
        if (!start.pos.allFinite()) throw ProblemError(who() + " position is not finite");
        if (!state.first[i]) {
            if (state.waiting[i]) throw ProblemError(who() + " waiting", who() + " waiting: there is no first task to wait on");
            continue;
        }
        const TaskIndex f = *state.first[i];
        if (!in_range(f))
            throw ProblemError(who() + " first task index " + std::to_string(f) + " is not a task of layout " +
                               json_quoted(layout.name));
        if (problem.tasks[static_cast<std::size_t>(f)].layout_index < 0)
            throw ProblemError(who() + " first", who() + " first: task " +
                                                     json_quoted(layout.tasks[static_cast<std::size_t>(f)].id) +
                                                     " is done");
        start.first = f;
        start.waiting = state.waiting[i];
    }
    std::erase_if(problem.tasks, [](const AllocationTask& t) { return t.layout_index < 0; });
}

HRC_INLINE AllocationProblem make_problem(const Layout& layout, const LayoutState& state) {
    AllocationProblem problem;
    make_problem(layout, state, problem);
    return problem;
}

HRC_INLINE TaskIndex require_task(const Layout& layout, std::string_view id, std::string_view what) {
    const TaskIndex t = find_task(layout, id);
    if (t >= 0) return t;
    constexpr std::size_t shown = 12;  // keep the message short for big layouts
    std::string known;
    for (std::size_t i = 0; i < layout.tasks.size() && i < shown; ++i)
        known += (i == 0 ? "" : ", ") + json_quoted(layout.tasks[i].id);
    if (layout.tasks.size() > shown) known += ", ...";
    throw InputError(std::string(what) + ": unknown task id " + json_quoted(id) + " (layout " +
                     json_quoted(layout.name) + " has " + known + ")");
}

}  // namespace hrc
