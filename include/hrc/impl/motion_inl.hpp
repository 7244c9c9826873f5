#pragma once
// Path construction and sampling (docs/model.md §2); the per-step query is inline
// in hrc/motion.hpp.

#include "hrc/motion.hpp"

#include "hrc/error.hpp"
#include "hrc/impl/util.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace hrc {
namespace detail {

HRC_INLINE void require_finite(const Vec2& p, const char* what) {
    if (!detail::finite(p))
        throw ParameterError(std::string("motion: ") + what + " (" + number(p.x()) + ", " +
                             number(p.y()) + ") is not finite");
}

}  // namespace detail

HRC_INLINE void validate(const MotionParams& params) {
    if (!(std::isfinite(params.a) && params.a >= 0 && params.a <= 1))
        throw ParameterError("motion parameter a = " + number(params.a) + " must be in [0, 1]");
    if (!(std::isfinite(params.b) && params.b >= 0))
        throw ParameterError("motion parameter b = " + number(params.b) + " must be a finite number >= 0");
}

HRC_INLINE Path straight_path(Vec2 from, Vec2 to) {
    detail::require_finite(from, "start");
    detail::require_finite(to, "target");
    Path p;
    p.p0_ = from;
    p.g_ = to;
    p.c_ = 0.5 * (from + to);
    p.u_ = to - from;  // B(u) = p0 + u (g - p0)
    p.h_ = Vec2::Zero();
    p.mode_ = Path::Mode::straight;
    p.length_ = (to - from).norm();
    return p;
}

namespace detail {
inline constexpr std::array<EnumName<Side>, 3> side_names = {
    {{Side::left, "left"}, {Side::right, "right"}, {Side::none, "none"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(Side side) { return detail::enum_name(detail::side_names, side); }

HRC_INLINE Side parse_side(std::string_view text) { return detail::parse_enum(detail::side_names, text, "side"); }

HRC_INLINE Path make_path(Vec2 from, Vec2 to, Side side, const MotionParams& params) {
    validate(params);
    if (side != Side::left && side != Side::right && side != Side::none)  // a value cast from a bad int
        throw ParameterError("motion: side " + std::to_string(static_cast<int>(side)) +
                             " must be +1 (left), -1 (right) or 0 (none)");
    Path straight = straight_path(from, to);
    const Vec2 d = to - from;
    const double dist = d.norm();
    if (side == side_none || params.b == 0 || !(dist > 0)) return straight;

    // docs/model.md §2.3: c = p0 + a (g - p0) + s b |g - p0| n, n = (-d.y, d.x) / |d|.
    const Vec2 n(-d.y() / dist, d.x() / dist);
    Path p = straight;
    p.c_ = from + params.a * d + (static_cast<int>(side) * params.b * dist) * n;
    p.u_ = 2.0 * (p.c_ - from);
    p.h_ = from - 2.0 * p.c_ + to;
    const Vec2 w = 2.0 * p.h_;
    p.wn_ = w.norm();
    const double un = p.u_.norm();
    constexpr double eps = std::numeric_limits<double>::epsilon();
    if (p.wn_ >= 1e-2 * un && p.wn_ > 0) {
        // |u_ + w u|^2 = wn^2 ((u - us)^2 + k^2).
        p.mode_ = Path::Mode::closed;
        const double wn2 = p.wn_ * p.wn_;
        p.us_ = -p.u_.dot(w) / wn2;
        p.k_ = std::abs(p.u_.x() * w.y() - p.u_.y() * w.x()) / wn2;
        p.k2_ = p.k_ * p.k_;
        p.g0_ = 0;
        const double g_start = p.eval(0.0).length / p.wn_;  // = G(-us) while g0_ = 0
        const double g_end = p.eval(1.0).length / p.wn_;
        p.g0_ = g_start;
        p.length_ = p.wn_ * (g_end - g_start);
        // The closed form's rounding noise, times a margin, floors the tolerance.
        p.tol_ = std::max(1e-13 * p.length_, 64 * eps * p.wn_ * (std::abs(g_start) + std::abs(g_end)));
    } else {
        p.mode_ = Path::Mode::quadrature;
        p.length_ = p.eval(1.0).length;
        p.tol_ = 1e-13 * p.length_;
    }
    if (!(p.length_ > 0) || !std::isfinite(p.length_)) return straight;
    p.build_table();
    return p;
}

HRC_INLINE void Path::build_table() {
    inv_ds_ = table_segments / length_;
    const double ds = length_ / table_segments;
    table_u_.front() = 0.0;
    table_u_.back() = 1.0;
    for (int j = 1; j < table_segments; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        const double lo = table_u_[uj - 1];
        double guess = lo + ds / eval(lo).speed;
        if (!(guess > lo && guess < 1.0)) guess = 0.5 * (lo + 1.0);
        table_u_[uj] = solve_parameter(j * ds, lo, 1.0, guess, true);
    }
    for (std::size_t j = 0; j <= static_cast<std::size_t>(table_segments); ++j)
        table_dudl_[j] = 1.0 / eval(table_u_[j]).speed;  // inf at a cusp: the guess falls back to linear
}

HRC_INLINE Trajectory sample_path(const Path& path, double speed, double dt) {
    if (!(std::isfinite(speed) && speed > 0))
        throw ParameterError("sample_path: speed " + number(speed) + " must be a finite number > 0");
    if (!(std::isfinite(dt) && dt > 0))
        throw ParameterError("sample_path: dt " + number(dt) + " must be a finite number > 0");
    const double arrival = arrival_time(path, speed);
    const double last = arrival - 1e-9 * dt;  // samples closer than this to the arrival are dropped
    constexpr double max_rows = 1e7;
    if (arrival / dt > max_rows)
        throw ParameterError("sample_path: dt " + number(dt) +
                             " gives more than 10^7 rows for an arrival time of " + number(arrival) + " s");
    Trajectory out;
    out.reserve(static_cast<std::size_t>(arrival / dt) + 2);
    out.push_back({0.0, path.start()});
    if (arrival == 0) return out;
    for (long k = 1;; ++k) {
        const double t = static_cast<double>(k) * dt;
        if (!(t < last)) break;
        out.push_back({t, position_after(path, speed, t)});
    }
    out.push_back({arrival, path.target()});
    return out;
}

}  // namespace hrc
