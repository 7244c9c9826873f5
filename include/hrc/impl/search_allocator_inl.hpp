#pragma once
// The search allocator (docs/model.md §5; docs/allocation.md): the exact
// search of search_exact_inl.hpp when the problem is small enough for its
// tables, the heuristic of search_heuristic_inl.hpp otherwise and as a guard
// against the time limit.

#include "hrc/allocation.hpp"
#include "hrc/detail/plans.hpp"
#include "hrc/detail/search_exact.hpp"
#include "hrc/detail/search_heuristic.hpp"
#include "hrc/error.hpp"

#include <chrono>
#include <cmath>

namespace hrc::detail {

// Beyond these the exact search is not tried (status heuristic): its tables
// would not fit in memory comfortably, or it would take minutes. Fixed sizes
// rather than the time limit decide, so that the status does not depend on
// the machine.
inline constexpr double max_exact_bytes = 512e6;
inline constexpr double max_exact_steps = 4e9;
inline constexpr int max_exact_singles = 24;  // masks are 32-bit and tables 2^S long
inline constexpr int max_exact_joints = 16;
// From this many steps on (tens of milliseconds) the heuristic runs first, so
// that the time limit still finds a good plan; it gets this share of the limit.
inline constexpr double heuristic_first_steps = 3e7;
inline constexpr double heuristic_share = 0.1;
// The exact search's own cost of its plan and the re-simulation's may differ
// by rounding only: sums of the same travel times in another order, far
// below this for any layout [s].
inline constexpr double exact_cost_rounding = 1e-6;

class SearchAllocator final : public Allocator {
public:
    explicit SearchAllocator(AllocatorOptions options) : options_(options) {}
    std::string_view name() const override { return "search"; }
    Plan solve(const AllocationProblem& problem) override;

private:
    AllocatorOptions options_;
    ExactSearch exact_;
};

HRC_INLINE Plan SearchAllocator::solve(const AllocationProblem& problem) {
    using Clock = std::chrono::steady_clock;
    constexpr std::string_view who = "search allocator";
    const auto started = Clock::now();
    validate_problem(problem);
    const auto limit = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.time_limit));
    const auto deadline = started + limit;
    const Firsts first = forced_firsts(problem);

    Plan plan;
    // Every return goes through it, so it gives the plan away rather than copy it.
    auto finish = [&](SolveStatus status) {
        plan.status = status;
        plan.solve_seconds = std::chrono::duration<double>(Clock::now() - started).count();
        return std::move(plan);
    };

    if (firsts_conflict(problem, first)) return finish(SolveStatus::infeasible);
    if (problem.tasks.empty()) return finish(SolveStatus::optimal);

    const ExactSearchSize size = exact_search_size(problem, first);
    const bool too_big = size.singles > max_exact_singles || size.joints > max_exact_joints ||
                         size.bytes > max_exact_bytes || size.steps > max_exact_steps;
    bool have_heuristic = false;
    if (too_big || size.steps > heuristic_first_steps) {
        const auto share = std::chrono::duration_cast<Clock::duration>(limit * heuristic_share);
        plan = valid_plan(problem, first, heuristic_sequences(problem, too_big ? deadline : started + share), who);
        have_heuristic = true;
    }
    if (too_big) return finish(SolveStatus::heuristic);
    try {
        const double heuristic_makespan = plan.makespan, heuristic_total = plan.total;
        const ExactSearch::Result& exact = exact_.solve(problem, first, deadline);
        plan = valid_plan(problem, first, exact.sequence, who);
        // The re-simulated plan must have the cost the search found.
        if (std::abs(plan.makespan - exact.makespan) > exact_cost_rounding ||
            std::abs(plan.total - exact.total) > exact_cost_rounding)
            throw LogicError("search allocator: internal error, the plan does not have the cost the search found");
        if (have_heuristic && lex_better(heuristic_makespan, heuristic_total, plan.makespan, plan.total))
            throw LogicError("search allocator: internal error, the heuristic beat the exact search");
    } catch (const SearchTimeUp&) {
        if (!have_heuristic) plan = valid_plan(problem, first, heuristic_sequences(problem, Clock::now()), who);
        return finish(SolveStatus::time_limit);
    }
    return finish(SolveStatus::optimal);
}

}  // namespace hrc::detail

namespace hrc {

HRC_INLINE std::unique_ptr<Allocator> make_search_allocator(AllocatorOptions options) {
    if (!(options.time_limit > 0)) throw ParameterError("search allocator: time_limit must be > 0 seconds");
    return std::make_unique<detail::SearchAllocator>(options);
}

}  // namespace hrc
