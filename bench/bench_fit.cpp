// Choice-model fit benchmarks (docs/fitting.md): fit/<model>/10000, the
// maximum-likelihood fit of 10,000 decisions, and choices/read/10000, reading
// and resolving their CSV (what `hrc fit` does before fitting).
//
// The decisions are a sees-robot human's (beta 1.05, lambda 2) among 2-8
// remaining tasks uniform in [0,10]^2, the robot's target visible in 70% of
// them, from a fixed seed. docs/performance.md has the figures.
//
// fit/sees-robot/experiment-blind-beta2 fits the log where the sees-robot
// fit used to stall (docs/fitting.md "Convergence"): the choices of `hrc
// experiment --human boltzmann --beta-choice 2 --beta-choice-spread 0 --seed
// 1` (196 participants of the paper design, 31,878 informative decisions),
// simulated once before timing.
//
// calibrate/pilot-run/all/196 and calibrate/all/196: hrc calibrate's pilot run
// and the whole calibration (docs/model.md §8.4), defined below.
//
// fit/random-effects/<model>/196 is the population fit (fit_random_effects)
// of `hrc experiment --human boltzmann --beta-choice 1.3
// --beta-choice-spread 0.3 --seed 1`: 196 participants x 45 trials, about
// 32,000 informative decisions; fit/random-effects/mixture/196 the mixture's
// of `hrc experiment --avoiders 0.5 --seed 1`.

#include "hrc/calibration.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/experiment.hpp"
#include "hrc/fit.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/random.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int n_decisions = 10000;

struct Log {
    std::vector<hrc::Layout> layouts;
    std::vector<hrc::ChoiceRecord> records;
};

const Log& log_of_decisions() {
    static const Log log = [] {
        Log l;
        std::mt19937_64 rng(20161);
        const auto u = [&] { return hrc::uniform01(rng); };
        for (int i = 0; i < n_decisions; ++i) {
            hrc::Layout layout;
            layout.name = std::to_string(i % 100);  // (a plain number: GCC 12 warns falsely on "L" + string)
            const int n = 2 + static_cast<int>(u() * 7);
            if (i < 100) {
                for (int k = 0; k < 8; ++k)
                    layout.tasks.push_back({std::to_string(k),
                                            k % 3 == 2 ? hrc::TaskKind::joint : hrc::TaskKind::single,
                                            hrc::Vec2(10 * u(), 10 * u())});
                l.layouts.push_back(layout);
            }
            const hrc::Layout& lay = l.layouts[static_cast<std::size_t>(i % 100)];
            hrc::ChoiceRecord r;
            r.layout = lay.name;
            r.robot = "bench";
            r.decision = i;
            r.human = hrc::Vec2(10 * u(), 10 * u());
            for (int k = 0; k < n; ++k) r.remaining.push_back(lay.tasks[static_cast<std::size_t>(k)].id);
            const int target = static_cast<int>(u() * n);
            r.robot_target = r.remaining[static_cast<std::size_t>(target)];
            r.robot_target_visible = u() < 0.7;
            std::vector<double> w;
            for (int k = 0; k < n; ++k) {
                const auto& task = lay.tasks[static_cast<std::size_t>(k)];
                const bool avoid = r.robot_target_visible && k == target && !hrc::is_joint(task);
                w.push_back(std::exp(-1.05 * ((task.pos - r.human).norm() + (avoid ? 2.0 : 0.0))));
            }
            r.chosen = r.remaining[static_cast<std::size_t>(hrc::categorical(rng, std::span<const double>(w)))];
            l.records.push_back(std::move(r));
        }
        return l;
    }();
    return log;
}

void bm_fit(benchmark::State& state, hrc::ChoiceModel model) {
    const Log& log = log_of_decisions();
    const hrc::ChoiceData data = hrc::prepare_choices(log.records, log.layouts, "bench");
    hrc::FitResult r;
    for (auto _ : state) {
        r = hrc::fit_choice_model(data, model);
        benchmark::DoNotOptimize(r.log_likelihood);
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(data.decisions.size()));
    state.counters["decisions"] = static_cast<double>(data.decisions.size());
    state.counters["iterations"] = r.iterations;
    state.counters["beta"] = r.beta.value;
    if (model == hrc::ChoiceModel::sees_robot) state.counters["lambda"] = r.lambda.value;
}

/// The choices of `hrc experiment --human boltzmann --beta-choice BETA
/// --beta-choice-spread SPREAD --seed SEED` on the shipped stimuli.
hrc::ChoiceData experiment_log(double beta, double spread, std::uint64_t seed) {
    auto layouts = hrc::load_layout_dir(std::string(HRC_SOURCE_DIR) + "/data/layouts/paper");
    hrc::ExperimentSettings settings;
    settings.seed = seed;
    settings.human.kind = hrc::HumanKind::boltzmann;
    settings.human.beta_choice = beta;
    settings.spread.beta_choice = spread;
    settings.trial.record_decisions = true;
    return hrc::simulated_choices(settings, layouts, hrc::make_trials(settings, layouts), hrc::available_cpus(),
                                  [] { return hrc::make_search_allocator(); });
}

// calibrate/pilot-run/all/196: one run of the calibration (docs/model.md §8.4),
// the paper's estimator on a pilot of 196 participants with all four robots on
// the shipped stimuli (11,760 trials simulated, then the pooled blind fit);
// calibrate/all/196: the whole calibration, about 21 such runs.
const std::vector<hrc::NamedLayout>& paper_stimuli() {
    static const auto layouts = hrc::load_layout_dir(std::string(HRC_SOURCE_DIR) + "/data/layouts/paper");
    return layouts;
}
const hrc::AllocatorFactory search_allocator = [] { return hrc::make_search_allocator(); };

void bm_pilot_run(benchmark::State& state) {
    const hrc::PilotDesign pilot;  // all four robots, hrc experiment's default population
    hrc::FitResult r;
    for (auto _ : state) {
        r = hrc::pilot_estimate(pilot, paper_stimuli(), hrc::calibrated_beta_choice_median, hrc::available_cpus(),
                                search_allocator);
        benchmark::DoNotOptimize(r.log_likelihood);
    }
    state.counters["decisions"] = r.decisions;
    state.counters["estimate"] = r.beta.value;
}

void bm_calibrate(benchmark::State& state) {
    const hrc::PilotDesign pilot;
    hrc::CalibrationOptions options;
    options.jobs = hrc::available_cpus();
    hrc::CalibrationResult r;
    for (auto _ : state) {
        r = hrc::calibrate_beta_choice(pilot, paper_stimuli(), options, search_allocator);
        benchmark::DoNotOptimize(r.slope);
    }
    state.counters["runs"] = static_cast<double>(r.evaluations.size());
    state.counters["median"] = r.median;
}

void bm_fit_stalled(benchmark::State& state) {
    static const hrc::ChoiceData data = experiment_log(2.0, 0.0, 1);
    hrc::FitResult r;
    for (auto _ : state) {
        r = hrc::fit_choice_model(data, hrc::ChoiceModel::sees_robot);
        benchmark::DoNotOptimize(r.log_likelihood);
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(data.decisions.size()));
    state.counters["decisions"] = static_cast<double>(data.decisions.size());
    state.counters["iterations"] = r.iterations;
    state.counters["converged"] = r.converged ? 1 : 0;
}

void bm_fit_population(benchmark::State& state, hrc::ChoiceModel model) {
    static const hrc::ChoiceData data = experiment_log(1.3, 0.3, 1);
    hrc::RandomEffectsResult r;
    for (auto _ : state) {
        r = hrc::fit_random_effects(data, model);
        benchmark::DoNotOptimize(r.log_likelihood);
    }
    state.counters["decisions"] = static_cast<double>(data.decisions.size());
    state.counters["participants"] = r.participants;
    state.counters["iterations"] = r.iterations;
    state.counters["median"] = r.beta_median.value;
    state.counters["spread"] = r.beta_spread.value;
}

/// The choices of `hrc experiment --avoiders 0.5 --seed 1` (hrc's default
/// population, half of it racing the robot), fitted by the mixture.
void bm_fit_mixture(benchmark::State& state) {
    static const hrc::ChoiceData data = [] {
        hrc::ExperimentSettings settings;
        settings.spread.avoiders = 0.5;
        settings.trial.record_decisions = true;
        return hrc::simulated_choices(settings, paper_stimuli(), hrc::make_trials(settings, paper_stimuli()),
                                      hrc::available_cpus(), search_allocator);
    }();
    hrc::RandomEffectsResult r;
    for (auto _ : state) {
        r = hrc::fit_random_effects(data, hrc::ChoiceModel::mixture);
        benchmark::DoNotOptimize(r.log_likelihood);
    }
    state.counters["decisions"] = static_cast<double>(data.decisions.size());
    state.counters["iterations"] = r.iterations;
    state.counters["avoiders"] = r.avoiders.value;
}

void bm_read(benchmark::State& state) {
    const Log& log = log_of_decisions();
    std::ostringstream csv;
    hrc::write_choices_header(csv);
    for (const auto& r : log.records) hrc::write_choice_row(csv, r);
    const std::string text = csv.str();
    for (auto _ : state) {
        std::istringstream in(text);
        const auto records = hrc::read_choices(in, "bench.csv");
        const hrc::ChoiceData data = hrc::prepare_choices(records, log.layouts, "bench.csv");
        benchmark::DoNotOptimize(data.decisions.data());
    }
    state.SetItemsProcessed(state.iterations() * n_decisions);
    state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}

const auto fit_registered = [] {
    benchmark::RegisterBenchmark("fit/blind/10000", bm_fit, hrc::ChoiceModel::blind);
    benchmark::RegisterBenchmark("fit/sees-robot/10000", bm_fit, hrc::ChoiceModel::sees_robot);
    benchmark::RegisterBenchmark("fit/sees-robot/experiment-blind-beta2", bm_fit_stalled)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("fit/random-effects/blind/196", bm_fit_population, hrc::ChoiceModel::blind)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("fit/random-effects/mixture/196", bm_fit_mixture)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("fit/random-effects/sees-robot/196", bm_fit_population, hrc::ChoiceModel::sees_robot)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("choices/read/10000", bm_read);
    benchmark::RegisterBenchmark("calibrate/pilot-run/all/196", bm_pilot_run)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("calibrate/all/196", bm_calibrate)->Unit(benchmark::kSecond)->Iterations(1);
    return 0;
}();

}  // namespace
