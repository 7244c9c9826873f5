#pragma once
// Team task allocation (docs/model.md §5): the state to plan from, the plan, the
// re-simulation that checks a plan, and the interface every allocator has.

#include "hrc/layout.hpp"

#include <array>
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
/// compared on the total completion time (docs/model.md §5.4) [s].
inline constexpr double makespan_tie = 1e-9;

/// A task still to do, as the allocator sees it.
struct AllocationTask {
    Vec2 pos = Vec2::Zero();  // [units]
    bool joint = false;
    TaskIndex layout_index = -1;  // where it came from; not used by the solvers
};

/// One agent's state at planning time.
struct AgentStart {
    Vec2 pos = Vec2::Zero();  // [units]
    /// Index into AllocationProblem::tasks of the task forced to be this
    /// agent's first, or -1: the human's inferred or announced goal, the task
    /// an agent waits on, the human's task for a robot resolving a deadlock.
    int first = -1;
    /// The agent already waits on its `first` task (a joint task): it arrives
    /// there at time 0 whatever `pos` says.
    bool waiting = false;
};

/// The state to plan from: agent positions, the remaining tasks and the
/// optional forced first tasks. Times in a plan are measured from this state.
struct AllocationProblem {
    std::vector<AllocationTask> tasks;
    std::array<AgentStart, 2> agents{};  // indexed by index(Agent)
    double speed = 1.0;                  // [units/s]

    AgentStart& agent(Agent a) { return agents[static_cast<std::size_t>(index(a))]; }
    const AgentStart& agent(Agent a) const { return agents[static_cast<std::size_t>(index(a))]; }
};

/// The problem of planning a whole layout from its start.
AllocationProblem make_problem(const Layout& layout);

/// Throws ProblemError when the problem is malformed: bad speed, non-finite
/// positions, a forced task index out of range, `waiting` on a single task.
void validate_problem(const AllocationProblem& problem);

enum class SolveStatus {
    optimal,     ///< proven optimal (lexicographic makespan, total)
    time_limit,  ///< the best valid plan found before the time limit
    infeasible,  ///< no plan satisfies the forced first tasks
};
std::string_view to_string(SolveStatus status);

/// Every task's completion time for a pair of sequences, and the objectives.
struct Schedule {
    std::vector<double> completion;  // per problem task [s]
    double makespan = 0;             // [s]
    double total = 0;                // sum of all completion times [s]
};

struct Plan {
    std::array<std::vector<int>, 2> sequence{};  // per agent, indices into problem.tasks
    std::vector<double> completion;              // per problem task [s]
    double makespan = 0;                         // [s]
    double total = 0;                            // [s]
    SolveStatus status = SolveStatus::infeasible;
    double solve_seconds = 0;  // wall time of the solve [s]

    const std::vector<int>& of(Agent a) const { return sequence[static_cast<std::size_t>(index(a))]; }
};

/// Re-simulates two sequences (docs/model.md §5.3 timing, §5.2 validity): an agent completes a single
/// task on arrival; a joint task completes at the later of the two arrivals and
/// both leave then. Returns nothing when the sequences are not a valid plan:
/// a single task not in exactly one sequence, a joint task not in both, joint
/// tasks in different orders, or a forced first task not first.
std::optional<Schedule> schedule_plan(const AllocationProblem& problem, const std::vector<int>& human,
                                      const std::vector<int>& robot);

/// True when (makespan, total) of a is lexicographically better than b's.
inline bool lex_better(double makespan_a, double total_a, double makespan_b, double total_b) {
    if (makespan_a < makespan_b - makespan_tie) return true;
    if (makespan_a > makespan_b + makespan_tie) return false;
    return total_a < total_b - 1e-9;
}

struct AllocatorOptions {
    double time_limit = 10.0;  // per solve [s]; the best valid plan is kept when it runs out
};

/// What every allocator is: a problem in, a plan out. Instances keep work
/// buffers, so one instance must not be used by two threads at once; create
/// one per thread.
class Allocator {
public:
    virtual ~Allocator() = default;
    virtual Plan solve(const AllocationProblem& problem) = 0;
    virtual std::string_view name() const = 0;
};

/// The exact combinatorial allocator (src/search_allocator.cpp, docs/allocation.md).
std::unique_ptr<Allocator> make_search_allocator(AllocatorOptions options = {});

}  // namespace hrc
