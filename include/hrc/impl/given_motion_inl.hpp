#pragma once
// docs/model.md §3.10: a human given by its motion.

#include "hrc/given_motion.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace hrc {
namespace detail {

inline std::string sample_name(std::size_t index, double t) {
    return "sample " + std::to_string(index) + " (t = " + number(t) + ")";
}

}  // namespace detail

HRC_INLINE void validate_reach_radius(const Layout& layout, double radius) {
    if (!(std::isfinite(radius) && radius > 0))
        throw ParameterError("reach radius",
                             "reach radius " + number(radius) + " must be a finite number of units > 0");
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        for (std::size_t j = i + 1; j < layout.tasks.size(); ++j) {
            const double d = (layout.tasks[i].pos - layout.tasks[j].pos).norm();
            if (!(2 * radius < d))
                throw ParameterError("reach radius", "reach radius " + number(radius) + " must be less than half the " +
                                                         "distance between tasks " + double_quoted(layout.tasks[i].id) +
                                                         " and " + double_quoted(layout.tasks[j].id) + " (" +
                                                         number(d) + "), so that their reach discs do not overlap");
        }
}

HRC_INLINE GivenMotion::GivenMotion(const Layout& layout, double reach_radius)
    : layout_(&layout), radius_(reach_radius), inside_(layout.tasks.size(), 0) {
    validate_reach_radius(layout, reach_radius);
    samples_.push_back({0.0, layout.human});
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        if ((layout.human - layout.tasks[i].pos).squaredNorm() <= radius_ * radius_) {
            inside_[i] = 1;
            crossings_.push_back({0.0, static_cast<TaskIndex>(i), true});
        }
}

HRC_INLINE void GivenMotion::check_step(std::size_t index, const TrajectoryPoint& a,
                                        const TrajectoryPoint& sample) const {
    if (!(std::isfinite(sample.t) && std::isfinite(sample.pos.x()) && std::isfinite(sample.pos.y())))
        throw ParameterError("sample", detail::sample_name(index, sample.t) + ": t, x and y must be finite numbers");
    if (!(sample.t > a.t))
        throw ParameterError("sample", detail::sample_name(index, sample.t) + ": t must be after the previous " +
                                           "sample's t = " + number(a.t));
    const double distance = (sample.pos - a.pos).norm();
    const double speed = distance / (sample.t - a.t);
    if (speed > layout_->speed * (1 + given_speed_tolerance))
        throw ParameterError("sample", detail::sample_name(index, sample.t) + ": the human moved " + number(distance) +
                                           " units in " + number(sample.t - a.t) +
                                           " s since the previous sample, speed " + number(speed) +
                                           ", faster than the layout's speed " + number(layout_->speed) +
                                           " by more than " + number(100 * given_speed_tolerance) + "%");
}

HRC_INLINE void GivenMotion::check(std::span<const TrajectoryPoint> samples) const {
    const TrajectoryPoint* previous = &samples_.back();
    for (std::size_t i = 0; i < samples.size(); ++i) {
        check_step(samples_.size() + i, *previous, samples[i]);
        previous = &samples[i];
    }
}

HRC_INLINE void GivenMotion::append(const TrajectoryPoint& sample) {
    const TrajectoryPoint a = samples_.back();
    check_step(samples_.size(), a, sample);
    // docs/model.md §3.10: the instants the segment a -> b enters or leaves each
    // disc. Whether an end point is inside is decided once, at that sample, and
    // carried to the next segment, so that the crossings alternate exactly; the
    // roots only place them in time, clamped into (t_a, t_b].
    const Vec2 d = sample.pos - a.pos;
    const double aa = d.squaredNorm(), r2 = radius_ * radius_, dt = sample.t - a.t;
    const double earliest = std::nextafter(a.t, std::numeric_limits<double>::infinity());
    auto at = [&](double s) { return std::clamp(a.t + std::clamp(s, 0.0, 1.0) * dt, earliest, sample.t); };
    const std::size_t first_new = crossings_.size();
    for (std::size_t i = 0; i < layout_->tasks.size(); ++i) {
        const Vec2 f = a.pos - layout_->tasks[i].pos;
        const bool in_b = (sample.pos - layout_->tasks[i].pos).squaredNorm() <= r2;
        const bool in_a = inside_[i] != 0;
        inside_[i] = in_b ? 1 : 0;
        if (in_a && in_b) continue;  // a segment between two points of a disc stays in it
        if (aa == 0) continue;       // standing still: only rounding could differ, and in_a == in_b then
        const double b = f.dot(d), c = f.squaredNorm() - r2;
        const double disc = std::max(b * b - aa * c, 0.0);
        // The roots of aa s^2 + 2 b s + c = 0, without cancellation.
        const double q = -(b + std::copysign(std::sqrt(disc), b));
        double s1 = q != 0 ? q / aa : 0.0, s2 = q != 0 ? c / q : 0.0;
        if (s1 > s2) std::swap(s1, s2);
        const TaskIndex task = static_cast<TaskIndex>(i);
        if (!in_a && in_b) {
            crossings_.push_back({at(s1), task, true});
        } else if (in_a && !in_b) {
            crossings_.push_back({at(s2), task, false});
        } else if (b * b - aa * c > 0 && s1 > 0 && s2 < 1) {  // through the disc and out again
            crossings_.push_back({at(s1), task, true});
            crossings_.push_back({at(s2), task, false});
        }
    }
    // In time order; an exact tie keeps the task order (and a disc's entry before its exit).
    std::stable_sort(crossings_.begin() + static_cast<std::ptrdiff_t>(first_new), crossings_.end(),
                     [](const DiscCrossing& x, const DiscCrossing& y) { return x.t < y.t; });
    samples_.push_back(sample);
}

HRC_INLINE Vec2 GivenMotion::position_at(double t) const {
    if (t <= samples_.front().t) return samples_.front().pos;
    if (t >= samples_.back().t) return samples_.back().pos;
    // The segment (t_i, t_i+1] holding t; queries mostly move forward in time.
    std::size_t i = std::min(cursor_, samples_.size() - 2);
    if (!(samples_[i].t < t && t <= samples_[i + 1].t)) {
        const auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                                         [](const TrajectoryPoint& p, double x) { return p.t < x; });
        i = static_cast<std::size_t>(it - samples_.begin()) - 1;
    }
    cursor_ = i;
    const TrajectoryPoint& a = samples_[i];
    const TrajectoryPoint& b = samples_[i + 1];
    if (t == b.t) return b.pos;
    return a.pos + (b.pos - a.pos) * ((t - a.t) / (b.t - a.t));
}

HRC_INLINE GivenMotion given_motion(const Layout& layout, const Trajectory& trajectory, double reach_radius) {
    GivenMotion motion(layout, reach_radius);
    if (trajectory.empty())
        throw ParameterError("trajectory", "trajectory: no samples (the first must be t = 0 at the human's start)");
    const TrajectoryPoint& first = trajectory.front();
    if (!(first.t == 0))
        throw ParameterError("trajectory",
                             "trajectory: " + detail::sample_name(0, first.t) + ": the first sample must be at t = 0");
    if (!((first.pos - layout.human).norm() <= 1e-6))
        throw ParameterError("trajectory", "trajectory: " + detail::sample_name(0, first.t) + ": the first sample (" +
                                               number(first.pos.x()) + ", " + number(first.pos.y()) +
                                               ") must be the layout's human start (" + number(layout.human.x()) +
                                               ", " + number(layout.human.y()) + ")");
    for (std::size_t i = 1; i < trajectory.size(); ++i) {
        try {
            motion.append(trajectory[i]);
        } catch (const ParameterError& e) {
            throw ParameterError("trajectory", "trajectory: " + std::string(e.what()));
        }
    }
    return motion;
}

}  // namespace hrc
