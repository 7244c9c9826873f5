#pragma once
// The search allocator's heuristic (docs/allocation.md "Large problems"):
// internal to the search allocator, used when the exact search is too big or runs out of time.

// Internal: include hrc/allocation.hpp before it. Used header-only, the
// public header's implementation includes this one, so it cannot be the
// first hrc header a translation unit includes.
#include "hrc/allocation.hpp"
#include "hrc/detail/plans.hpp"

#include <array>
#include <chrono>
#include <vector>

namespace hrc::detail {

/// A valid plan for a feasible problem (forced first tasks satisfiable): greedy
/// insertion of every task at its best place, then first-improvement local
/// search until nothing helps or `deadline` passes. Not proven optimal.
Sequences heuristic_sequences(const AllocationProblem& problem, std::chrono::steady_clock::time_point deadline);

}  // namespace hrc::detail

#ifndef HRC_COMPILED
#include "hrc/impl/search_heuristic_inl.hpp"
#endif
