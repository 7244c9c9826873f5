#pragma once
// CSV files of trajectories and belief traces (docs/inference.md): what
// `hrc trajectory` writes and `hrc infer` reads and writes.

#include "hrc/error.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/text.hpp"  // format_number: the cells' numbers

#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>

namespace hrc {

/// Parses a trajectory CSV (RFC 4180, read by hrc/io/csv.hpp: quoted fields,
/// CRLF, a UTF-8 BOM): a header naming the columns, which must include t, x
/// and y (in any order; other columns are ignored; spaces around names and
/// numbers are ignored), then one row per observed position with as many
/// fields as the header. Blank lines are skipped; t must be non-decreasing.
/// Throws InputError naming `source` and the line for a missing column, a
/// wrong field count, a field that is not a number or not finite, decreasing
/// t, malformed quoting, or no data row.
Trajectory parse_trajectory_csv(std::string_view text, std::string_view source = "trajectory");
Trajectory parse_trajectory_csv(std::istream& in, std::string_view source = "trajectory");

/// Reads a trajectory CSV file (see parse_trajectory_csv).
Trajectory read_trajectory_csv(const std::filesystem::path& path);

/// `t,x,y` then one row per point, numbers as format_number (hrc/text.hpp) writes them.
void write_trajectory_csv(std::ostream& out, const Trajectory& trajectory);

/// `step,t,x,y,<task id per task in layout order>,map`, one row per step of
/// the trace: the posterior per task and the MAP task's id. The trace must
/// have one goal per layout task and one step per trajectory point
/// (ParameterError otherwise). Ids that need it are quoted as in RFC 4180.
void write_belief_csv(std::ostream& out, const Layout& layout, const Trajectory& trajectory,
                      const BeliefTrace& trace);

}  // namespace hrc
