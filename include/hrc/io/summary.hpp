#pragma once
// The summary of an experiment run that hrc experiment prints at its end: per
// robot, trials, completion time, single tasks, competition and error rates.
// Part of hrc::io.

#include "hrc/experiment.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hrc {

/// What the summary needs of one trial: a TrialRow's fields (summary_row),
/// or a trial CSV row's, read once (summary_rows).
struct SummaryRow {
    std::string robot;                 // the CSV's robot column
    bool ok = true;                    // status ok; the rest counts only then
    double completion_time = 0;        // [s]
    long robot_uncontested = 0;        // the robot's uncontested single tasks (docs/model.md §7.1)
    long contested = 0;                // single tasks the other agent was heading for
    long single_tasks = 0;             // single tasks in the layout
    std::optional<double> error_rate;         // bayesian robot only
    std::optional<double> error_rate_belief;  // ... when the CSV has the column (an older one does not)
};

/// The summary's fields of a finished trial, as its CSV row has them.
SummaryRow summary_row(const TrialRow& row);

/// The summary's fields of CSV `rows` under `header`, columns found by name
/// (a reordered or extended header still reads the right ones). A row whose
/// field count differs from the header's is left out; a count that is not a
/// number is 0, one beyond +-1e9 is clamped (sums of them cannot overflow), a
/// time or error rate that is not a number is 0. Throws InputError for a
/// column the header lacks.
std::vector<SummaryRow> summary_rows(const std::string& header, const std::vector<std::string>& rows);

/// Per robot: trials, mean completion time with a 95% CI, the robot's
/// uncontested single tasks per trial (the paper's count, docs/model.md §7.1),
/// competition rate (contested / single tasks), the two error rates.
std::string summary_table(const std::vector<SummaryRow>& rows);
/// summary_table of the summary_rows of `rows` under `header`.
std::string summary_table(const std::string& header, const std::vector<std::string>& rows);

}  // namespace hrc
