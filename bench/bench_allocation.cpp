// Allocation benchmarks (docs/model.md §5): allocate/<solver>/<n>[/forced].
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
#include <deque>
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
    const int joints = (n + 1) / 3;  // about a third: 4 -> 1, 5 -> 2, 6 -> 2, 8 -> 3, 10 -> 3, 12 -> 4, 15 -> 5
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

/// One benchmark's instances and its place in them. The place carries over
/// between repetitions, so that a benchmark with a capped iteration count
/// still covers the pool over its repetitions.
struct Case {
    Factory factory;
    int n = 0;
    bool forced = false;
    std::vector<hrc::AllocationProblem> pool;  // built on first use
    std::size_t next = 0;
};
std::deque<Case> cases;  // stable addresses for the registered callbacks

void bm_allocate(benchmark::State& state, Case* c) {
    if (c->pool.empty()) c->pool = make_pool(c->n, c->forced);
    auto allocator = c->factory();
    int not_optimal = 0;
    for (auto _ : state) {
        const hrc::Plan plan = allocator->solve(c->pool[c->next]);
        benchmark::DoNotOptimize(plan.makespan);
        not_optimal += plan.status == hrc::SolveStatus::optimal ? 0 : 1;
        c->next = (c->next + 1) % c->pool.size();
    }
    // Share of solves that ended on the time limit rather than proven optimal.
    state.counters["not_optimal"] = benchmark::Counter(not_optimal, benchmark::Counter::kAvgIterations);
}

/// allocate/<name>/<n>[/forced] for each size; slow solvers get a fixed
/// iteration count from `capped_from` tasks on (0: never).
void register_solver(const std::string& name, const std::vector<int>& sizes, int capped_from, std::int64_t iterations,
                     const Factory& factory) {
    for (int n : sizes) {
        for (bool forced : {false, true}) {
            cases.push_back({factory, n, forced, {}, 0});
            const std::string label = "allocate/" + name + "/" + std::to_string(n) + (forced ? "/forced" : "");
            auto* b = benchmark::RegisterBenchmark(label.c_str(), bm_allocate, &cases.back());
            b->Unit(benchmark::kMicrosecond);
            if (capped_from > 0 && n >= capped_from) b->Iterations(iterations);
        }
    }
}

[[maybe_unused]] const bool allocation_registered = [] {
    register_solver("search", {4, 5, 6, 8, 10, 12, 15}, 0, 0, [] { return hrc::make_search_allocator(); });
#if HRC_HAS_GLPK
    // GLPK takes up to seconds per solve at 10 tasks: 16 solves per repetition
    // (5 repetitions cover 80 instances, more than the pool).
    // Beyond 10 tasks most solves would end on the time limit (docs/performance.md).
    register_solver("milp", {4, 5, 6, 8, 10}, 10, 16, [] { return hrc::make_milp_allocator(); });
#endif
    return true;
}();

}  // namespace
