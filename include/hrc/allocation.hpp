#pragma once
// Team task allocation (docs/model.md §5): the state to plan from, the plan, the
// re-simulation that checks a plan, and the interface every allocator has.
//
// The public API speaks layout task indices (TaskIndex): a problem's tasks
// name the layout task they stand for, forced first tasks and plans are
// layout tasks. Positions in AllocationProblem::tasks are a distinct type,
// ProblemIndex, which only allocators and their internals use, so that the
// two cannot be mixed up unnoticed.

#include "hrc/error.hpp"
#include "hrc/config.hpp"
#include "hrc/layout.hpp"

#include <array>
#include <compare>
#include <cstddef>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace hrc {

enum class Agent : int { human = 0, robot = 1 };
inline constexpr std::array<Agent, 2> agents = {Agent::human, Agent::robot};
inline constexpr int index(Agent a) { return static_cast<int>(a); }
inline constexpr Agent other(Agent a) { return a == Agent::human ? Agent::robot : Agent::human; }
inline constexpr std::string_view to_string(Agent a) { return a == Agent::human ? "human" : "robot"; }

/// Two plans whose makespans differ by at most this are tied on makespan and
/// compared on the total completion time (docs/model.md §5.4) [s]. Far below
/// any real difference of travel times (tasks are at least 1e-6 units apart),
/// far above the rounding of summing a few hundred of them.
inline constexpr double makespan_tie = 1e-9;
/// Two totals within this are tied, and the canonical key decides
/// (docs/model.md §5); the same reasoning as makespan_tie [s].
inline constexpr double total_tie = 1e-9;

/// Position of a task in AllocationProblem::tasks (problem order). Not a
/// TaskIndex: it must be made explicitly, ProblemIndex{i}, and gives its
/// number only through `value`, so that passing one where the other is meant
/// does not compile.
struct ProblemIndex {
    int value = 0;
    constexpr ProblemIndex() = default;
    constexpr explicit ProblemIndex(int v) : value(v) {}
    constexpr std::size_t slot() const { return static_cast<std::size_t>(value); }
    friend constexpr auto operator<=>(ProblemIndex, ProblemIndex) = default;
};

/// A task still to do, as the allocator sees it.
struct AllocationTask {
    Vec2 pos = Vec2::Zero();  // [units]
    bool joint = false;
    /// The layout task it stands for. A problem's tasks are in layout order:
    /// their layout indices are >= 0 and strictly increasing.
    TaskIndex layout_index = -1;
};

/// One agent's state at planning time.
struct AgentStart {
    Vec2 pos = Vec2::Zero();  // [units]
    /// The layout task forced to be this agent's first (one of the problem's
    /// tasks), or none: the human's inferred or announced goal, the task an
    /// agent waits on, the human's task for a robot resolving a deadlock.
    std::optional<TaskIndex> first;
    /// The agent already waits on its `first` task (a joint task): it arrives
    /// there at time 0 whatever `pos` says.
    bool waiting = false;
};

/// The state to plan from: agent positions, the remaining tasks and the
/// optional forced first tasks. Times in a plan are measured from this state.
struct AllocationProblem {
    std::vector<AllocationTask> tasks;   // in layout order
    std::array<AgentStart, 2> agents{};  // indexed by index(Agent)
    double speed = 1.0;                  // [units/s]

    AgentStart& agent(Agent a) { return agents[static_cast<std::size_t>(index(a))]; }
    const AgentStart& agent(Agent a) const { return agents[static_cast<std::size_t>(index(a))]; }
    const AllocationTask& task(ProblemIndex i) const { return tasks[i.slot()]; }
    int size() const { return static_cast<int>(tasks.size()); }
};

/// The problem of planning a whole layout from its start.
AllocationProblem make_problem(const Layout& layout);

/// Throws ProblemError when the problem is malformed: bad speed, non-finite
/// positions, layout indices not increasing, a forced first task that is not
/// one of the problem's tasks, `waiting` on a single task.
void validate_problem(const AllocationProblem& problem);

/// The position of layout task `t` among the problem's tasks, or none.
std::optional<ProblemIndex> find_problem_task(const AllocationProblem& problem, TaskIndex t);

enum class SolveStatus {
    optimal,     ///< proven optimal (lexicographic makespan, total)
    time_limit,  ///< the best valid plan found before the time limit ran out
    infeasible,  ///< no plan satisfies the forced first tasks
    /// The search allocator's heuristic plan, not proven optimal: the problem
    /// is too large for the exact search (docs/allocation.md), which was not tried.
    heuristic,
};
std::string_view to_string(SolveStatus status);
SolveStatus parse_solve_status(std::string_view text);  // throws ParameterError

/// When one task of a plan completes.
struct TaskCompletion {
    TaskIndex task = -1;  // layout task
    double time = 0;      // [s]
};

/// Every task's completion time for a pair of sequences, and the objectives.
struct Schedule {
    std::vector<TaskCompletion> completion;  // one per problem task, in problem (layout) order
    double makespan = 0;                     // [s]
    double total = 0;                        // sum of all completion times [s]
};

struct Plan {
    std::array<std::vector<TaskIndex>, 2> sequence{};  // per agent (index(Agent)), layout tasks
    std::vector<TaskCompletion> completion;            // one per problem task, in problem (layout) order
    double makespan = 0;                               // [s]
    double total = 0;                                  // [s]
    SolveStatus status = SolveStatus::infeasible;
    double solve_seconds = 0;  // wall time of the solve [s]

    const std::vector<TaskIndex>& of(Agent a) const { return sequence[static_cast<std::size_t>(index(a))]; }
};

/// Re-simulates two sequences of layout tasks (docs/model.md §5.3 timing, §5.2
/// validity): an agent completes a single task on arrival; a joint task
/// completes at the later of the two arrivals and both leave then. Returns
/// nothing when the sequences are not a valid plan: a task that is not the
/// problem's, a single task not in exactly one sequence, a joint task not in
/// both, joint tasks in different orders, or a forced first task not first.
std::optional<Schedule> schedule_plan(const AllocationProblem& problem, const std::vector<TaskIndex>& human,
                                      const std::vector<TaskIndex>& robot);

/// True when (makespan, total) of a is lexicographically better than b's.
inline bool lex_better(double makespan_a, double total_a, double makespan_b, double total_b) {
    if (makespan_a < makespan_b - makespan_tie) return true;
    if (makespan_a > makespan_b + makespan_tie) return false;
    return total_a < total_b - total_tie;
}

struct AllocatorOptions {
    double time_limit = 10.0;  // per solve [s]; the best valid plan is kept when it runs out
};

/// The longest allocator time limit accepted [s]: larger values would overflow
/// the allocators' clocks, and no solve takes a day.
inline constexpr double max_allocator_time_limit = 86400.0;

/// Throws ParameterError (parameter "allocator time limit") unless the time
/// limit is in (0, max_allocator_time_limit].
void validate(const AllocatorOptions& options);

/// What every allocator is: a problem in, a plan out. Instances keep work
/// buffers, so one instance must not be used by two threads at once; create
/// one per thread.
class Allocator {
public:
    virtual ~Allocator() = default;
    virtual Plan solve(const AllocationProblem& problem) = 0;
    virtual std::string_view name() const = 0;
};

/// The exact combinatorial allocator (docs/allocation.md).
std::unique_ptr<Allocator> make_search_allocator(AllocatorOptions options = {});

/// Which allocator a trial or an experiment uses: the exact search (the core)
/// or the MILP (hrc::glpk, make_milp_allocator; the core cannot make it).
enum class AllocatorKind { search, milp };
std::string_view to_string(AllocatorKind kind);
AllocatorKind parse_allocator_kind(std::string_view text);  // throws ParameterError

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/allocation_inl.hpp"
#include "hrc/impl/search_allocator_inl.hpp"
#endif
