#pragma once
// The MILP allocator on GLPK: the paper's formulation of docs/model.md §5
// (docs/allocation.md). Needs the hrc::glpk target (HRC_HAS_GLPK).

#include "hrc/error.hpp"
#include "hrc/allocation.hpp"

#include <memory>

namespace hrc {

/// Where the MILP allocator gets the valid plan that bounds its model (time
/// windows, big-M values) and that it returns when GLPK runs out of time.
enum class MilpIncumbent {
    search,  ///< make_search_allocator with a share of the time limit (exact when small)
    greedy,  ///< earliest-completion greedy: independent of the search allocator
};

/// Knobs of the MILP allocator beyond AllocatorOptions; the defaults suit the simulator.
struct MilpOptions {
    MilpIncumbent incumbent = MilpIncumbent::search;
    /// Share of AllocatorOptions::time_limit the search incumbent may use.
    double incumbent_share = 0.1;
};

/// The MILP allocator (name "milp"). Each solve builds its own GLPK problem
/// objects in the calling thread, so instances in different threads run in
/// parallel; one instance must not be used by two threads at once. GLPK's
/// per-thread environment is freed when the thread exits, and after a GLPK
/// internal error (which throws SolverError), so the calling thread must not
/// hold GLPK objects of its own across a solve. Of the plans tied with the
/// proven optimum it returns the canonical one (docs/model.md §5), found by
/// the exact search, which replaces GLPK's plan only when the two tie. Status
/// time_limit: the best valid plan found (the incumbent at least) when a solve
/// or the canonical step ran out of time or GLPK returned nothing usable.
std::unique_ptr<Allocator> make_milp_allocator(AllocatorOptions options = {}, MilpOptions milp = {});

namespace detail {
/// Makes GLPK report an internal error in this thread, which must come out as
/// a thrown SolverError rather than an abort (tests the error hook).
void provoke_glpk_error();
}  // namespace detail

}  // namespace hrc
