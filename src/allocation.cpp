// Allocation problem construction, validation and plan re-simulation (docs/model.md §5).

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hrc {

AllocationProblem make_problem(const Layout& layout) {
    AllocationProblem problem;
    problem.speed = layout.speed;
    problem.agent(Agent::human).pos = layout.human;
    problem.agent(Agent::robot).pos = layout.robot;
    problem.tasks.reserve(layout.tasks.size());
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        problem.tasks.push_back({layout.tasks[i].pos, is_joint(layout.tasks[i]), static_cast<TaskIndex>(i)});
    return problem;
}

void validate_problem(const AllocationProblem& problem) {
    if (!(std::isfinite(problem.speed) && problem.speed > 0))
        throw ProblemError("allocation problem: speed " + std::to_string(problem.speed) + " must be finite and > 0");
    const int n = static_cast<int>(problem.tasks.size());
    for (int i = 0; i < n; ++i)
        if (!problem.tasks[i].pos.allFinite())
            throw ProblemError("allocation problem: tasks[" + std::to_string(i) + "] has a non-finite position");
    for (Agent a : agents) {
        const AgentStart& s = problem.agent(a);
        const std::string who = "allocation problem: " + std::string(to_string(a));
        if (!s.pos.allFinite()) throw ProblemError(who + " position is not finite");
        if (s.first < -1 || s.first >= n)
            throw ProblemError(who + " first task " + std::to_string(s.first) + " is not a task index (0.." +
                               std::to_string(n - 1) + ")");
        if (s.waiting && (s.first < 0 || !problem.tasks[s.first].joint))
            throw ProblemError(who + " waits, but its first task is not a joint task");
    }
}

std::string_view to_string(SolveStatus status) {
    switch (status) {
        case SolveStatus::optimal: return "optimal";
        case SolveStatus::time_limit: return "time_limit";
        case SolveStatus::infeasible: return "infeasible";
        case SolveStatus::heuristic: return "heuristic";
    }
    return "unknown";
}

std::optional<Schedule> schedule_plan(const AllocationProblem& problem, const std::vector<int>& human,
                                      const std::vector<int>& robot) {
    const int n = static_cast<int>(problem.tasks.size());
    const std::array<const std::vector<int>*, 2> seq = {&human, &robot};

    // Membership: singles exactly once overall, joints exactly once per agent.
    std::vector<std::array<int, 2>> count(static_cast<std::size_t>(n), {0, 0});
    for (int a = 0; a < 2; ++a)
        for (int t : *seq[a]) {
            if (t < 0 || t >= n) return std::nullopt;
            ++count[t][a];
        }
    for (int t = 0; t < n; ++t) {
        const auto [h, r] = count[t];
        if (problem.tasks[t].joint ? (h != 1 || r != 1) : (h + r != 1)) return std::nullopt;
    }
    for (int a = 0; a < 2; ++a) {
        const int first = problem.agents[a].first;
        if (first >= 0 && (seq[a]->empty() || seq[a]->front() != first)) return std::nullopt;
    }

    // Walk both sequences, synchronising on joint tasks in order.
    Schedule out;
    out.completion.assign(static_cast<std::size_t>(n), 0.0);
    std::array<std::size_t, 2> next = {0, 0};
    std::array<double, 2> time = {0, 0};
    std::array<Vec2, 2> pos = {problem.agents[0].pos, problem.agents[1].pos};
    for (int a = 0; a < 2; ++a)
        if (problem.agents[a].waiting) pos[a] = problem.tasks[problem.agents[a].first].pos;
    auto travel = [&](int a, int t) {
        time[a] += (problem.tasks[t].pos - pos[a]).norm() / problem.speed;
        pos[a] = problem.tasks[t].pos;
    };
    for (;;) {
        // Each agent does its singles up to its next joint task (or the end).
        std::array<int, 2> joint = {-1, -1};
        for (int a = 0; a < 2; ++a) {
            const auto& s = *seq[a];
            for (; next[a] < s.size(); ++next[a]) {
                const int t = s[next[a]];
                travel(a, t);
                if (problem.tasks[t].joint) {
                    joint[a] = t;
                    ++next[a];
                    break;
                }
                out.completion[t] = time[a];
            }
        }
        if (joint[0] != joint[1]) return std::nullopt;  // different joint orders: deadlock
        if (joint[0] < 0) break;
        const double done = std::max(time[0], time[1]);
        time = {done, done};
        out.completion[joint[0]] = done;
    }
    for (double c : out.completion) {
        out.makespan = std::max(out.makespan, c);
        out.total += c;
    }
    return out;
}

}  // namespace hrc
