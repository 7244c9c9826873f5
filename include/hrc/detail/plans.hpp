#pragma once
// What every allocator shares, in problem terms (ProblemIndex): the forced
// first tasks, the check that they conflict, the timing rule of
// docs/model.md §5.3, the validity check of §5.2 and the one builder of a Plan
// from two sequences. Internal to the allocators (search, MILP); the public
// API is in layout terms (hrc/allocation.hpp).

// Internal: include hrc/allocation.hpp before it. Used header-only, the
// public header's implementation includes this one, so it cannot be the
// first hrc header a translation unit includes.
#include "hrc/allocation.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

namespace hrc::detail {

inline constexpr double inf = std::numeric_limits<double>::infinity();

/// Each agent's sequence of problem tasks (index(Agent)).
using Sequences = std::array<std::vector<ProblemIndex>, 2>;
/// Each agent's forced first task, if any, as a problem task.
using Firsts = std::array<std::optional<ProblemIndex>, 2>;

/// The forced first tasks of a valid problem in problem terms.
Firsts forced_firsts(const AllocationProblem& problem);

/// True when no plan satisfies the forced first tasks: two different joint
/// tasks (the joint orders would differ), or one single task for both agents.
bool firsts_conflict(const AllocationProblem& problem, const Firsts& first);

/// Both agents' clocks and places while a plan is walked in order: the
/// timing rule of docs/model.md §5.3 in one place. An agent that waits on its
/// forced joint task starts there. Inline: the heuristic times partial plans
/// with it millions of times.
class Timeline {
public:
    Timeline(const AllocationProblem& problem, const Firsts& first) : problem_(&problem) {
        for (int a = 0; a < 2; ++a) {
            const AgentStart& s = problem.agents[static_cast<std::size_t>(a)];
            pos_[a] = s.waiting ? problem.task(*first[static_cast<std::size_t>(a)]).pos : s.pos;
        }
    }
    /// Agent a's clock [s].
    double time(int a) const { return time_[a]; }
    /// How long agent a takes from where it is to task t [s].
    double travel(int a, ProblemIndex t) const { return (problem_->task(t).pos - pos_[a]).norm() / problem_->speed; }
    /// Agent a goes to task t; returns its arrival [s] (a single task's completion).
    double arrive(int a, ProblemIndex t) {
        time_[a] += travel(a, t);
        pos_[a] = problem_->task(t).pos;
        return time_[a];
    }
    /// Both agents are on the same joint task: it completes at the later
    /// arrival and both leave then; returns that time [s].
    double meet() {
        const double done = std::max(time_[0], time_[1]);
        time_[0] = time_[1] = done;
        return done;
    }

private:
    const AllocationProblem* problem_;
    Vec2 pos_[2];
    double time_[2] = {0, 0};
};

/// Validity (docs/model.md §5.2) and timing (§5.3) of two sequences of a valid
/// problem; nothing when they are not a valid plan.
std::optional<Schedule> schedule(const AllocationProblem& problem, const Firsts& first, const Sequences& seq);

/// The Plan of two sequences, timed by `schedule`, status infeasible (the
/// caller sets it); nothing when they are not a valid plan.
std::optional<Plan> make_plan(const AllocationProblem& problem, const Firsts& first, const Sequences& seq);

/// make_plan for sequences that must be valid (an allocator built them):
/// throws LogicError naming `who` when they are not.
Plan valid_plan(const AllocationProblem& problem, const Firsts& first, const Sequences& seq, std::string_view who);

/// Layout-task sequences in problem terms; nothing when a task is not the problem's.
std::optional<Sequences> problem_sequences(const AllocationProblem& problem, const std::vector<TaskIndex>& human,
                                           const std::vector<TaskIndex>& robot);

}  // namespace hrc::detail

#ifndef HRC_COMPILED
#include "hrc/impl/plans_inl.hpp"
#endif
