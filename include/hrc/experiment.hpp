#pragma once
// Batch experiments (docs/model.md §8): designs, per-trial seeds, shards, a parallel
// runner whose output is byte-identical at any thread count and sharding, and
// the CSV format with resume and merge.

#include "hrc/error.hpp"
#include "hrc/config.hpp"

#include "hrc/choice_record.hpp"
#include "hrc/layout.hpp"
#include "hrc/simulation.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hrc {

enum class Design {
    paper,  ///< half the participants oracle, half bayesian; each with fixed, reactive and its predictive robot
    all,    ///< every participant with all four robots
};
std::string_view to_string(Design design);
Design parse_design(std::string_view text);  // throws ParameterError

/// Makes one allocator per worker thread. The core library cannot make the
/// milp allocator (that is hrc::glpk), so the caller supplies the factory.
using AllocatorFactory = std::function<std::unique_ptr<Allocator>()>;

/// How simulated participants differ (docs/model.md §8.4): each participant
/// draws its own parameters once, log-normal around the human model's values,
/// and keeps them for all its trials. 0 makes every participant alike.
struct ParticipantSpread {
    double beta_choice = 0.3;  // SD of ln(beta_choice) across participants
    double bezier_b = 0.0;     // SD of ln(b), the path deviation, across participants
    /// The sees-robot human: the fraction of participants who avoid the
    /// robot's visible target (with the human model's avoid_penalty); the
    /// others race it (penalty 0: they choose as the blind human does).
    /// 1: everyone avoids, as without it.
    double avoiders = 1.0;
};

/// docs/model.md §8.4: the median beta_choice of a simulated population, the
/// one for which the paper's estimator (a pooled blind fit of pilot choices,
/// which gave the paper its 1.05) returns 1.05 on hrc's default population
/// (the human who sees the robot, spread 0.3) in a pilot of 196 participants
/// with all four robots on the paper stimuli: `hrc calibrate` gives 1.347
/// (SE 0.032; 1.27 to 1.44 with one robot), rounded to 1.35.
inline constexpr double calibrated_beta_choice_median = 1.35;

/// The human model of a simulated population: the default HumanModel (whose
/// beta_choice, 1.05, is the paper's estimate, the model of one person) with
/// the calibrated median.
inline HumanModel population_human() {
    HumanModel human;
    human.beta_choice = calibrated_beta_choice_median;
    return human;
}

struct ExperimentSettings {
    Design design = Design::paper;
    int participants = 196;
    std::uint64_t seed = 1;  // at most max_seed (make_trials throws ParameterError)
    AllocatorKind allocator = AllocatorKind::search;
    AllocatorOptions allocator_options;  // per solve time limit
    HumanModel human = population_human();  // beta_choice and motion.b are the participants' medians
    ParticipantSpread spread;
    /// A participant's stream for a layout does not depend on the robot, so the
    /// same person in the same situation chooses alike with every robot.
    bool common_random_numbers = false;
    InferenceParams inference;
    TrialOptions trial;  // dt, time limit (trace ignored)
};

/// Throws ParameterError naming the first setting out of range: participants,
/// seed, spreads, then the human model (layout-free: a scripted order names one
/// layout's tasks), the inference, the trial and the allocator options.
void validate(const ExperimentSettings& settings);

/// One simulated participant's own human parameters.
struct ParticipantParams {
    double beta_choice = 1.05;  // [1/units]
    double bezier_b = 0.35;     // path deviation
    /// [units] the sees-robot human's penalty on the robot's visible target:
    /// the human model's (an avoider) or 0 (a racer, ParticipantSpread::avoiders).
    double avoid_penalty = std::numeric_limits<double>::infinity();
};
/// Drawn from the participant's own stream (seed, participant), independent of
/// layouts, robots and the other participants.
ParticipantParams participant_params(const ExperimentSettings& settings, int participant);
/// The settings' human model with this participant's parameters.
HumanModel participant_human(const HumanModel& model, const ParticipantParams& params);

struct TrialSpec {
    int participant = 0;
    std::string_view condition;  // "oracle" or "bayesian" (paper design), "all"
    RobotKind robot = RobotKind::fixed;
    int layout = 0;  // index into the layout list
    std::uint64_t seed = 0;
    ParticipantParams human;  // the participant's parameters
};

/// The trials of a design in their fixed order (docs/model.md §8.3): participant, then layout, then
/// robot (fixed, reactive, predictive / all four).
std::vector<TrialSpec> make_trials(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts);

/// Seed of one trial's stream (docs/model.md §3.7): SplitMix64 over (seed, participant,
/// FNV-1a of the layout's file stem, robot) (derive_seed), its top 53 bits: always at
/// most max_seed, so the CSV's seed column survives R, pandas and jq. With no robot
/// (common random numbers) the same for every robot.
std::uint64_t trial_seed(std::uint64_t seed, int participant, std::string_view layout,
                         std::optional<RobotKind> robot);

struct Shard {
    int index = 1;  // K in K/N, 1-based
    int count = 1;  // N
};
Shard parse_shard(std::string_view text);  // "K/N", throws ParameterError
/// The contiguous block [begin, end) of `total` trials that shard K/N runs.
std::pair<std::size_t, std::size_t> shard_range(std::size_t total, Shard shard);

struct TrialRow {
    TrialSpec spec;
    std::string layout_name;
    TrialResult result;
    /// The robot policy's name(), the CSV's `robot` column: the spec's robot
    /// kind unless a PolicyFactory ran a policy of the caller's own.
    std::string robot;
};

/// The human's decisions in a trial as choices-CSV records (docs/model.md §7.8),
/// what `hrc fit` reads.
std::vector<ChoiceRecord> choice_records(const Layout& layout, const TrialSpec& spec, std::string_view layout_name,
                                         const std::vector<HumanDecision>& decisions);

struct RunCallbacks {
    /// A finished trial, in trial order (index into the list given to run_trials).
    std::function<void(std::size_t, const TrialRow&)> on_row;
    /// Progress: done, total.
    std::function<void(std::size_t, std::size_t)> on_progress;
    /// Checked before each trial starts: true stops the run (finished trials are still reported).
    const std::atomic<bool>* stop = nullptr;
};

/// The robot's policy for one trial. The default runs the spec's robot
/// (make_robot); a caller's own factory can run its own policies in any slot
/// of a design, e.g. in place of RobotKind::bayesian; where it returns null,
/// the slot runs the spec's robot.
using PolicyFactory = std::function<std::unique_ptr<ReplanPolicy>(const TrialSpec&, const Layout&)>;

/// Runs the given trials on `jobs` threads, each with its own allocator from `make_allocator`.
/// Rows are reported in order; after a stop, rows finished out of order are
/// reported too (in index order), so no finished trial is lost.
/// Returns the number of trials reported. `make_policy` is called on the
/// worker threads, so it must be safe to call concurrently.
std::size_t run_trials(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts,
                       const std::vector<TrialSpec>& trials, int jobs, const AllocatorFactory& make_allocator,
                       const RunCallbacks& callbacks, const PolicyFactory& make_policy = {});

/// The number of CPUs this process may use (sched_getaffinity), at least 1.
int available_cpus();

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/experiment_inl.hpp"
#endif
