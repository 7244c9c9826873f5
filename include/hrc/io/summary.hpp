#pragma once
// The summary of an experiment run that hrc experiment prints at its end: per
// robot, trials, completion time, single tasks, competition and error rate.
// Part of hrc::io.

#include <string>
#include <vector>

namespace hrc {

/// Per robot: trials, mean completion time with a 95% CI, the robot's
/// uncontested single tasks per trial (the paper's count, docs/model.md §7.1),
/// competition rate (contested / single tasks), error rate. `rows` are CSV
/// rows under `header`; columns are found by name.
std::string summary_table(const std::string& header, const std::vector<std::string>& rows);

}  // namespace hrc
