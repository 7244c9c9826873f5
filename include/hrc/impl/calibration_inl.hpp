#pragma once
// Calibration by the paper's estimator (docs/model.md §8.4).

#include "hrc/calibration.hpp"

#include "hrc/text.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace hrc {

HRC_INLINE std::vector<TrialSpec> pilot_trials(const PilotDesign& pilot, const std::vector<NamedLayout>& layouts) {
    ExperimentSettings settings = pilot.settings;
    settings.design = Design::all;  // every participant meets every robot; keep the pilot's
    std::vector<TrialSpec> trials = make_trials(settings, layouts);
    if (pilot.robot) std::erase_if(trials, [&](const TrialSpec& t) { return t.robot != *pilot.robot; });
    return trials;
}

HRC_INLINE ChoiceData simulated_choices(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts,
                                        const std::vector<TrialSpec>& trials, int jobs,
                                        const AllocatorFactory& make_allocator) {
    if (!settings.trial.record_decisions)
        throw ParameterError("simulated_choices: the settings do not record decisions (trial.record_decisions)");
    std::vector<ChoiceRecord> records;  // rows come in trial order
    RunCallbacks callbacks;
    callbacks.on_row = [&](std::size_t, const TrialRow& row) {
        const Layout& layout = layouts[static_cast<std::size_t>(row.spec.layout)].layout;
        for (ChoiceRecord& c : choice_records(layout, row.spec, row.layout_name, row.result.decisions))
            records.push_back(std::move(c));
    };
    run_trials(settings, layouts, trials, jobs, make_allocator, callbacks);
    std::vector<Layout> named;  // the records name each layout by its file stem
    named.reserve(layouts.size());
    for (const NamedLayout& l : layouts) {
        named.push_back(l.layout);
        named.back().name = l.name;
    }
    return prepare_choices(records, named, "simulated choices");
}

HRC_INLINE FitResult pilot_estimate(const PilotDesign& pilot, const std::vector<NamedLayout>& layouts, double median,
                                    int jobs, const AllocatorFactory& make_allocator) {
    PilotDesign run = pilot;
    run.settings.human.beta_choice = median;
    run.settings.trial.record_decisions = true;
    const ChoiceData data = simulated_choices(run.settings, layouts, pilot_trials(run, layouts), jobs, make_allocator);
    return fit_choice_model(data, ChoiceModel::blind);
}

HRC_INLINE CalibrationResult calibrate_beta_choice(const PilotDesign& pilot, const std::vector<NamedLayout>& layouts,
                                                   const CalibrationOptions& options,
                                                   const AllocatorFactory& make_allocator,
                                                   const std::function<void(const CalibrationPoint&)>& on_point) {
    if (!(std::isfinite(options.target) && options.target > 0))
        throw ParameterError("target", "target " + number(options.target) + " must be a finite beta > 0");
    if (!(std::isfinite(options.lower) && std::isfinite(options.upper) && options.lower > 0 &&
          options.lower < options.upper))
        throw ParameterError("bracket", "bracket [" + number(options.lower) + ", " + number(options.upper) +
                                            "] must be finite medians with 0 < lower < upper");
    if (!(options.tolerance > 0 && options.tolerance < 1))
        throw ParameterError("tolerance", "tolerance " + number(options.tolerance) + " must be in (0, 1)");
    if (options.jobs < 1) throw ParameterError("jobs", "jobs " + std::to_string(options.jobs) + " must be >= 1");
    validate(pilot.settings);

    CalibrationResult result;
    result.trials = static_cast<int>(pilot_trials(pilot, layouts).size());
    auto run = [&](double median) {
        FitResult fit = pilot_estimate(pilot, layouts, median, options.jobs, make_allocator);
        if (std::isnan(fit.beta.value))
            throw Error("calibration: the pilot's choices at median " + number(median) +
                        " identify no beta (no decision with two or more tasks left)");
        result.evaluations.push_back({median, fit.beta.value});
        if (on_point) on_point(result.evaluations.back());
        return fit;
    };
    // docs/model.md §8.4: the estimate grows with the median; bisect log(median).
    double lower = options.lower, upper = options.upper;
    const double at_lower = run(lower).beta.value, at_upper = run(upper).beta.value;
    if (!(at_lower < options.target && at_upper >= options.target))
        throw Error("calibration: the pilot's estimate is " + number(at_lower) + " at median " + number(lower) +
                    " and " + number(at_upper) + " at median " + number(upper) + ": the target " +
                    number(options.target) + " is not between them (widen the bracket)");
    while (upper / lower - 1 > options.tolerance) {
        const double middle = std::sqrt(lower * upper);
        (run(middle).beta.value < options.target ? lower : upper) = middle;
    }
    result.median = std::sqrt(lower * upper);
    result.fit = run(result.median);
    // The estimator's sampling error, carried to the median through the local slope.
    constexpr double step = 1.05;
    const double above = run(result.median * step).beta.value, below = run(result.median / step).beta.value;
    result.slope = (above - below) / (result.median * step - result.median / step);
    const double se = result.fit.beta_se_clustered ? *result.fit.beta_se_clustered
                      : result.fit.beta.se         ? *result.fit.beta.se
                                                   : std::numeric_limits<double>::quiet_NaN();
    result.median_se = se / result.slope;
    return result;
}

}  // namespace hrc
