// Motion benchmarks (docs/model.md §2): motion/bezier/step, the human's position one
// time step further along its Bezier path (what the simulator does for every
// agent every step), plus the straight step and building a path.
//
// Paths go between points uniform in [0,10]^2 (fixed seed), default shape
// (a = 0.25, b = 0.35), speed 1, dt = 0.05 s; docs/performance.md has the figures.

#include "hrc/motion.hpp"

#include <benchmark/benchmark.h>

#include <cstddef>
#include <random>
#include <vector>

namespace {

std::vector<hrc::Path> make_paths(bool curved) {
    std::mt19937_64 rng(20162);
    std::uniform_real_distribution<double> coord(0.0, 10.0);
    std::vector<hrc::Path> paths;
    for (int i = 0; i < 16; ++i) {
        const hrc::Vec2 a(coord(rng), coord(rng)), b(coord(rng), coord(rng));
        paths.push_back(curved ? hrc::make_path(a, b, i % 2 ? hrc::side_left : hrc::side_right)
                               : hrc::straight_path(a, b));
    }
    return paths;
}

void bm_step(benchmark::State& state, bool curved) {
    const auto paths = make_paths(curved);
    constexpr double step = 0.05;  // speed 1 [units/s] * dt 0.05 [s]
    std::size_t p = 0;
    double s = 0;
    for (auto _ : state) {
        s += step;
        if (s > paths[p].length()) {
            s = 0;
            p = (p + 1) % paths.size();
        }
        benchmark::DoNotOptimize(hrc::position_at(paths[p], s));
    }
    state.SetItemsProcessed(state.iterations());
}

void bm_make(benchmark::State& state) {
    std::mt19937_64 rng(20163);
    std::uniform_real_distribution<double> coord(0.0, 10.0);
    std::vector<hrc::Vec2> points;
    for (int i = 0; i < 64; ++i) points.emplace_back(coord(rng), coord(rng));
    std::size_t i = 0;
    for (auto _ : state) {
        const hrc::Path path = hrc::make_path(points[i], points[(i + 1) % points.size()], hrc::side_left);
        benchmark::DoNotOptimize(path.length());
        i = (i + 1) % points.size();
    }
    state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(bm_step, curved, true)->Name("motion/bezier/step");
BENCHMARK_CAPTURE(bm_step, straight, false)->Name("motion/straight/step");
BENCHMARK(bm_make)->Name("motion/bezier/make");

}  // namespace
