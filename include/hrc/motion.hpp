#pragma once
// Agent motion (docs/model.md §2): straight lines for the robot, quadratic Bezier
// curves for the human, both traversed at constant speed by arc length.
//
// A Path is built once per movement (make_path, straight_path) and then queried
// once per agent per time step (position_at), so construction precomputes what
// it can and the query is a couple of closed-form evaluations (docs/inference.md).

#include "hrc/error.hpp"
#include "hrc/config.hpp"

#include "hrc/layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace hrc {

/// The human's curved motion (docs/model.md §2.3): control point
/// c = p0 + a (g - p0) + s b |g - p0| n, n the left unit normal of (g - p0).
struct MotionParams {
    double a = 0.25;  ///< along-track position of the control point, in [0, 1]
    double b = 0.35;  ///< sideways offset of the control point, >= 0; 0 = straight
};

/// Throws ParameterError naming the parameter when a is not in [0, 1] or b is
/// negative or either is not finite.
void validate(const MotionParams& params);

/// Which way a curved movement first veers, seen along the direction of travel.
/// `left` is the side of the left normal n = (-d.y, d.x) / |d|, d = g - p0: a
/// left path has cross(d, p(s) - p0) > 0 early on.
/// The value is the sign of the control point's offset along n.
enum class Side : int { right = -1, none = 0, left = +1 };
inline constexpr Side side_left = Side::left;
inline constexpr Side side_right = Side::right;
inline constexpr Side side_none = Side::none;  ///< straight
std::string_view to_string(Side side);  // "left", "right", "none"
Side parse_side(std::string_view text);  // throws ParameterError

/// A movement from a start to a target: a straight segment or a quadratic
/// Bezier curve, parameterised by arc length. A value type; immutable once made.
class Path {
public:
    /// The zero-length path at the origin.
    Path() = default;

    Vec2 start() const { return p0_; }
    Vec2 control() const { return c_; }  ///< the midpoint of a straight path
    Vec2 target() const { return g_; }
    bool straight() const { return mode_ == Mode::straight; }
    double length() const { return length_; }  ///< [units]

    /// The point at arc length `distance` [units] from the start, clamped to
    /// [0, length]: exactly start() at 0 and exactly target() at the length.
    Vec2 position_at(double distance) const;

    /// The Bezier parameter u in [0, 1] at arc length `distance` (straight
    /// paths: distance / length). Accurate to about 1e-13 in arc length.
    double parameter_at(double distance) const;

    /// The curve at Bezier parameter u in [0, 1] (not arc length).
    Vec2 point_at_parameter(double u) const { return p0_ + u * (u_ + u * h_); }

    /// Arc length from the start to Bezier parameter u in [0, 1] (closed form).
    double length_to_parameter(double u) const;

private:
    friend Path make_path(Vec2 from, Vec2 to, Side side, const MotionParams& params);
    friend Path straight_path(Vec2 from, Vec2 to);

    enum class Mode : unsigned char {
        straight,    ///< p0 + (s / L) (g - p0)
        closed,      ///< Bezier, closed-form arc length
        quadrature,  ///< Bezier with nearly constant speed: Gauss-Legendre arc length
    };
    static constexpr int table_segments = 16;

    struct Eval {
        double length;  // arc length to u [units]
        double speed;   // |dB/du| at u [units]
    };
    Eval eval(double u) const;
    double solve_parameter(double distance, double lo, double hi, double guess, bool full) const;
    void build_table();

    Vec2 p0_ = Vec2::Zero();
    Vec2 c_ = Vec2::Zero();
    Vec2 g_ = Vec2::Zero();
    // B(u) = p0 + u (u_ + u h_), B'(u) = u_ + 2 u h_ = u_ + w u, w = 2 h_.
    Vec2 u_ = Vec2::Zero();
    Vec2 h_ = Vec2::Zero();
    Mode mode_ = Mode::straight;
    double length_ = 0;
    // Closed form: |B'(u)| = wn_ sqrt((u - us_)^2 + k2_), us_ the parameter of
    // least speed; L(u) = wn_ (G(u - us_) - g0_), G(x) = (x S + k^2 asinh(x / k)) / 2.
    double wn_ = 0;
    double us_ = 0;
    double k_ = 0;
    double k2_ = 0;
    double g0_ = 0;
    double tol_ = 0;     // arc-length tolerance of the inversion [units]
    double inv_ds_ = 0;  // table_segments / length
    // u at arc lengths j L / table_segments and du/ds there (cubic Hermite guess).
    std::array<double, table_segments + 1> table_u_{};
    std::array<double, table_segments + 1> table_dudl_{};
};

/// docs/model.md §2.3: the human's path from `from` to `to`, veering first to `side`
/// (side_left, side_right; side_none = straight). Straight too when b = 0 or
/// from == to. Throws ParameterError for a bad side, bad params or a
/// non-finite point.
Path make_path(Vec2 from, Vec2 to, Side side, const MotionParams& params = {});

/// docs/model.md §2.2: the robot's straight path.
Path straight_path(Vec2 from, Vec2 to);

inline double length(const Path& path) { return path.length(); }
inline Vec2 position_at(const Path& path, double distance) { return path.position_at(distance); }

/// Time to traverse the path at `speed` [units/s]: length / speed [s].
inline double arrival_time(const Path& path, double speed) { return path.length() / speed; }

/// Where an agent moving at `speed` [units/s] is `elapsed` [s] after starting
/// the path (at the target from arrival_time on).
inline Vec2 position_after(const Path& path, double speed, double elapsed) {
    return path.position_at(speed * elapsed);
}

/// An observed or sampled position at a time.
struct TrajectoryPoint {
    double t = 0;             // [s]
    Vec2 pos = Vec2::Zero();  // [units]
};
using Trajectory = std::vector<TrajectoryPoint>;

/// The path sampled every dt [s] at `speed` (docs/model.md §2.5) from t = 0 (the start) to the
/// exact arrival: rows at t = k dt while k dt < T - 1e-9 dt, then a last row at
/// T = arrival_time exactly, at the target exactly (a zero-length path gives
/// the one row t = 0). Throws ParameterError for a non-positive or non-finite
/// speed or dt, or when that would be more than 10^7 rows.
Trajectory sample_path(const Path& path, double speed, double dt);

// ---------------------------------------------------------------------------
// Inline definitions: the per-step query.

inline Path::Eval Path::eval(double u) const {
    if (mode_ == Mode::closed) {
        const double x = u - us_;
        const double s = std::sqrt(x * x + k2_);
        // k^2 asinh(x/k) -> 0 as k -> 0 (collinear control point); below
        // k = 1e-12 |x| it is under 1e-22 x^2, so drop it rather than risk 0 * inf.
        const double tail = k_ > 1e-12 * std::abs(x) ? k2_ * std::asinh(x / k_) : 0.0;
        return {wn_ * (0.5 * (x * s + tail) - g0_), wn_ * s};
    }
    // Gauss-Legendre, 8 nodes on [0, u]: exact to rounding when the speed is
    // nearly constant (|w| < 1e-2 |u_|), where the closed form cancels.
    static constexpr std::array<double, 4> x = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                                0.9602898564975363};
    static constexpr std::array<double, 4> w = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                                0.1012285362903763};
    const Vec2 wv = 2.0 * h_;
    double sum = 0;
    for (std::size_t i = 0; i < 4; ++i) {
        const double lo = 0.5 * u * (1.0 - x[i]);
        const double hi = 0.5 * u * (1.0 + x[i]);
        sum += w[i] * ((u_ + wv * lo).norm() + (u_ + wv * hi).norm());
    }
    return {0.5 * u * sum, (u_ + wv * u).norm()};
}

inline double Path::solve_parameter(double distance, double lo, double hi, double guess, bool full) const {
    // Safeguarded Newton on L(u) - distance inside the bracket [lo, hi].
    double u = guess;
    for (int iter = 0; iter < 100; ++iter) {
        const Eval e = eval(u);
        const double f = e.length - distance;
        if (std::abs(f) <= tol_) return u;
        if (f < 0)
            lo = u;
        else
            hi = u;
        const double step = f / e.speed;
        double next = u - step;
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        // Newton's next error in arc length is at most |L''| step^2 / 2 with
        // |L''| = |dspeed/du| <= wn_: when that is below tol, take the step
        // without evaluating again.
        else if (!full && 0.5 * wn_ * step * step <= 0.25 * tol_)
            return next;
        if (hi - lo <= 1e-16) return next;
        u = next;
    }
    return u;
}

inline double Path::parameter_at(double distance) const {
    if (!(distance > 0)) return 0.0;  // also NaN
    if (distance >= length_) return 1.0;
    if (mode_ == Mode::straight) return distance / length_;
    const double q = distance * inv_ds_;
    const int j = std::min(static_cast<int>(q), table_segments - 1);
    const auto uj = static_cast<std::size_t>(j);
    const double lo = table_u_[uj];
    const double hi = table_u_[uj + 1];
    // Cubic Hermite guess from the table's u and du/ds, safeguarded to the bracket.
    const double h = length_ / table_segments;
    const double x = q - j;
    const double x2 = x * x;
    const double x3 = x2 * x;
    double guess = (2 * x3 - 3 * x2 + 1) * lo + (x3 - 2 * x2 + x) * h * table_dudl_[uj] + (-2 * x3 + 3 * x2) * hi +
                   (x3 - x2) * h * table_dudl_[uj + 1];
    if (!(guess > lo && guess < hi)) guess = lo + x * (hi - lo);
    return solve_parameter(distance, lo, hi, guess, false);
}

inline Vec2 Path::position_at(double distance) const {
    if (!(distance > 0)) return p0_;
    if (distance >= length_) return g_;
    if (mode_ == Mode::straight) return p0_ + (distance / length_) * (g_ - p0_);
    return point_at_parameter(parameter_at(distance));
}

inline double Path::length_to_parameter(double u) const {
    if (!(u > 0)) return 0.0;
    if (u >= 1) return length_;
    if (mode_ == Mode::straight) return u * length_;
    return eval(u).length;
}

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/motion_inl.hpp"
#endif
