// Trial benchmarks (docs/model.md §2, §3, §6): trial/<robot>/<allocator>, one whole
// trial on the shipped 6-task example layout with the default Boltzmann human,
// a new seed per iteration so the figure is a typical trial.
// docs/performance.md has the command and the figures.

#include "hrc/layout.hpp"
#include "hrc/simulation.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include <benchmark/benchmark.h>

#include <memory>
#include <string>

namespace {

const hrc::Layout& bench_layout() {
    static const hrc::Layout layout = hrc::load_layout(std::string(HRC_SOURCE_DIR) + "/data/layouts/examples/scatter6.json");
    return layout;
}

void trial(benchmark::State& state, hrc::RobotKind kind, bool milp) {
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
    std::uint64_t seed = 1;
    double replans = 0;
    for (auto _ : state) {
        const hrc::TrialResult r = hrc::run_trial(layout, *robot, hrc::HumanModel{}, seed++, *allocator);
        replans += r.replans;
        benchmark::DoNotOptimize(r.completion_time);
    }
    state.counters["replans"] = benchmark::Counter(replans, benchmark::Counter::kAvgIterations);
}

void register_all() {
    for (hrc::RobotKind kind : hrc::all_robot_kinds) {
        const std::string name = "trial/" + std::string(hrc::to_string(kind));
        benchmark::RegisterBenchmark((name + "/search").c_str(), [kind](benchmark::State& s) { trial(s, kind, false); })
            ->Unit(benchmark::kMicrosecond);
#if HRC_HAS_GLPK
        benchmark::RegisterBenchmark((name + "/milp").c_str(), [kind](benchmark::State& s) { trial(s, kind, true); })
            ->Unit(benchmark::kMillisecond)
            ->Iterations(20);
#endif
    }
}

const int registered = (register_all(), 0);

}  // namespace
