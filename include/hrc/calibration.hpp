#pragma once
// The simulated population calibrated by the paper's own estimator
// (docs/model.md §8.4): the population median beta_choice for which a pooled
// fit of the blind Boltzmann model to simulated pilot choices returns a
// target, the paper's 1.05 by default. The paper's 1.05 is such an estimate
// (a maximum-likelihood fit to its pilot participants' choices), not a
// population median: this turns one into the other for a stated pilot.

#include "hrc/config.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/fit.hpp"

#include <functional>
#include <limits>
#include <optional>
#include <vector>

namespace hrc {

/// The pilot whose choices the estimator sees.
struct PilotDesign {
    /// The robot each pilot participant worked with on every layout; none:
    /// all four robots (every participant, every layout), pooled.
    std::optional<RobotKind> robot;
    /// Participants, seed, spread, the human model (its beta_choice is what
    /// the calibration varies), inference and trial options. The design is
    /// not used: `robot` says who the participants met.
    ExperimentSettings settings;
};

struct CalibrationOptions {
    double target = 1.05;  ///< the estimate to reach [1/units]
    double lower = 0.1;    ///< the bracket of medians searched [1/units]
    double upper = 20;
    double tolerance = 1e-4;  ///< stop when the bracket is this narrow, relative (upper / lower - 1)
    int jobs = 1;             ///< threads for each pilot run
};

/// One pilot run: the median it was run with and what the estimator returned.
struct CalibrationPoint {
    double median = 0;    ///< [1/units]
    double estimate = 0;  ///< the pooled blind fit's beta [1/units]
};

struct CalibrationResult {
    double median = std::numeric_limits<double>::quiet_NaN();  ///< the calibrated population median [1/units]
    FitResult fit;       ///< the pooled blind fit of the pilot run with that median
    /// d estimate / d median around the median: the secant over median / 1.05 .. median * 1.05.
    double slope = std::numeric_limits<double>::quiet_NaN();
    /// The estimator's sampling error carried to the median: the fit's
    /// participant-clustered SE (the model-based one when there is none) / slope.
    double median_se = std::numeric_limits<double>::quiet_NaN();
    int trials = 0;                            ///< of each pilot run
    std::vector<CalibrationPoint> evaluations;  ///< every pilot run, in the order made
};

/// The human's decisions in `trials` of an experiment (its settings with
/// record_decisions set), as `hrc experiment --choices` writes them and
/// `hrc fit` reads them (every decision with two or more tasks left).
ChoiceData simulated_choices(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts,
                             const std::vector<TrialSpec>& trials, int jobs, const AllocatorFactory& make_allocator);

/// The trials of a pilot: every participant on every layout with `pilot.robot`
/// (or with each of the four robots), in make_trials' order and with its seeds.
std::vector<TrialSpec> pilot_trials(const PilotDesign& pilot, const std::vector<NamedLayout>& layouts);

/// The paper's estimator on one pilot run with population median `median`: the
/// pilot's choices (every decision with two or more tasks left), fitted pooled
/// with the blind model (fit_choice_model).
FitResult pilot_estimate(const PilotDesign& pilot, const std::vector<NamedLayout>& layouts, double median, int jobs,
                         const AllocatorFactory& make_allocator);

/// The median for which pilot_estimate returns `options.target`: bisection in
/// log(median) within [lower, upper] until the bracket is `tolerance` narrow.
/// Every run uses the same seeds (common random numbers: a participant's
/// uniforms and standard normals do not depend on the median), so the result
/// is a deterministic function of the settings. `on_point` (may be empty) is
/// told of each run. Throws ParameterError for options out of range and
/// Error when the bracket's estimates do not straddle the target.
CalibrationResult calibrate_beta_choice(const PilotDesign& pilot, const std::vector<NamedLayout>& layouts,
                                        const CalibrationOptions& options, const AllocatorFactory& make_allocator,
                                        const std::function<void(const CalibrationPoint&)>& on_point = {});

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/calibration_inl.hpp"
#endif
