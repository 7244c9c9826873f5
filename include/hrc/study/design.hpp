#pragma once
// The design of the paper's experiment for real participants (docs/model.md §8,
// docs/study.md): the between-subjects condition, the robots' colours, the
// order of robots and layouts (a Latin square, no layout twice in a block),
// the survey's items and the performance bonus. Pure functions of their
// arguments, so that a participant's schedule can be rebuilt from the
// database at any time.

#include "hrc/simulation.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hrc::study {

/// The robot a participant's trial is with: fixed, reactive or the
/// participant's predictive robot (oracle or bayesian by condition).
enum class Role { fixed = 0, reactive = 1, predictive = 2 };
inline constexpr int roles = 3;
/// Each role's name in the database and the export (index: the Role).
inline constexpr std::array<const char*, roles> role_names = {"fixed", "reactive", "predictive"};

enum class Condition { oracle, bayesian };
std::string_view to_string(Condition condition);
Condition parse_condition(std::string_view text);  // throws ParameterError
RobotKind robot_of(Role role, Condition condition);

/// Participants alternate between the conditions in enrollment order
/// (number 0, 2, 4, ... oracle), so the two stay balanced within one.
Condition condition_for(int number);

inline constexpr std::array<const char*, 3> colour_names = {"red", "blue", "yellow"};
/// The colour (index into colour_names) of each role: the six permutations
/// in turn, each used for one oracle and one bayesian participant
/// (number / 2 mod 6), so colours are counterbalanced within each condition.
std::array<int, roles> colours_for(int number);

/// One trial of the schedule.
struct ScheduledTrial {
    int block = 0;  // 0-based
    Role role = Role::fixed;
    int layout = 0;  // index into the stimulus list
};

/// The main trials: `layouts` (a multiple of 3, at least 9; the paper's 15)
/// in layouts/3 blocks of nine: in each block three trials with each robot,
/// the robots' order a row of a 3x3 Latin square (rows cycle from block to
/// block, starting at row number % 3), the layouts split into groups of three
/// and robot r in block b given group (b + r) mod groups, so no layout
/// repeats within a block and every layout meets every robot once. Which
/// layouts form the groups, the order within a group and the robots' labels
/// for the square's symbols are shuffled from `seed`.
std::vector<ScheduledTrial> make_schedule(int layouts, int number, std::uint64_t seed);

/// Trials per block and practice trials (the paper's four with a gray robot).
inline constexpr int trials_per_block = 9;
inline constexpr int practice_trials = 4;

/// The keys study's "Ready…" before each trial's timer starts [s] (of wall
/// time at speed 1; a pilot's ?speed=N shows it for 1/N of that): the
/// trial's clock, the page's and the server's, starts after it, so it is
/// counted in no trial time (docs/study.md "The keys study").
inline constexpr double keys_ready_seconds = 1.0;

/// The post-experiment survey (the paper's Table "Subjective Measures").
struct LikertItem {
    const char* scale;
    int item;  // 1-based within the scale
    bool reversed;
    const char* text;  // "[color]" stands for the robot's colour
};
inline constexpr std::array<LikertItem, 11> likert_items = {{
    {"fluency", 1, false, "The human-robot team with the [color] robot worked fluently together."},
    {"fluency", 2, false, "The [color] robot contributed to the fluency of the team interaction."},
    {"contribution", 1, true, "I had to carry the weight to make the human-robot team with the [color] robot better."},
    {"contribution", 2, false, "The [color] robot contributed equally to the team performance."},
    {"contribution", 3, false,
     "The performance of the [color] robot was an important contribution to the success of the team."},
    {"trust", 1, false, "I trusted the [color] robot to do the right thing at the right time."},
    {"trust", 2, false, "The [color] robot is trustworthy."},
    {"capability", 1, false, "I am confident in the ability of the [color] robot to help me."},
    {"capability", 2, false, "The [color] robot is intelligent."},
    {"perceptiveness", 1, false, "The [color] robot perceived accurately what my goals were."},
    {"perceptiveness", 2, true, "The [color] robot did not understand what I was trying to accomplish."},
}};

/// The paper's bonus for one trial [cents]: 3 for the shortest possible time,
/// 2 within the fastest 5% of the achievable times, 1 within the fastest 10%,
/// else 0. `achievable`: the completion times of the decision tree's leaves
/// for that robot on that layout (each leaf once); the fastest p of them are
/// the ceil(p n) smallest, so a time counts when it is at most the largest of
/// those (plus `tie` [s], for rounding).
int bonus_cents(std::vector<double> achievable, double time, double tie = 1e-6);

/// The human's avatar: the Bezier motion `hrc experiment` gives its humans by
/// default (docs/model.md §2.3); beta_choice only fills the CSV's column.
HumanModel avatar_model();

/// A random identifier: `bytes` bytes from the OS's random source, as hex.
std::string random_hex(int bytes);
/// A random seed in [0, 2^53 - 1].
std::uint64_t random_seed();

}  // namespace hrc::study
