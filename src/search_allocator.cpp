// The search allocator (docs/model.md §5; docs/allocation.md): the exact
// search of search_exact.cpp when the problem is small enough for its tables,
// the heuristic of search_heuristic.cpp otherwise and as a guard against the
// time limit.

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"

#include "search_exact.hpp"
#include "search_heuristic.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hrc {
namespace {

using Clock = std::chrono::steady_clock;

// Beyond these the exact search is not tried (status heuristic): its tables
// would not fit in memory comfortably, or it would take minutes. Fixed sizes
// rather than the time limit decide, so that the status does not depend on
// the machine.
constexpr double max_exact_bytes = 512e6;
constexpr double max_exact_steps = 4e9;
constexpr int max_exact_singles = 24;  // masks are 32-bit and tables 2^S long
constexpr int max_exact_joints = 16;
// From this many steps on (tens of milliseconds) the heuristic runs first, so
// that the time limit still finds a good plan; it gets this share of the limit.
constexpr double heuristic_first_steps = 3e7;
constexpr double heuristic_share = 0.1;

class SearchAllocator final : public Allocator {
public:
    explicit SearchAllocator(AllocatorOptions options) : options_(options) {}
    std::string_view name() const override { return "search"; }
    Plan solve(const AllocationProblem& problem) override;

private:
    AllocatorOptions options_;
    detail::ExactSearch exact_;
};

Plan SearchAllocator::solve(const AllocationProblem& problem) {
    const auto started = Clock::now();
    validate_problem(problem);
    const auto limit = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.time_limit));
    const auto deadline = started + limit;
    const int n = static_cast<int>(problem.tasks.size());
    const int fh = problem.agents[0].first, fr = problem.agents[1].first;

    Plan plan;
    auto finish = [&](SolveStatus status) {
        plan.status = status;
        plan.solve_seconds = std::chrono::duration<double>(Clock::now() - started).count();
        return plan;
    };
    auto set_sequences = [&](std::array<std::vector<int>, 2> seq) {
        const auto schedule = schedule_plan(problem, seq[0], seq[1]);
        if (!schedule) throw SolverError("search allocator: internal error, built an invalid plan");
        plan.sequence = std::move(seq);
        plan.completion = schedule->completion;
        plan.makespan = schedule->makespan;
        plan.total = schedule->total;
    };

    // Forced first tasks that no plan can satisfy: two different joint tasks
    // (the joint order would differ), or one single task for both agents.
    if (fh >= 0 && fr >= 0) {
        const bool both_joint = problem.tasks[fh].joint && problem.tasks[fr].joint;
        if ((both_joint && fh != fr) || (fh == fr && !problem.tasks[fh].joint)) return finish(SolveStatus::infeasible);
    }
    if (n == 0) return finish(SolveStatus::optimal);

    const detail::ExactSearchSize size = detail::exact_search_size(problem);
    const bool too_big = size.singles > max_exact_singles || size.joints > max_exact_joints ||
                         size.bytes > max_exact_bytes || size.steps > max_exact_steps;
    bool have_heuristic = false;
    if (too_big || size.steps > heuristic_first_steps) {
        const auto share = std::chrono::duration_cast<Clock::duration>(limit * heuristic_share);
        set_sequences(detail::heuristic_sequences(problem, too_big ? deadline : started + share));
        have_heuristic = true;
    }
    if (too_big) return finish(SolveStatus::heuristic);
    try {
        const Plan heuristic = plan;
        detail::ExactSearch::Result exact = exact_.solve(problem, deadline);
        set_sequences(std::move(exact.sequence));
        // The re-simulated plan must have the cost the search found.
        if (std::abs(plan.makespan - exact.makespan) > 1e-6 || std::abs(plan.total - exact.total) > 1e-6)
            throw SolverError("search allocator: internal error, the plan does not have the cost the search found");
        if (have_heuristic && lex_better(heuristic.makespan, heuristic.total, plan.makespan, plan.total))
            throw SolverError("search allocator: internal error, the heuristic beat the exact search");
    } catch (const detail::SearchTimeUp&) {
        if (!have_heuristic) set_sequences(detail::heuristic_sequences(problem, Clock::now()));  // greedy only
        return finish(SolveStatus::time_limit);
    }
    return finish(SolveStatus::optimal);
}

}  // namespace

std::unique_ptr<Allocator> make_search_allocator(AllocatorOptions options) {
    if (!(options.time_limit > 0)) throw ParameterError("search allocator: time_limit must be > 0 seconds");
    return std::make_unique<SearchAllocator>(options);
}

}  // namespace hrc
