#pragma once
// A plan as `hrc allocate` prints it (docs/allocation.md): one JSON object in
// the layout's task ids. Part of hrc::io (compiled; nlohmann_json is private
// to it).

#include "hrc/allocation.hpp"
#include "hrc/layout.hpp"

#include <string>
#include <string_view>

namespace hrc {

/// {"makespan", "total", "human": [ids], "robot": [ids], "completion": {id:
/// time}, "solver", "status", "solve_ms"} on one line; an infeasible plan has
/// null objectives and empty sequences. `plan` indexes `layout`'s tasks;
/// solve_ms is rounded to the microsecond.
std::string plan_json(const Layout& layout, const Plan& plan, std::string_view solver);

}  // namespace hrc
