#pragma once
// One decision of the human (docs/fitting.md, docs/model.md §7.8): what the
// choices CSV (hrc/io/choices.hpp, hrc::io) holds per row, what the experiment
// runner records and what the choice-model fit reads.

#include "hrc/error.hpp"
#include <Eigen/Core>

#include <cstdint>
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

/// The fields of a record as the choices CSV's header names them, in order.
inline constexpr const char* choices_columns[] = {
    "participant", "condition", "robot",   "layout",       "seed",                 "decision", "t",
    "human_x",     "human_y",   "remaining", "robot_target", "robot_target_visible", "chosen"};
/// The column hrc study export adds after them (the page's response time of
/// each decision [ms], empty when not recorded); read_choices accepts it.
inline constexpr const char* choices_response_column = "response_ms";

}  // namespace hrc
