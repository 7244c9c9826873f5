#pragma once
// Deterministic random streams (docs/model.md §3.6, §3.7): every trial derives its own
// stream from (seed, participant, layout, robot) with SplitMix64, and draws go
// through hrc's own transforms, not std::*_distribution (whose algorithms differ
// between standard libraries), so results are the same on every platform, at
// any thread count and under any sharding.

#include "hrc/error.hpp"
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <span>

namespace hrc {

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit generator whose output
/// function is also a good mixer for deriving seeds.
class SplitMix64 {
public:
    explicit SplitMix64(std::uint64_t seed = 0) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    std::uint64_t operator()() { return next(); }

private:
    std::uint64_t state_;
};

/// The largest seed hrc accepts and writes, 2^53 - 1: every seed is an
/// integer that a double holds exactly, so tools that read numbers as doubles
/// (R's read.csv, pandas, jq, JavaScript) keep it unchanged.
inline constexpr std::uint64_t max_seed = (std::uint64_t{1} << 53) - 1;

/// A seed for one trial from its coordinates: each part is folded in with a
/// SplitMix64 step, so (1,2) and (2,1) give unrelated seeds.
inline std::uint64_t derive_seed(std::initializer_list<std::uint64_t> parts) {
    std::uint64_t h = 0x6A09E667F3BCC909ull;
    for (std::uint64_t p : parts) h = SplitMix64(h ^ p).next();
    return h;
}

/// A uniform double in [0, 1) from the top 53 bits.
template <class Rng>
double uniform01(Rng& rng) {
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// A standard normal draw (Box-Muller, the cosine branch) from two uniforms:
/// the first for the radius, the second for the angle.
template <class Rng>
double standard_normal(Rng& rng) {
    const double u1 = uniform01(rng), u2 = uniform01(rng);
    return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * 3.141592653589793 * u2);  // 1 - u1 in (0, 1]
}

/// Index i with probability weights[i] / sum(weights); weights >= 0, sum > 0.
/// One uniform draw, walked against the cumulative sum in index order.
template <class Rng>
int categorical(Rng& rng, std::span<const double> weights) {
    double sum = 0;
    for (double w : weights) sum += w;
    const double u = uniform01(rng) * sum;
    double acc = 0;
    int last_positive = -1;
    for (std::size_t i = 0; i < weights.size(); ++i) {
        if (weights[i] <= 0) continue;
        acc += weights[i];
        last_positive = static_cast<int>(i);
        if (u < acc) return last_positive;
    }
    return last_positive;  // u rounded up to the sum
}

}  // namespace hrc
