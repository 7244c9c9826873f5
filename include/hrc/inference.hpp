#pragma once
// Bayesian goal inference from motion (docs/model.md §4): a Boltzmann-rational
// observation model over K headings and a posterior over candidate goals kept
// in log space. The per-step update is inline and allocation-free.

#include "hrc/error.hpp"
#include "hrc/config.hpp"

#include "hrc/layout.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <vector>

namespace hrc {

/// docs/model.md §4 defaults (the table at its start).
struct InferenceParams {
    double beta = 1.0;     ///< rationality, finite and >= 0 (0: observations carry no information)
    double gamma = 0.9;    ///< discount per unit of distance, in (0, 1)
    double utility = 10.0; ///< U, the reward of reaching the goal
    double cost = 1.0;     ///< c, the cost per unit of distance
    int headings = 32;     ///< K, headings of the alternative steps, in [3, 65536]
};

/// Throws ParameterError naming the parameter when one is out of range.
void validate(const InferenceParams& params);

/// docs/model.md §4.1: V_g(h) = gamma^d U - c (gamma - gamma^d) / (1 - gamma) at
/// distance d = |g - h| [units].
inline double goal_value(double distance, const InferenceParams& params) {
    const double gd = std::pow(params.gamma, distance);
    return gd * params.utility - params.cost * (params.gamma - gd) / (1.0 - params.gamma);
}

namespace detail {

/// e^x, branch-free so that loops over it vectorise (std::exp is a call):
/// within about 1 ulp of std::exp for x in [-708, 709] (tested), 0 below about
/// -708.4, meaningless above 709.7. x = n ln 2 + r with |r| <= ln 2 / 2
/// (Cody-Waite), e^r by a degree-11 polynomial interpolating e^r at Chebyshev
/// nodes (error < 1e-17), 2^n put into the exponent bits. docs/inference.md.
inline double exp_branchless(double x) {
    const auto bits = [](double v) {
        std::uint64_t u;
        std::memcpy(&u, &v, sizeof u);
        return u;
    };
    const auto from_bits = [](std::uint64_t u) {
        double v;
        std::memcpy(&v, &u, sizeof v);
        return v;
    };
    constexpr double shift = 0x1.8p52;  // adding it rounds to an integer, kept in the low bits
    constexpr double log2e = 1.4426950408889634;
    constexpr double ln2_hi = 6.93147180369123816490e-01;  // 32 trailing zero bits: n ln2_hi is exact
    constexpr double ln2_lo = 1.90821492927058770002e-10;
    double kd = x * log2e + shift;
    const std::uint64_t ki = bits(kd);
    kd -= shift;
    const double r = (x - kd * ln2_hi) - kd * ln2_lo;
    double p = 2.510520637395701e-08;
    p = p * r + 2.7626357241447223e-07;
    p = p * r + 2.7557255425746435e-06;
    p = p * r + 2.4801504346997686e-05;
    p = p * r + 0.00019841269874800493;
    p = p * r + 0.0013888888932488599;
    p = p * r + 0.008333333333326141;
    p = p * r + 0.04166666666657314;
    p = p * r + 0.1666666666666667;
    p = p * r + 0.5000000000000006;
    p = p * r + 1.0;
    p = p * r + 1.0;
    // 2^n = bits(1.0) + n << 52 while n >= -1022; below that the scale is 0.
    const std::uint64_t below = 0 - ((ki - bits(shift) + 1022) >> 63);
    return p * from_bits((bits(1.0) + (ki << 52)) & ~below);
}

/// The update's kernel, out of line so that it can be compiled for more than
/// one instruction set: for each of n goals at offset (dx[j], dy[j]) from the
/// human, out[j] = log sum_i exp(scale gamma^{|(dx[j], dy[j]) - (r_cos[i], r_sin[i])|})
/// over the k headings. `work` holds k n doubles.
void log_partitions(const double* dx, const double* dy, std::size_t n, const double* r_cos, const double* r_sin,
                    std::size_t k, double scale, double log_gamma, double* work, double* out);

}  // namespace detail

/// The belief over candidate goals (docs/model.md §4.3-§4.5). Goals keep their index (layout
/// order) when others are removed. Instances own their work buffers: one
/// instance per thread.
class GoalInference {
public:
    /// No goal at all: map_goal() is -1.
    GoalInference() = default;

    /// Uniform over `goals`. Throws ParameterError for bad params or a
    /// non-finite goal.
    explicit GoalInference(std::vector<Vec2> goals, const InferenceParams& params = {});

    int size() const { return static_cast<int>(goals_.size()); }
    int active_count() const { return active_count_; }
    /// False for a removed goal; throws ParameterError when out of range.
    bool active(int goal) const { return active_[checked(goal)] != 0; }
    const std::vector<Vec2>& goals() const { return goals_; }
    const InferenceParams& params() const { return params_; }

    /// The belief restarts uniform over the goals still active (the human
    /// arrived at a task).
    void restart();

    /// Every goal active again, uniform.
    void reset();

    /// The goal leaves the belief (its task was completed); the rest is
    /// renormalised. Removing a removed goal does nothing.
    void remove(int goal);

    /// One observed step from -> to (docs/model.md §4.2, §4.3). A step of length 0 carries
    /// no information and leaves the belief unchanged, as does any step when
    /// no goal is active. Throws ParameterError for a non-finite point.
    void observe(const Vec2& from, const Vec2& to);

    /// P(g | observations) per goal in layout order; removed goals 0. Sums to 1
    /// over the active goals (unless none is active). Valid until the next
    /// non-const call.
    std::span<const double> posterior() const { return post_; }

    /// log P(g | observations); removed goals -infinity.
    std::span<const double> log_posterior() const { return log_post_; }

    double probability(int goal) const { return post_[checked(goal)]; }

    /// The most probable active goal; exact ties go to the lowest index (the
    /// task first in layout order); -1 when no goal is active.
    int map_goal() const;

    /// log P(to | goal, from) of docs/model.md §4.2 for one goal, active or not
    /// (0 when from == to): the reference the update uses.
    double log_likelihood(int goal, const Vec2& from, const Vec2& to) const;

private:
    std::size_t checked(int goal) const;
    [[noreturn]] void throw_bad_goal(int goal) const;
    [[noreturn]] static void throw_bad_point(const Vec2& from, const Vec2& to);
    void normalise();  // and finds map_
    int find_map() const;

    std::vector<Vec2> goals_;
    InferenceParams params_;
    // beta V_g(h) = beta_scale_ gamma^d - beta c gamma / (1 - gamma); the
    // constant cancels between the two terms of the likelihood.
    double beta_scale_ = 0;  // beta (U + c / (1 - gamma))
    double log_gamma_ = 0;
    std::vector<double> cos_, sin_;      // unit headings theta_i = 2 pi i / K
    std::vector<double> r_cos_, r_sin_;  // r cos(theta_i), r sin(theta_i) of the current step
    std::vector<double> dx_, dy_, lse_;  // per active goal: offset from the human, log partition
    std::vector<double> work_;           // K per goal
    std::vector<double> log_post_, post_;
    std::vector<unsigned char> active_;
    int active_count_ = 0;
    int map_ = -1;  // map_goal(), found when the posterior changes (a robot asks at every step)
};

/// The belief after each prefix of an observed trajectory, as infer_trajectory
/// returns it: row k is the posterior after observing positions 0..k (row 0
/// the uniform prior).
struct BeliefTrace {
    int goals = 0;
    std::vector<double> posterior;  // row-major: step k, goal g at k * goals + g
    std::vector<int> map;           // MAP goal per step

    std::size_t steps() const { return map.size(); }
    std::span<const double> row(std::size_t step) const {
        return std::span<const double>(posterior).subspan(step * static_cast<std::size_t>(goals),
                                                          static_cast<std::size_t>(goals));
    }
};

/// Goal inference along observed positions (docs/model.md §4.6), every goal a candidate
/// throughout: one row per position.
BeliefTrace infer_trajectory(std::vector<Vec2> goals, std::span<const Vec2> positions,
                             const InferenceParams& params = {});

// ---------------------------------------------------------------------------
// Inline definitions: the per-step update.

inline std::size_t GoalInference::checked(int goal) const {
    if (goal < 0 || goal >= size()) throw_bad_goal(goal);
    return static_cast<std::size_t>(goal);
}

inline void GoalInference::observe(const Vec2& from, const Vec2& to) {
    if (!(std::isfinite(from.x()) && std::isfinite(from.y()) && std::isfinite(to.x()) && std::isfinite(to.y())))
        throw_bad_point(from, to);
    const double r = (to - from).norm();
    if (r == 0 || active_count_ == 0) return;
    const std::size_t k = cos_.size();
    for (std::size_t i = 0; i < k; ++i) {
        r_cos_[i] = r * cos_[i];
        r_sin_[i] = r * sin_[i];
    }
    std::size_t n = 0;
    for (std::size_t g = 0; g < goals_.size(); ++g) {
        if (!active_[g]) continue;
        dx_[n] = goals_[g].x() - from.x();
        dy_[n] = goals_[g].y() - from.y();
        ++n;
    }
    // docs/model.md §4.2 with V_g = A gamma^d - const: the constant cancels, so
    // log P(to | g, from) = beta A gamma^|g - to| - log sum_i exp(beta A gamma^d_i).
    detail::log_partitions(dx_.data(), dy_.data(), n, r_cos_.data(), r_sin_.data(), k, beta_scale_, log_gamma_,
                           work_.data(), lse_.data());
    n = 0;
    for (std::size_t g = 0; g < goals_.size(); ++g) {
        if (!active_[g]) continue;
        log_post_[g] += beta_scale_ * std::exp(log_gamma_ * (goals_[g] - to).norm()) - lse_[n++];
    }
    normalise();
}

inline void GoalInference::normalise() {
    double m = -std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < goals_.size(); ++g)
        if (active_[g] && log_post_[g] > m) m = log_post_[g];
    if (active_count_ == 0) {
        map_ = -1;
        return;
    }
    double sum = 0;
    for (std::size_t g = 0; g < goals_.size(); ++g) {
        post_[g] = active_[g] ? std::exp(log_post_[g] - m) : 0.0;
        sum += post_[g];
    }
    const double log_norm = m + std::log(sum);
    const double inv = 1.0 / sum;
    for (std::size_t g = 0; g < goals_.size(); ++g) {
        if (!active_[g]) continue;
        log_post_[g] -= log_norm;
        post_[g] *= inv;
    }
    map_ = find_map();
}

inline int GoalInference::map_goal() const { return map_; }

inline int GoalInference::find_map() const {
    int best = -1;
    for (std::size_t g = 0; g < goals_.size(); ++g)
        if (active_[g] && (best < 0 || log_post_[g] > log_post_[static_cast<std::size_t>(best)]))
            best = static_cast<int>(g);
    return best;
}

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/inference_inl.hpp"
#endif
