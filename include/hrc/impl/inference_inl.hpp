#pragma once
// Goal inference set-up and the trajectory driver (docs/model.md §4); the per-step
// update is inline in hrc/inference.hpp.

#include "hrc/inference.hpp"

#include "hrc/error.hpp"
#include "hrc/impl/util.hpp"

#include <Eigen/Core>

#include <cmath>
#include <numbers>
#include <string>

namespace hrc {
namespace detail {

// Appended piece by piece: "(" + std::string trips GCC 12's -Wrestrict false
// positive (GCC bug 105329) once the function has external linkage.
HRC_INLINE std::string inference_point(const Vec2& p) {
    std::string out = "(";
    out += number(p.x());
    out += ", ";
    out += number(p.y());
    out += ')';
    return out;
}

inline constexpr int max_inference_headings = 65536;

}  // namespace detail

// The update's kernel. On x86-64 it is also compiled for AVX2 and AVX-512 and
// picked at load time (an ifunc): the clones do the same IEEE operations in
// the same order (no reassociation, and no FMA: AVX-512 has fused
// multiply-adds, so hrc::hrc is compiled with -ffp-contract=off), so they give
// the same bits. Not with
// clang (the fuzz build, scripts/fuzz): clang 14 refuses clones of a function
// declared before. Only in the compiled hrc::hrc: header-only, the kernel is an
// inline function of the user's program, compiled for the user's target.
#if defined(HRC_COMPILED) && defined(__x86_64__) && defined(__ELF__) && defined(__has_attribute) && \
    !defined(__clang__)
#if __has_attribute(target_clones)
#define HRC_KERNEL_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
#endif
#ifndef HRC_KERNEL_CLONES
#define HRC_KERNEL_CLONES
#endif

HRC_KERNEL_CLONES
HRC_INLINE void detail::log_partitions(const double* dx, const double* dy, std::size_t n, const double* r_cos,
                            const double* r_sin, std::size_t k, double scale, double log_gamma, double* work,
                            double* out) {
    // Squared distances from the k alternative positions to each goal, then
    // the distances (Eigen's sqrt is SIMD; std::sqrt in a loop is not, errno).
    for (std::size_t j = 0; j < n; ++j) {
        double* q = work + j * k;
        for (std::size_t i = 0; i < k; ++i) {
            const double ex = dx[j] - r_cos[i];
            const double ey = dy[j] - r_sin[i];
            q[i] = ex * ex + ey * ey;
        }
    }
    Eigen::Map<Eigen::ArrayXd> all(work, static_cast<Eigen::Index>(n * k));
    all = all.sqrt();
    // beta V up to the constant: scale gamma^d = scale e^(d log gamma).
    for (std::size_t i = 0; i < n * k; ++i) work[i] = scale * exp_branchless(log_gamma * work[i]);
    for (std::size_t j = 0; j < n; ++j) {
        double* z = work + j * k;
        const double m = Eigen::Map<const Eigen::ArrayXd>(z, static_cast<Eigen::Index>(k)).maxCoeff();
        for (std::size_t i = 0; i < k; ++i) z[i] = exp_branchless(z[i] - m);
        // Four running sums in a fixed order: the same bits whatever the SIMD width.
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
        std::size_t i = 0;
        for (; i + 4 <= k; i += 4) {
            s0 += z[i];
            s1 += z[i + 1];
            s2 += z[i + 2];
            s3 += z[i + 3];
        }
        for (; i < k; ++i) s0 += z[i];
        out[j] = m + std::log((s0 + s1) + (s2 + s3));
    }
}

HRC_INLINE void validate(const InferenceParams& params) {
    if (!(std::isfinite(params.beta) && params.beta >= 0))
        throw ParameterError("inference parameter beta = " + number(params.beta) +
                             " must be a finite number >= 0");
    if (!(params.gamma > 0 && params.gamma < 1))
        throw ParameterError("inference parameter gamma = " + number(params.gamma) + " must be in (0, 1)");
    if (!std::isfinite(params.utility))
        throw ParameterError("inference parameter utility = " + number(params.utility) + " must be finite");
    if (!std::isfinite(params.cost))
        throw ParameterError("inference parameter cost = " + number(params.cost) + " must be finite");
    if (params.headings < 3 || params.headings > detail::max_inference_headings)
        throw ParameterError("inference parameter headings = " + std::to_string(params.headings) +
                             " must be in [3, " + std::to_string(detail::max_inference_headings) + "]");
    const double scale = params.beta * (params.utility + params.cost / (1.0 - params.gamma));
    if (!std::isfinite(scale) || std::abs(scale) > 1e300)
        throw ParameterError("inference parameters beta = " + number(params.beta) +
                             ", utility, cost, gamma: beta (U + c / (1 - gamma)) overflows");
}

HRC_INLINE GoalInference::GoalInference(std::vector<Vec2> goals, const InferenceParams& params)
    : goals_(std::move(goals)), params_(params) {
    validate(params_);
    for (std::size_t g = 0; g < goals_.size(); ++g)
        if (!(std::isfinite(goals_[g].x()) && std::isfinite(goals_[g].y())))
            throw ParameterError("goal inference: goal " + std::to_string(g) + " at " +
                                 detail::inference_point(goals_[g]) + " is not finite");
    beta_scale_ = params_.beta * (params_.utility + params_.cost / (1.0 - params_.gamma));
    log_gamma_ = std::log(params_.gamma);

    // theta_i = 2 pi i / K, mirror-exact: heading K - i is heading i reflected
    // in the x axis, and the axis headings are exact when K allows them.
    const int k = params_.headings;
    const auto ku = static_cast<std::size_t>(k);
    cos_.resize(ku);
    sin_.resize(ku);
    for (int i = 0; i < k; ++i) {
        const int j = 2 * i > k ? k - i : i;  // j in [0, K/2]
        const double sign = 2 * i > k ? -1.0 : 1.0;
        double c = std::cos(2.0 * std::numbers::pi * j / k);
        double s = std::sin(2.0 * std::numbers::pi * j / k);
        if (2 * j == k) c = -1, s = 0;
        if (4 * j == k) c = 0, s = 1;
        if (j == 0) c = 1, s = 0;
        cos_[static_cast<std::size_t>(i)] = c;
        sin_[static_cast<std::size_t>(i)] = sign * s;
    }
    r_cos_.resize(ku);
    r_sin_.resize(ku);
    dx_.resize(goals_.size());
    dy_.resize(goals_.size());
    lse_.resize(goals_.size());
    work_.resize(ku * goals_.size());
    log_post_.resize(goals_.size());
    post_.resize(goals_.size());
    reset();
}

HRC_INLINE void GoalInference::throw_bad_goal(int goal) const {
    throw ParameterError("goal inference: goal index " + std::to_string(goal) + " is out of range [0, " +
                         std::to_string(size()) + ")");
}

HRC_INLINE void GoalInference::throw_bad_point(const Vec2& from, const Vec2& to) {
    throw ParameterError("goal inference: observed step " + detail::inference_point(from) + " -> " +
                         detail::inference_point(to) + " is not finite");
}

HRC_INLINE void GoalInference::reset() {
    active_.assign(goals_.size(), 1);
    active_count_ = size();
    restart();
}

HRC_INLINE void GoalInference::restart() {
    const double p = active_count_ > 0 ? 1.0 / active_count_ : 0.0;
    const double lp = active_count_ > 0 ? -std::log(static_cast<double>(active_count_))
                                        : -std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < goals_.size(); ++g) {
        post_[g] = active_[g] ? p : 0.0;
        log_post_[g] = active_[g] ? lp : -std::numeric_limits<double>::infinity();
    }
    map_ = find_map();
}

HRC_INLINE void GoalInference::remove(int goal) {
    const std::size_t g = checked(goal);
    if (!active_[g]) return;
    active_[g] = 0;
    --active_count_;
    post_[g] = 0;
    log_post_[g] = -std::numeric_limits<double>::infinity();
    normalise();
}

HRC_INLINE double GoalInference::log_likelihood(int goal, const Vec2& from, const Vec2& to) const {
    const Vec2& g = goals_[checked(goal)];
    const double r = (to - from).norm();
    if (r == 0) return 0.0;
    // Straight from docs/model.md §4.2, without dropping the constant: the reference.
    const auto value = [&](const Vec2& h) { return params_.beta * goal_value((g - h).norm(), params_); };
    double m = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < cos_.size(); ++i) m = std::max(m, value(from + r * Vec2(cos_[i], sin_[i])));
    double sum = 0;
    for (std::size_t i = 0; i < cos_.size(); ++i) sum += std::exp(value(from + r * Vec2(cos_[i], sin_[i])) - m);
    return value(to) - (m + std::log(sum));
}

HRC_INLINE BeliefTrace infer_trajectory(std::vector<Vec2> goals, std::span<const Vec2> positions,
                             const InferenceParams& params) {
    GoalInference belief(std::move(goals), params);
    BeliefTrace trace;
    trace.goals = belief.size();
    trace.posterior.reserve(positions.size() * static_cast<std::size_t>(trace.goals));
    trace.map.reserve(positions.size());
    for (std::size_t k = 0; k < positions.size(); ++k) {
        if (k > 0) belief.observe(positions[k - 1], positions[k]);
        const auto p = belief.posterior();
        trace.posterior.insert(trace.posterior.end(), p.begin(), p.end());
        trace.map.push_back(belief.map_goal());
    }
    return trace;
}

}  // namespace hrc
