#pragma once
// Allocation problems from a layout and a state (docs/model.md §5.1). Ids in
// messages are JSON-quoted: they are arbitrary strings (a command-line id need
// not even be UTF-8), and a message stays one readable line.

#include "hrc/problem_builder.hpp"

#include "hrc/error.hpp"
#include "hrc/text.hpp"

#include <string>

namespace hrc {

HRC_INLINE AllocationProblem make_problem(const Layout& layout, const LayoutState& state) {
    const auto n = static_cast<TaskIndex>(layout.tasks.size());
    auto in_range = [n](TaskIndex t) { return t >= 0 && t < n; };
    std::vector<bool> done(static_cast<std::size_t>(n), false);
    for (TaskIndex t : state.done) {
        if (!in_range(t))
            throw ProblemError("done task index " + std::to_string(t) + " is not a task of layout " +
                               json_quoted(layout.name) + " (0.." + std::to_string(n - 1) + ")");
        done[static_cast<std::size_t>(t)] = true;
    }
    AllocationProblem problem;
    problem.speed = layout.speed;
    for (TaskIndex t = 0; t < n; ++t) {
        if (done[static_cast<std::size_t>(t)]) continue;
        const Task& task = layout.tasks[static_cast<std::size_t>(t)];
        problem.tasks.push_back({task.pos, is_joint(task), t});
    }
    if (problem.tasks.empty())
        throw ProblemError("done", "done: all " + std::to_string(n) + " tasks of layout " + json_quoted(layout.name) +
                                       " are done, nothing to allocate");
    for (Agent a : agents) {
        const auto i = static_cast<std::size_t>(index(a));
        const std::string who(to_string(a));
        AgentStart& start = problem.agent(a);
        start.pos = state.position[i].value_or(a == Agent::human ? layout.human : layout.robot);
        if (!start.pos.allFinite()) throw ProblemError(who + " position is not finite");
        if (!state.first[i]) continue;
        const TaskIndex f = *state.first[i];
        if (!in_range(f))
            throw ProblemError(who + " first task index " + std::to_string(f) + " is not a task of layout " +
                               json_quoted(layout.name));
        if (done[static_cast<std::size_t>(f)])
            throw ProblemError(who + " first", who + " first: task " +
                                                   json_quoted(layout.tasks[static_cast<std::size_t>(f)].id) + " is done");
        start.first = f;
    }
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
