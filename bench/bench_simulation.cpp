// Trial benchmarks (docs/model.md §2, §3, §6): trial/<robot>/<allocator>, one whole
// trial on the shipped 6-task example layout with the default (sees-robot)
// human, a new seed per iteration so the figure is a typical trial;
// trial/<robot>/search/blind the same with the blind Boltzmann human,
// trial/<robot>/search/steering with the steering human (docs/model.md §3.11);
// and experiment/<human>: the paper design on the shipped stimuli, 10
// participants (450 trials) on one thread, what `hrc experiment` spends per
// trial, for the sees-robot, blind and steering humans.
// docs/performance.md has the command and the figures.

#include "hrc/experiment.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/simulation.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include <benchmark/benchmark.h>

#include <memory>
#include <string>

namespace {

const hrc::Layout& bench_layout() {
    static const hrc::Layout layout =
        hrc::load_layout(std::string(HRC_SOURCE_DIR) + "/data/layouts/examples/scatter6.json");
    return layout;
}

void trial(benchmark::State& state, hrc::RobotKind kind, bool milp, hrc::HumanKind human = hrc::HumanModel{}.kind) {
    const hrc::Layout& layout = bench_layout();
    std::unique_ptr<hrc::Allocator> allocator = hrc::make_search_allocator();
#if HRC_HAS_GLPK
    if (milp) allocator = hrc::make_milp_allocator();
#else
    if (milp) {
        state.SkipWithError("built without GLPK");
        return;
    }
#endif
    const auto robot = hrc::make_robot(kind, layout);
    hrc::HumanModel model;
    model.kind = human;
    std::uint64_t seed = 1;
    double replans = 0;
    for (auto _ : state) {
        const hrc::TrialResult r = hrc::run_trial(layout, *robot, model, seed++, *allocator);
        replans += r.replans;
        benchmark::DoNotOptimize(r.completion_time);
    }
    state.counters["replans"] = benchmark::Counter(replans, benchmark::Counter::kAvgIterations);
}

void experiment(benchmark::State& state, hrc::HumanKind human) {
    static const auto layouts = hrc::load_layout_dir(std::string(HRC_SOURCE_DIR) + "/data/layouts/paper");
    hrc::ExperimentSettings settings;
    settings.participants = 10;
    settings.human.kind = human;
    const auto trials = hrc::make_trials(settings, layouts);
    for (auto _ : state) {
        double sum = 0;
        hrc::RunCallbacks callbacks;
        callbacks.on_row = [&](std::size_t, const hrc::TrialRow& row) { sum += row.result.completion_time; };
        hrc::run_trials(
            settings, layouts, trials, 1, [] { return hrc::make_search_allocator(); }, callbacks);
        benchmark::DoNotOptimize(sum);
    }
    state.counters["trials"] = static_cast<double>(trials.size());
}

void register_all() {
    for (hrc::HumanKind human : {hrc::HumanKind::sees_robot, hrc::HumanKind::boltzmann, hrc::HumanKind::steering})
        benchmark::RegisterBenchmark(("experiment/" + std::string(hrc::to_string(human))).c_str(),
                                     [human](benchmark::State& s) { experiment(s, human); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();  // the trials run on a worker thread
    for (hrc::RobotKind kind : hrc::all_robot_kinds) {
        const std::string name = "trial/" + std::string(hrc::to_string(kind));
        benchmark::RegisterBenchmark((name + "/search").c_str(), [kind](benchmark::State& s) {
            trial(s, kind, false);
        })->Unit(benchmark::kMicrosecond);
        benchmark::RegisterBenchmark((name + "/search/blind").c_str(), [kind](benchmark::State& s) {
            trial(s, kind, false, hrc::HumanKind::boltzmann);
        })->Unit(benchmark::kMicrosecond);
        benchmark::RegisterBenchmark((name + "/search/steering").c_str(), [kind](benchmark::State& s) {
            trial(s, kind, false, hrc::HumanKind::steering);
        })->Unit(benchmark::kMicrosecond);
#if HRC_HAS_GLPK
        benchmark::RegisterBenchmark((name + "/milp").c_str(), [kind](benchmark::State& s) { trial(s, kind, true); })
            ->Unit(benchmark::kMillisecond)
            ->Iterations(20);
#endif
    }
}

const int simulation_registered = (register_all(), 0);

}  // namespace
