// Stimulus selection benchmarks (docs/model.md §9): stimuli/tree/<robot>, the whole
// decision tree of the human's choices on one generated 6-task layout (every
// leaf's completion time and probability, the expected time and its rank),
// for the reactive and the bayesian robot; and stimuli/generate, one layout.
// docs/performance.md ("Stimulus selection") has the figures.

#include "hrc/stimuli.hpp"

#include <benchmark/benchmark.h>

#include <stdexcept>

namespace {

/// The first 6-task layout of seed 2016 (the shipped stimuli's candidates).
hrc::Layout six_task_layout() {
    hrc::GenerationSettings s;
    s.seed = 2016;
    for (int k = 1; k <= 100; ++k) {
        hrc::Layout l = hrc::generate_layout(s, k);
        if (l.tasks.size() == 6) return l;
    }
    throw std::runtime_error("no 6-task layout");
}

void bm_tree(benchmark::State& state, hrc::RobotKind robot) {
    const hrc::Layout layout = six_task_layout();
    auto allocator = hrc::make_search_allocator();
    std::size_t leaves = 0;
    for (auto _ : state) {
        const hrc::DecisionTreeStats t = hrc::evaluate_decision_tree(layout, robot, *allocator);
        leaves = t.leaf_count;
        benchmark::DoNotOptimize(t.expected_time);
    }
    state.counters["leaves"] = static_cast<double>(leaves);
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(leaves));
    state.SetLabel(layout.name);
}

void bm_generate(benchmark::State& state) {
    hrc::GenerationSettings s;
    s.seed = 2016;
    int k = 1;
    for (auto _ : state) {
        benchmark::DoNotOptimize(hrc::generate_layout(s, k));
        k = k % 1000 + 1;
    }
}

}  // namespace

BENCHMARK_CAPTURE(bm_tree, reactive, hrc::RobotKind::reactive)
    ->Name("stimuli/tree/reactive")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_tree, bayesian, hrc::RobotKind::bayesian)
    ->Name("stimuli/tree/bayesian")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(bm_generate)->Name("stimuli/generate")->Unit(benchmark::kMicrosecond);
