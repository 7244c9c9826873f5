#pragma once
// Bayesian goal inference from motion (MODEL.md 4): a Boltzmann-rational
// observation model over K headings and a posterior over candidate goals kept
// in log space. The per-step update is inline and allocation-free.

#include "hrc/layout.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace hrc {

/// MODEL.md 4 defaults.
struct InferenceParams {
    double beta = 1.0;     ///< rationality, finite and >= 0 (0: observations carry no information)
    double gamma = 0.9;    ///< discount per unit of distance, in (0, 1)
    double utility = 10.0; ///< U, the reward of reaching the goal
    double cost = 1.0;     ///< c, the cost per unit of distance
    int headings = 32;     ///< K, headings of the alternative steps, in [3, 65536]
};

/// Throws ParameterError naming the parameter when one is out of range.
void validate(const InferenceParams& params);

/// MODEL.md 4: V_g(h) = gamma^d U - c (gamma - gamma^d) / (1 - gamma) at
/// distance d = |g - h| [units].
inline double goal_value(double distance, const InferenceParams& params) {
    const double gd = std::pow(params.gamma, distance);
    return gd * params.utility - params.cost * (params.gamma - gd) / (1.0 - params.gamma);
}

/// The belief over candidate goals (MODEL.md 4). Goals keep their index (layout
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

    /// One observed step from -> to (MODEL.md 4). A step of length 0 carries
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

    /// log P(to | goal, from) of MODEL.md 4 for one goal, active or not
    /// (0 when from == to): the reference the update uses.
    double log_likelihood(int goal, const Vec2& from, const Vec2& to) const;

private:
    std::size_t checked(int goal) const;
    [[noreturn]] void throw_bad_goal(int goal) const;
    [[noreturn]] static void throw_bad_point(const Vec2& from, const Vec2& to);
    void normalise();
    /// log sum_i exp(beta V_g(from + r e_i)) up to the constant that cancels,
    /// with r_cos_ = r cos(theta_i), r_sin_ = r sin(theta_i) already filled.
    double log_partition(const Vec2& goal, const Vec2& from) const;

    std::vector<Vec2> goals_;
    InferenceParams params_;
    // beta V_g(h) = beta_scale_ gamma^d - beta c gamma / (1 - gamma); the
    // constant cancels between the two terms of the likelihood.
    double beta_scale_ = 0;  // beta (U + c / (1 - gamma))
    double log_gamma_ = 0;
    Eigen::ArrayXd cos_, sin_;  // unit headings theta_i = 2 pi i / K
    mutable Eigen::ArrayXd r_cos_, r_sin_, work_;
    std::vector<double> log_post_, post_;
    std::vector<unsigned char> active_;
    int active_count_ = 0;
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

/// Goal inference along observed positions (MODEL.md 4), every goal a candidate
/// throughout: one row per position.
BeliefTrace infer_trajectory(std::vector<Vec2> goals, std::span<const Vec2> positions,
                             const InferenceParams& params = {});

// ---------------------------------------------------------------------------
// Inline definitions: the per-step update.

inline std::size_t GoalInference::checked(int goal) const {
    if (goal < 0 || goal >= size()) throw_bad_goal(goal);
    return static_cast<std::size_t>(goal);
}

inline double GoalInference::log_partition(const Vec2& goal, const Vec2& from) const {
    const double dx = goal.x() - from.x();
    const double dy = goal.y() - from.y();
    // beta V_g(h_k + r e_i) up to the constant, for every heading i.
    work_ = beta_scale_ * (log_gamma_ * ((dx - r_cos_).square() + (dy - r_sin_).square()).sqrt()).exp();
    const double m = work_.maxCoeff();
    return m + std::log((work_ - m).exp().sum());
}

inline void GoalInference::observe(const Vec2& from, const Vec2& to) {
    if (!(std::isfinite(from.x()) && std::isfinite(from.y()) && std::isfinite(to.x()) && std::isfinite(to.y())))
        throw_bad_point(from, to);
    const double r = (to - from).norm();
    if (r == 0 || active_count_ == 0) return;
    r_cos_ = r * cos_;
    r_sin_ = r * sin_;
    for (std::size_t g = 0; g < goals_.size(); ++g) {
        if (!active_[g]) continue;
        const double next = beta_scale_ * std::exp(log_gamma_ * (goals_[g] - to).norm());
        log_post_[g] += next - log_partition(goals_[g], from);
    }
    normalise();
}

inline void GoalInference::normalise() {
    double m = -std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < goals_.size(); ++g)
        if (active_[g] && log_post_[g] > m) m = log_post_[g];
    if (active_count_ == 0) return;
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
}

inline int GoalInference::map_goal() const {
    int best = -1;
    for (std::size_t g = 0; g < goals_.size(); ++g)
        if (active_[g] && (best < 0 || log_post_[g] > log_post_[static_cast<std::size_t>(best)]))
            best = static_cast<int>(g);
    return best;
}

}  // namespace hrc
