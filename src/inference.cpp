// Goal inference set-up and the trajectory driver (MODEL.md 4); the per-step
// update is inline in hrc/inference.hpp.

#include "hrc/inference.hpp"

#include "hrc/error.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace hrc {
namespace {

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string point(const Vec2& p) { return "(" + number(p.x()) + ", " + number(p.y()) + ")"; }

constexpr int max_headings = 65536;

}  // namespace

void validate(const InferenceParams& params) {
    if (!(std::isfinite(params.beta) && params.beta >= 0))
        throw ParameterError("inference parameter beta = " + number(params.beta) + " must be a finite number >= 0");
    if (!(params.gamma > 0 && params.gamma < 1))
        throw ParameterError("inference parameter gamma = " + number(params.gamma) + " must be in (0, 1)");
    if (!std::isfinite(params.utility))
        throw ParameterError("inference parameter utility = " + number(params.utility) + " must be finite");
    if (!std::isfinite(params.cost))
        throw ParameterError("inference parameter cost = " + number(params.cost) + " must be finite");
    if (params.headings < 3 || params.headings > max_headings)
        throw ParameterError("inference parameter headings = " + std::to_string(params.headings) +
                             " must be in [3, " + std::to_string(max_headings) + "]");
    const double scale = params.beta * (params.utility + params.cost / (1.0 - params.gamma));
    if (!std::isfinite(scale) || std::abs(scale) > 1e300)
        throw ParameterError("inference parameters beta = " + number(params.beta) +
                             ", utility, cost, gamma: beta (U + c / (1 - gamma)) overflows");
}

GoalInference::GoalInference(std::vector<Vec2> goals, const InferenceParams& params)
    : goals_(std::move(goals)), params_(params) {
    validate(params_);
    for (std::size_t g = 0; g < goals_.size(); ++g)
        if (!(std::isfinite(goals_[g].x()) && std::isfinite(goals_[g].y())))
            throw ParameterError("goal inference: goal " + std::to_string(g) + " at " + point(goals_[g]) +
                                 " is not finite");
    beta_scale_ = params_.beta * (params_.utility + params_.cost / (1.0 - params_.gamma));
    log_gamma_ = std::log(params_.gamma);

    // theta_i = 2 pi i / K, mirror-exact: heading K - i is heading i reflected
    // in the x axis, and the axis headings are exact when K allows them.
    const int k = params_.headings;
    cos_.resize(k);
    sin_.resize(k);
    for (int i = 0; i < k; ++i) {
        const int j = 2 * i > k ? k - i : i;  // j in [0, K/2]
        const double sign = 2 * i > k ? -1.0 : 1.0;
        double c = std::cos(2.0 * std::numbers::pi * j / k);
        double s = std::sin(2.0 * std::numbers::pi * j / k);
        if (2 * j == k) c = -1, s = 0;
        if (4 * j == k) c = 0, s = 1;
        if (j == 0) c = 1, s = 0;
        cos_[i] = c;
        sin_[i] = sign * s;
    }
    r_cos_.resize(k);
    r_sin_.resize(k);
    work_.resize(k);
    log_post_.resize(goals_.size());
    post_.resize(goals_.size());
    reset();
}

void GoalInference::throw_bad_goal(int goal) const {
    throw ParameterError("goal inference: goal index " + std::to_string(goal) + " is out of range [0, " +
                         std::to_string(size()) + ")");
}

void GoalInference::throw_bad_point(const Vec2& from, const Vec2& to) {
    throw ParameterError("goal inference: observed step " + point(from) + " -> " + point(to) + " is not finite");
}

void GoalInference::reset() {
    active_.assign(goals_.size(), 1);
    active_count_ = size();
    restart();
}

void GoalInference::restart() {
    const double p = active_count_ > 0 ? 1.0 / active_count_ : 0.0;
    const double lp = active_count_ > 0 ? -std::log(static_cast<double>(active_count_))
                                        : -std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < goals_.size(); ++g) {
        post_[g] = active_[g] ? p : 0.0;
        log_post_[g] = active_[g] ? lp : -std::numeric_limits<double>::infinity();
    }
}

void GoalInference::remove(int goal) {
    const std::size_t g = checked(goal);
    if (!active_[g]) return;
    active_[g] = 0;
    --active_count_;
    post_[g] = 0;
    log_post_[g] = -std::numeric_limits<double>::infinity();
    normalise();
}

double GoalInference::log_likelihood(int goal, const Vec2& from, const Vec2& to) const {
    const Vec2& g = goals_[checked(goal)];
    const double r = (to - from).norm();
    if (r == 0) return 0.0;
    // Straight from MODEL.md 4, without dropping the constant: the reference.
    const auto value = [&](const Vec2& h) { return params_.beta * goal_value((g - h).norm(), params_); };
    double m = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < params_.headings; ++i) m = std::max(m, value(from + r * Vec2(cos_[i], sin_[i])));
    double sum = 0;
    for (int i = 0; i < params_.headings; ++i) sum += std::exp(value(from + r * Vec2(cos_[i], sin_[i])) - m);
    return value(to) - (m + std::log(sum));
}

BeliefTrace infer_trajectory(std::vector<Vec2> goals, std::span<const Vec2> positions,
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
