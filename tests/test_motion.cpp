// Motion (docs/model.md §2): straight and Bezier paths at constant speed by arc
// length, checked against independent numerical integration of the curve.

#include "hrc/error.hpp"
#include "hrc/motion.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <type_traits>

using namespace hrc;

namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// The Bezier curve straight from its definition, not from the Path internals.
Vec2 bezier(const Vec2& p0, const Vec2& c, const Vec2& g, double u) {
    return (1 - u) * (1 - u) * p0 + 2 * (1 - u) * u * c + u * u * g;
}
double bezier_speed(const Vec2& p0, const Vec2& c, const Vec2& g, double u) {
    return (2 * (1 - u) * (c - p0) + 2 * u * (g - c)).norm();
}

// Composite Simpson on [0, u] with n (even) intervals, Kahan-summed so that
// rounding stays near 1e-16 relative: the reference length.
double simpson_length(const Vec2& p0, const Vec2& c, const Vec2& g, double u, int n = 20000) {
    const double h = u / n;
    double sum = bezier_speed(p0, c, g, 0) + bezier_speed(p0, c, g, u);
    double carry = 0;
    for (int i = 1; i < n; ++i) {
        const double term = (i % 2 ? 4 : 2) * bezier_speed(p0, c, g, i * h) - carry;
        const double next = sum + term;
        carry = (next - sum) - term;
        sum = next;
    }
    return sum * h / 3;
}

// The point at arc length s by bisection on the Simpson length: an
// independent reference for position_at.
Vec2 reference_position(const Vec2& p0, const Vec2& c, const Vec2& g, double s) {
    double lo = 0, hi = 1;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (simpson_length(p0, c, g, mid, 2000) < s ? lo : hi) = mid;
    }
    return bezier(p0, c, g, 0.5 * (lo + hi));
}

struct RandomPath {
    Vec2 from, to;
    Side side;
    MotionParams params;
};

RandomPath random_path(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> coord(0.0, 10.0), unit(0.0, 1.0);
    RandomPath r;
    r.from = Vec2(coord(rng), coord(rng));
    r.to = Vec2(coord(rng), coord(rng));
    r.side = unit(rng) < 0.5 ? side_left : side_right;
    r.params.a = unit(rng);
    r.params.b = unit(rng);
    return r;
}

}  // namespace

TEST_CASE("straight paths are segments at constant speed", "[motion]") {
    const Path p = straight_path(Vec2(1, 2), Vec2(4, 6));
    CHECK(p.straight());
    CHECK(length(p) == 5.0);
    CHECK(position_at(p, 0) == Vec2(1, 2));
    CHECK(position_at(p, -1) == Vec2(1, 2));
    CHECK(position_at(p, 5) == Vec2(4, 6));
    CHECK(position_at(p, 7) == Vec2(4, 6));
    CHECK((position_at(p, 2.5) - Vec2(2.5, 4)).norm() < 1e-15);
    CHECK(arrival_time(p, 2.0) == 2.5);
    CHECK((position_after(p, 2.0, 1.0) - Vec2(2.2, 3.6)).norm() < 1e-15);
}

TEST_CASE("make_path is straight when b = 0, side none or start == target", "[motion]") {
    const Vec2 a(1, 1), b(7, 3);
    CHECK(make_path(a, b, side_left, {0.25, 0.0}).straight());
    CHECK(make_path(a, b, side_none).straight());
    CHECK(!make_path(a, b, side_left).straight());
    const Path zero = make_path(a, a, side_left);
    CHECK(zero.straight());
    CHECK(length(zero) == 0);
    CHECK(position_at(zero, 1.0) == a);
    const Path s = make_path(a, b, side_right, {0.6, 0.0});
    CHECK(length(s) == Approx((b - a).norm()).epsilon(1e-15));
    CHECK((position_at(s, 1.0) - (a + (b - a).normalized())).norm() < 1e-14);
}

TEST_CASE("the control point follows docs/model.md §2.3 and the left normal", "[motion]") {
    // From (0,0) to (4,0): n = (0, 1); c = (0,0) + 0.25 (4,0) + s 0.35 * 4 (0,1).
    const Path left = make_path(Vec2(0, 0), Vec2(4, 0), side_left);
    CHECK((left.control() - Vec2(1.0, 1.4)).norm() < 1e-15);
    const Path right = make_path(Vec2(0, 0), Vec2(4, 0), side_right);
    CHECK((right.control() - Vec2(1.0, -1.4)).norm() < 1e-15);
    // From (0,0) to (0,2): d = (0,2), n = (-1, 0).
    const Path up = make_path(Vec2(0, 0), Vec2(0, 2), side_left, {0.5, 0.5});
    CHECK((up.control() - Vec2(-1.0, 1.0)).norm() < 1e-15);
}

TEST_CASE("Bezier paths veer to their side first and end exactly on the target", "[motion]") {
    std::mt19937_64 rng(hrc::test::property_seed);
    for (int i = 0; i < hrc::test::property_cases; ++i) {
        const RandomPath r = random_path(rng);
        if (r.params.b < 1e-3 || (r.to - r.from).norm() < 1e-3) continue;
        const Path p = make_path(r.from, r.to, r.side, r.params);
        const Vec2 d = r.to - r.from;
        INFO("case " << i << " side " << to_string(r.side) << " a " << r.params.a << " b " << r.params.b);
        CHECK(position_at(p, 0) == r.from);
        CHECK(position_at(p, length(p)) == r.to);
        CHECK(position_at(p, length(p) + 1) == r.to);
        // Early on the path is on its side of the line: sign of cross(d, p - p0).
        for (double frac : {1e-3, 0.05, 0.2}) CHECK(static_cast<int>(r.side) * cross(d, position_at(p, frac * length(p)) - r.from) > 0);
        // And the curve is at least as long as the chord.
        CHECK(length(p) >= d.norm() * (1 - 1e-14));
    }
}

TEST_CASE("left and right paths mirror each other", "[motion]") {
    const Vec2 a(2, 3), b(8, 5);
    const Path l = make_path(a, b, side_left);
    const Path r = make_path(a, b, side_right);
    CHECK(length(l) == Approx(length(r)).epsilon(1e-14));
    const Vec2 e = (b - a).normalized();
    for (double s = 0; s < length(l); s += 0.1) {
        const Vec2 pl = position_at(l, s) - a, pr = position_at(r, s) - a;
        CHECK(pl.dot(e) == Approx(pr.dot(e)).margin(1e-12));
        CHECK(cross(e, pl) == Approx(-cross(e, pr)).margin(1e-12));
    }
}

TEST_CASE("Bezier length matches numerical integration", "[motion]") {
    std::mt19937_64 rng(hrc::test::property_seed + 1);
    const int cases = std::max(1, hrc::test::property_cases / 5);
    for (int i = 0; i < cases; ++i) {
        const RandomPath r = random_path(rng);
        const Path p = make_path(r.from, r.to, r.side, r.params);
        INFO("case " << i << " a " << r.params.a << " b " << r.params.b);
        const double ref = simpson_length(r.from, p.control(), r.to, 1.0);
        CHECK(length(p) == Approx(ref).epsilon(1e-12).margin(1e-12));
        for (double u : {0.1, 0.37, 0.5, 0.9})
            CHECK(p.length_to_parameter(u) == Approx(simpson_length(r.from, p.control(), r.to, u)).margin(1e-11));
    }
    // The default shape from (0,0) to (10,0), numbers from a 10^6-interval Simpson rule.
    const Path p = make_path(Vec2(0, 0), Vec2(10, 0), side_left);
    CHECK(length(p) == Approx(simpson_length(Vec2(0, 0), p.control(), Vec2(10, 0), 1.0, 1000000)).epsilon(1e-14));
}

TEST_CASE("near-collinear and cusp shapes keep the length accurate", "[motion]") {
    // a = 0.5 and tiny b: speed almost constant, where the closed form cancels.
    for (double b : {1e-12, 1e-9, 1e-6, 1e-4, 1e-2}) {
        const Path p = make_path(Vec2(1, 1), Vec2(9, 5), side_left, {0.5, b});
        INFO("b " << b);
        CHECK(length(p) == Approx(simpson_length(Vec2(1, 1), p.control(), Vec2(9, 5), 1.0)).epsilon(1e-13));
        CHECK((position_at(p, 0.5 * length(p)) - bezier(Vec2(1, 1), p.control(), Vec2(9, 5), 0.5)).norm() < 1e-10);
    }
    // a = 0 or 1 with tiny b: the speed almost vanishes at an end.
    for (double a : {0.0, 1.0}) {
        for (double b : {1e-9, 1e-4}) {
            const Path p = make_path(Vec2(0, 0), Vec2(3, 4), side_right, {a, b});
            INFO("a " << a << " b " << b);
            CHECK(length(p) == Approx(simpson_length(Vec2(0, 0), p.control(), Vec2(3, 4), 1.0)).epsilon(1e-9));
            for (double frac : {1e-6, 0.01, 0.5, 0.99, 1 - 1e-6}) {
                const double s = frac * length(p);
                CHECK(p.length_to_parameter(p.parameter_at(s)) == Approx(s).margin(1e-10));
            }
        }
    }
}

TEST_CASE("position_at inverts the arc length", "[motion]") {
    std::mt19937_64 rng(hrc::test::property_seed + 2);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i < hrc::test::property_cases; ++i) {
        const RandomPath r = random_path(rng);
        const Path p = make_path(r.from, r.to, r.side, r.params);
        INFO("case " << i << " a " << r.params.a << " b " << r.params.b);
        for (int j = 0; j < 20; ++j) {
            const double s = unit(rng) * length(p);
            const double u = p.parameter_at(s);
            CHECK(p.length_to_parameter(u) == Approx(s).margin(1e-10));
            CHECK((position_at(p, s) - p.point_at_parameter(u)).norm() == 0);
        }
    }
    // Against bisection on an independently integrated length.
    const Path p = make_path(Vec2(1, 8), Vec2(9, 2), side_right);
    for (double s : {0.3, 2.0, 5.5, 9.0}) CHECK((position_at(p, s) - reference_position(Vec2(1, 8), p.control(), Vec2(9, 2), s)).norm() < 1e-9);
}

TEST_CASE("small steps of position_at add up to the length", "[motion]") {
    const Path p = make_path(Vec2(1, 1), Vec2(9, 7), side_left);
    const int n = 20000;
    const double ds = length(p) / n;
    double travelled = 0;
    Vec2 prev = position_at(p, 0);
    for (int i = 1; i <= n; ++i) {
        const Vec2 next = position_at(p, i * ds);
        const double chord = (next - prev).norm();
        CHECK(chord <= ds + 1e-11);  // constant speed: each step covers ds of arc
        CHECK(chord >= ds * (1 - 1e-6));
        travelled += chord;
        prev = next;
    }
    CHECK(travelled == Approx(length(p)).epsilon(1e-8));
}

TEST_CASE("sample_path ends at the exact arrival whatever dt", "[motion]") {
    const Path p = make_path(Vec2(0, 0), Vec2(6, 2), side_left);
    const double speed = 1.3;
    for (double dt : {0.05, 0.013, 0.1, 0.5, 100.0}) {
        const Trajectory tr = sample_path(p, speed, dt);
        INFO("dt " << dt);
        REQUIRE(tr.size() >= 2);
        CHECK(tr.front().t == 0);
        CHECK(tr.front().pos == Vec2(0, 0));
        CHECK(tr.back().t == length(p) / speed);
        CHECK(tr.back().t == arrival_time(p, speed));
        CHECK(tr.back().pos == Vec2(6, 2));
        for (std::size_t k = 1; k + 1 < tr.size(); ++k) {
            CHECK(tr[k].t == static_cast<double>(k) * dt);
            CHECK((tr[k].pos - position_at(p, speed * tr[k].t)).norm() == 0);
        }
        for (std::size_t k = 1; k < tr.size(); ++k) CHECK(tr[k].t > tr[k - 1].t);
    }
    // A straight path of length 5 at speed 1 and dt 0.05: k dt reaches 5 exactly, once.
    const Trajectory st = sample_path(straight_path(Vec2(0, 0), Vec2(3, 4)), 1.0, 0.05);
    CHECK(st.size() == 101);
    CHECK(st.back().t == 5.0);
    // A zero-length path: the start alone.
    CHECK(sample_path(straight_path(Vec2(1, 1), Vec2(1, 1)), 1.0, 0.05).size() == 1);
}

TEST_CASE("motion parameters and inputs are validated", "[motion]") {
    using Catch::Matchers::Contains;
    const Vec2 a(0, 0), b(1, 1);
    CHECK_THROWS_WITH(make_path(a, b, side_left, {-0.1, 0.35}), Contains("parameter a"));
    CHECK_THROWS_WITH(make_path(a, b, side_left, {1.5, 0.35}), Contains("parameter a"));
    CHECK_THROWS_WITH(make_path(a, b, side_left, {NAN, 0.35}), Contains("parameter a"));
    CHECK_THROWS_WITH(make_path(a, b, side_left, {0.25, -1}), Contains("parameter b"));
    CHECK_THROWS_WITH(make_path(a, b, side_left, {0.25, INFINITY}), Contains("parameter b"));
    CHECK_THROWS_AS(make_path(a, b, static_cast<Side>(2)), ParameterError);
    CHECK_THROWS_WITH(make_path(Vec2(NAN, 0), b, side_left), Contains("start"));
    CHECK_THROWS_WITH(straight_path(a, Vec2(0, INFINITY)), Contains("target"));
    CHECK_THROWS_WITH(sample_path(straight_path(a, b), 0.0, 0.05), Contains("speed"));
    CHECK_THROWS_WITH(sample_path(straight_path(a, b), 1.0, -0.05), Contains("dt"));
    CHECK_THROWS_WITH(sample_path(straight_path(a, b), 1.0, 1e-12), Contains("10^7"));
}

TEST_CASE("motion: the path side is its own type", "[motion]") {
    static_assert(!std::is_convertible_v<int, Side>, "an int is not a side");
    static_assert(!std::is_convertible_v<Side, int>, "a side is not an int");
    CHECK(to_string(Side::left) == "left");
    CHECK(to_string(Side::right) == "right");
    CHECK(to_string(Side::none) == "none");
    CHECK_THROWS_AS(make_path(Vec2(0, 0), Vec2(1, 0), static_cast<Side>(2)), ParameterError);
}
