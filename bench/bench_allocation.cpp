// Allocation benchmarks (MODEL.md 5): allocate/<solver>/<n>[/forced].
//
// Each benchmark cycles over a fixed pool of random instances (tasks uniform in
// [0,10]^2, a third of them joint, agents uniform too), so that its figure is a
// typical solve rather than one lucky or unlucky instance. "/forced" forces a
// random task to be the human's first, as the oracle and bayesian robots do
// when they re-plan. docs/performance.md has the command and the figures.

#include "hrc/allocation.hpp"
#include "hrc/random.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include <benchmark/benchmark.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr int pool_size = 64;
constexpr std::uint64_t pool_seed = 20160509;

hrc::Vec2 random_point(hrc::SplitMix64& rng) {
    const double x = 10.0 * hrc::uniform01(rng);
    return {x, 10.0 * hrc::uniform01(rng)};
}

/// The instances of one size: the same on every machine (SplitMix64 streams).
std::vector<hrc::AllocationProblem> make_pool(int n, bool forced) {
    std::vector<hrc::AllocationProblem> pool;
    const int joints = (n + 1) / 3;  // about a third: 4 -> 1, 5 -> 2, 6 -> 2, 8 -> 3, 10 -> 3
    for (int i = 0; i < pool_size; ++i) {
        hrc::SplitMix64 rng(
            hrc::derive_seed({pool_seed, static_cast<std::uint64_t>(n), static_cast<std::uint64_t>(i)}));
        hrc::AllocationProblem p;
        for (int t = 0; t < n; ++t) p.tasks.push_back({random_point(rng), t < joints, t});
        p.agent(hrc::Agent::human).pos = random_point(rng);
        p.agent(hrc::Agent::robot).pos = random_point(rng);
        const int first = static_cast<int>(rng() % static_cast<std::uint64_t>(n));  // drawn either way
        if (forced) p.agent(hrc::Agent::human).first = first;
        pool.push_back(std::move(p));
    }
    return pool;
}

using Factory = std::function<std::unique_ptr<hrc::Allocator>()>;

void bm_allocate(benchmark::State& state, const Factory& factory, int n, bool forced) {
    const auto pool = make_pool(n, forced);
    auto allocator = factory();
    std::size_t next = 0;
    int not_optimal = 0;
    for (auto _ : state) {
        const hrc::Plan plan = allocator->solve(pool[next]);
        benchmark::DoNotOptimize(plan.makespan);
        not_optimal += plan.status == hrc::SolveStatus::optimal ? 0 : 1;
        next = (next + 1) % pool.size();
    }
    state.counters["not_optimal"] = benchmark::Counter(not_optimal, benchmark::Counter::kAvgIterations);
}

void register_solver(const std::string& name, std::int64_t max_iterations_at_10, const Factory& factory) {
    for (int n : {4, 5, 6, 8, 10}) {
        for (bool forced : {false, true}) {
            const std::string label = "allocate/" + name + "/" + std::to_string(n) + (forced ? "/forced" : "");
            auto* b = benchmark::RegisterBenchmark(label.c_str(), bm_allocate, factory, n, forced);
            b->Unit(benchmark::kMicrosecond);
            if (n == 10 && max_iterations_at_10 > 0) b->Iterations(max_iterations_at_10);
        }
    }
}

[[maybe_unused]] const bool registered = [] {
    register_solver("search", 0, [] { return hrc::make_search_allocator(); });
#if HRC_HAS_GLPK
    // GLPK at 10 tasks takes up to seconds per solve: a fixed count, one pass over the pool.
    register_solver("milp", pool_size, [] { return hrc::make_milp_allocator(); });
#endif
    return true;
}();

}  // namespace
