// Goal inference benchmarks (docs/model.md §4): infer/update/<goals>, one belief
// update (GoalInference::observe) with K = 32 headings.
//
// The goals are uniform in [0,10]^2 (fixed seed); the observed steps are a
// human's curved walk to the first goal sampled every 0.05 s, cycled, so each
// update sees a typical step of 0.05 units. docs/performance.md has the figures.

#include "hrc/inference.hpp"
#include "hrc/motion.hpp"

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace {

void bm_update(benchmark::State& state, int n) {
    std::mt19937_64 rng(20161 + static_cast<std::uint64_t>(n));
    std::uniform_real_distribution<double> coord(0.0, 10.0);
    std::vector<hrc::Vec2> goals;
    for (int i = 0; i < n; ++i) goals.emplace_back(coord(rng), coord(rng));
    const hrc::Vec2 start(coord(rng), coord(rng));
    const hrc::Trajectory walk = hrc::sample_path(hrc::make_path(start, goals[0], hrc::side_left), 1.0, 0.05);

    hrc::GoalInference belief(goals, hrc::InferenceParams{.headings = 32});
    std::size_t k = 1;
    for (auto _ : state) {
        belief.observe(walk[k - 1].pos, walk[k].pos);
        benchmark::DoNotOptimize(belief.posterior().data());
        if (++k == walk.size()) {
            k = 1;
            belief.restart();
        }
    }
    state.SetItemsProcessed(state.iterations());
    state.counters["goals"] = n;
    state.counters["headings"] = 32;
}

const auto inference_registered = [] {
    for (int n : {3, 6, 12}) benchmark::RegisterBenchmark(("infer/update/" + std::to_string(n)).c_str(), bm_update, n);
    return 0;
}();

}  // namespace
