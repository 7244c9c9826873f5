#pragma once
// A human given by its motion (docs/model.md §3.10): timed samples of its
// position, the path between them (linear in time), and the instants at which
// that path enters and leaves each task's reach disc. The trial engine runs a
// recorded trajectory, the steering simulated human and a live participant's
// samples through it, so that all three reach tasks by the same rule.

#include "hrc/config.hpp"
#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace hrc {

/// A segment between two samples may be this much faster than the layout's
/// speed, as a fraction: recorders round their clocks (docs/model.md §3.10).
inline constexpr double given_speed_tolerance = 0.05;

/// The default reach radius [units]: the task marker's radius on the study page.
inline constexpr double default_reach_radius = 0.45;

/// The human's path enters (or leaves) a task's reach disc at an instant.
struct DiscCrossing {
    double t = 0;  // [s]
    TaskIndex task = -1;
    bool enters = true;  // false: it leaves the disc
};

/// Throws ParameterError ("reach radius") unless the radius is finite, > 0 and
/// less than half the smallest distance between two tasks of the layout (the
/// discs do not overlap: the human is in at most one at a time).
void validate_reach_radius(const Layout& layout, double radius);

/// The samples so far and their disc crossings, in time order. A value type:
/// the trial engine copies it with the trial. The layout must outlive it.
class GivenMotion {
public:
    /// The first sample is the human's start, (0, layout.human); a start inside
    /// a disc enters it at t = 0. Throws as validate_reach_radius.
    GivenMotion(const Layout& layout, double reach_radius);

    /// Appends a sample. Throws ParameterError naming it (its index and t) when
    /// a coordinate or t is not finite, t is not after the previous sample's,
    /// or the segment to it is faster than the layout's speed by more than
    /// given_speed_tolerance.
    void append(const TrajectoryPoint& sample);
    /// Throws as appending these in turn would, and appends nothing.
    void check(std::span<const TrajectoryPoint> samples) const;

    /// Linear in time between samples; the first sample before it, the last after it.
    Vec2 position_at(double t) const;
    double end_time() const { return samples_.back().t; }
    const Trajectory& samples() const { return samples_; }
    const std::vector<DiscCrossing>& crossings() const { return crossings_; }
    double reach_radius() const { return radius_; }

private:
    void check_step(std::size_t index, const TrajectoryPoint& from, const TrajectoryPoint& to) const;

    const Layout* layout_;
    double radius_;
    Trajectory samples_;
    std::vector<DiscCrossing> crossings_;
    std::vector<char> inside_;        // per task: the last sample is in its disc
    mutable std::size_t cursor_ = 0;  // the segment of the last position_at: queries move forward
};

/// A recorded trajectory as a GivenMotion: its first row must be t = 0 at the
/// layout's human start (within 1e-6 units); the rest as GivenMotion::append.
/// Throws ParameterError naming the row (0-based, in the file's order).
GivenMotion given_motion(const Layout& layout, const Trajectory& trajectory, double reach_radius);

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/given_motion_inl.hpp"
#endif
