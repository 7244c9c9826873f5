#pragma once
// The choices CSV (docs/fitting.md): one row per decision of the human, what
// `hrc experiment --choices` and `hrc simulate --choices` write and `hrc fit`
// reads. The same format is what a study with real participants would record:
// where the human stood, which tasks were left, where the robot was visibly
// going, and which task the human chose.

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace hrc {

/// One decision of the human: the trial it belongs to, the situation and the choice.
struct ChoiceRecord {
    int participant = 0;
    std::string condition;  ///< between-subjects condition (oracle|bayesian in the paper design); may be empty
    std::string robot;      ///< fixed|reactive|oracle|bayesian, or a user's label
    std::string layout;     ///< the layout file's stem (docs/model.md §7.8)
    std::uint64_t seed = 0;  ///< the trial's seed (the trials CSV's `seed`)
    int decision = 0;        ///< 0-based index of the decision within its trial
    double t = 0;            ///< time of the decision [s]
    Eigen::Vector2d human = Eigen::Vector2d::Zero();  ///< the human's position [units]
    std::vector<std::string> remaining;  ///< ids of the tasks not yet done, in layout order
    std::string robot_target;            ///< the robot's current target task; empty: none
    bool robot_target_visible = false;   ///< the robot has been moving toward it since before `t`
    std::string chosen;                  ///< the task the human chose; one of `remaining`
    long line = 0;  ///< the line the record starts on when read from a file (0: not read); not written
};

/// The header line's fields, in order.
inline constexpr const char* choices_columns[] = {
    "participant", "condition", "robot",   "layout",       "seed",                 "decision", "t",
    "human_x",     "human_y",   "remaining", "robot_target", "robot_target_visible", "chosen"};

/// Writes the header line (with '\n').
void write_choices_header(std::ostream& out);

/// Writes one row (with '\n'): strings quoted as RFC 4180 needs, numbers as
/// format_number (shortest round trip), `remaining` joined by ';'. Throws
/// InputError for an id that contains ';' or is empty, no remaining task, or
/// a non-finite t or position.
void write_choice_row(std::ostream& out, const ChoiceRecord& record);

/// Reads a choices CSV (RFC 4180: quoted fields, "" escapes, LF or CRLF line
/// ends, an optional UTF-8 BOM; blank lines are skipped). The header must be
/// exactly the columns above. Every field is validated; an error throws
/// InputError "SOURCE:LINE: column N (NAME): ..." naming the line and the
/// column (1-based field number and header name). Records keep their line in `line`.
std::vector<ChoiceRecord> read_choices(std::istream& in, const std::string& source_name);

}  // namespace hrc
