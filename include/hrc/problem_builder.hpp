#pragma once
// Building an allocation problem from a layout part-way through (docs/model.md §5.1):
// some tasks already done, agents somewhere else than their start, forced
// first tasks. The CLI's `hrc allocate`, the Replanner at every plan, and any
// caller that plans from a described state use it.

#include "hrc/error.hpp"
#include "hrc/allocation.hpp"
#include "hrc/config.hpp"
#include "hrc/layout.hpp"

#include <array>
#include <optional>
#include <string_view>
#include <vector>

namespace hrc {

/// A layout's state to plan from, in layout terms.
struct LayoutState {
    std::vector<TaskIndex> done;                      // completed tasks; duplicates are harmless
    std::array<std::optional<TaskIndex>, 2> first{};  // forced first task per agent (index(Agent))
    std::array<std::optional<Vec2>, 2> position{};    // per agent [units]; none = the layout's start
    /// Per agent: it already waits on its forced first task, a joint task
    /// (AgentStart::waiting); needs that first task.
    std::array<bool, 2> waiting{};
};

/// The problem of planning the tasks of `layout` that `state` has not done.
/// Problem tasks keep layout order and name their layout task
/// (AllocationTask::layout_index). Throws ProblemError when an index is out of range, a forced
/// first task is done, an agent waits without one, a position is not finite, or every task is done.
AllocationProblem make_problem(const Layout& layout, const LayoutState& state);
/// The same problem written into `problem`, whose storage is reused: the
/// Replanner plans thousands of times a trial. After a throw `problem` holds
/// no particular problem.
void make_problem(const Layout& layout, const LayoutState& state, AllocationProblem& problem);

/// Index of the task with this id; throws InputError naming `what` (say an
/// option or a key), the id and the layout's ids when there is none.
TaskIndex require_task(const Layout& layout, std::string_view id, std::string_view what);

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/problem_builder_inl.hpp"
#endif
