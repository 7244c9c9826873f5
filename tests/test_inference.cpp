// Goal inference (docs/model.md §4): posterior properties, a hand-computed case,
// and the trajectory CSV formats of `hrc infer` and `hrc trajectory`.

#include "hrc/error.hpp"
#include "hrc/inference.hpp"
#include "hrc/motion.hpp"
#include "hrc/io/trajectory_csv.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>

using namespace hrc;
using Catch::Matchers::Contains;

namespace {

double sum(std::span<const double> p) { return std::accumulate(p.begin(), p.end(), 0.0); }

void check_distribution(const GoalInference& b) {
    const auto p = b.posterior();
    REQUIRE(static_cast<int>(p.size()) == b.size());
    for (int g = 0; g < b.size(); ++g) {
        CHECK(p[static_cast<std::size_t>(g)] >= 0);
        if (!b.active(g)) CHECK(p[static_cast<std::size_t>(g)] == 0);
    }
    if (b.active_count() > 0) CHECK(sum(p) == Approx(1.0).margin(1e-12));
}

/// Six goals on a circle of radius 4 around (5, 5), 60 degrees apart.
std::vector<Vec2> ring_goals(int n = 6) {
    std::vector<Vec2> goals;
    for (int i = 0; i < n; ++i) {
        const double a = 2 * std::numbers::pi * i / n + 0.3;
        goals.emplace_back(5 + 4 * std::cos(a), 5 + 4 * std::sin(a));
    }
    return goals;
}

std::vector<Vec2> random_goals(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> coord(0.0, 10.0);
    std::vector<Vec2> goals;
    for (int i = 0; i < n; ++i) goals.emplace_back(coord(rng), coord(rng));
    return goals;
}

}  // namespace

TEST_CASE("inference parameters are validated by name", "[inference]") {
    const std::vector<Vec2> goals = {Vec2(1, 1), Vec2(2, 2)};
    const auto with = [&](auto edit) {
        InferenceParams p;
        edit(p);
        return GoalInference(goals, p);
    };
    CHECK_THROWS_WITH(with([](auto& p) { p.beta = -1; }), Contains("beta"));
    CHECK_THROWS_WITH(with([](auto& p) { p.beta = INFINITY; }), Contains("beta"));
    CHECK_THROWS_WITH(with([](auto& p) { p.gamma = 1; }), Contains("gamma"));
    CHECK_THROWS_WITH(with([](auto& p) { p.gamma = 0; }), Contains("gamma"));
    CHECK_THROWS_WITH(with([](auto& p) { p.gamma = NAN; }), Contains("gamma"));
    CHECK_THROWS_WITH(with([](auto& p) { p.utility = NAN; }), Contains("utility"));
    CHECK_THROWS_WITH(with([](auto& p) { p.cost = INFINITY; }), Contains("cost"));
    CHECK_THROWS_WITH(with([](auto& p) { p.headings = 2; }), Contains("headings"));
    CHECK_NOTHROW(with([](auto& p) { p.beta = 0; }));
    CHECK_NOTHROW(with([](auto& p) { p.headings = 3; }));
    CHECK_THROWS_AS(GoalInference({Vec2(NAN, 0)}), ParameterError);
    GoalInference b(goals);
    CHECK_THROWS_AS(b.observe(Vec2(0, 0), Vec2(INFINITY, 0)), ParameterError);
    CHECK_THROWS_AS(b.remove(2), ParameterError);
    CHECK_THROWS_AS(b.active(-1), ParameterError);
}

TEST_CASE("goal_value follows docs/model.md §4.1", "[inference]") {
    const InferenceParams p;
    CHECK(goal_value(0, p) == Approx(11.0).epsilon(1e-15));  // gamma^0 U - c (gamma - 1) / (1 - gamma) = U + c
    // d = 2: 0.81 * 10 - (0.9 - 0.81) / 0.1 = 8.1 - 0.9 = 7.2.
    CHECK(goal_value(2, p) == Approx(7.2).epsilon(1e-14));
}

TEST_CASE("a hand-computed two-goal, two-step case", "[inference]") {
    // beta = 1, gamma = 0.9, U = 10, c = 1, K = 4 headings (0, 90, 180, 270 deg).
    // Goals g0 = (2, 0), g1 = (0, 2); the human goes (0,0) -> (0.5,0.1) -> (1,0.3).
    // With V(g, h) = 0.9^d * 10 - (0.9 - 0.9^d) / 0.1, d = |g - h|, step 1
    // (r = sqrt(0.26)) gives log P = V(g, h1) - log sum_i exp(V(g, h0 + r e_i)):
    //   g0: -0.670314485066287, g1: -1.4802405807329766,
    // so P(g0) = 0.5 e^-0.6703 / (0.5 e^-0.6703 + 0.5 e^-1.4802) = 0.6920937555127517.
    // Step 2 (r = sqrt(0.29)): log P = -0.7193061268639198 (g0), -1.5645752847921788 (g1),
    // P(g0) = 0.8395919681543574, P(g1) = 0.16040803184564245.
    // (Computed with a few lines of Python's math module, independently of hrc.)
    InferenceParams params;
    params.headings = 4;
    GoalInference b({Vec2(2, 0), Vec2(0, 2)}, params);
    CHECK(b.log_likelihood(0, Vec2(0, 0), Vec2(0.5, 0.1)) == Approx(-0.670314485066287).epsilon(1e-13));
    CHECK(b.log_likelihood(1, Vec2(0, 0), Vec2(0.5, 0.1)) == Approx(-1.4802405807329766).epsilon(1e-13));
    CHECK(b.log_likelihood(0, Vec2(0.5, 0.1), Vec2(1, 0.3)) == Approx(-0.7193061268639198).epsilon(1e-13));
    CHECK(b.log_likelihood(1, Vec2(0.5, 0.1), Vec2(1, 0.3)) == Approx(-1.5645752847921788).epsilon(1e-13));
    b.observe(Vec2(0, 0), Vec2(0.5, 0.1));
    CHECK(b.posterior()[0] == Approx(0.6920937555127517).epsilon(1e-13));
    CHECK(b.posterior()[1] == Approx(0.3079062444872484).epsilon(1e-13));
    CHECK(b.map_goal() == 0);
    b.observe(Vec2(0.5, 0.1), Vec2(1, 0.3));
    CHECK(b.posterior()[0] == Approx(0.8395919681543574).epsilon(1e-13));
    CHECK(b.posterior()[1] == Approx(0.16040803184564245).epsilon(1e-13));
    CHECK(b.log_posterior()[1] == Approx(std::log(0.16040803184564245)).epsilon(1e-13));
}

TEST_CASE("the K alternative steps of the likelihood sum to one", "[inference]") {
    GoalInference b(ring_goals(), InferenceParams{.beta = 2.0, .gamma = 0.8, .utility = 5, .cost = 2, .headings = 7});
    const Vec2 from(3, 4);
    for (double r : {0.05, 1.0, 6.0}) {
        for (int g = 0; g < b.size(); ++g) {
            double total = 0;
            for (int i = 0; i < 7; ++i) {
                const double th = 2 * std::numbers::pi * i / 7;
                total += std::exp(b.log_likelihood(g, from, from + r * Vec2(std::cos(th), std::sin(th))));
            }
            CHECK(total == Approx(1.0).epsilon(1e-12));
        }
    }
}

TEST_CASE("the update is Bayes' rule on the reference likelihood", "[inference]") {
    std::mt19937_64 rng(hrc::test::property_seed + 10);
    std::uniform_real_distribution<double> coord(0.0, 10.0), step(-0.5, 0.5);
    const int cases = std::max(1, hrc::test::property_cases / 10);
    for (int c = 0; c < cases; ++c) {
        GoalInference b(random_goals(rng, 1 + c % 8));
        Vec2 h(coord(rng), coord(rng));
        std::vector<double> expect(b.posterior().begin(), b.posterior().end());
        for (int k = 0; k < 30; ++k) {
            const Vec2 next = h + Vec2(step(rng), step(rng));
            double z = 0;
            for (int g = 0; g < b.size(); ++g) z += expect[g] *= std::exp(b.log_likelihood(g, h, next));
            for (auto& p : expect) p /= z;
            b.observe(h, next);
            h = next;
            for (int g = 0; g < b.size(); ++g) CHECK(b.posterior()[g] == Approx(expect[g]).epsilon(1e-10).margin(1e-300));
            check_distribution(b);
        }
    }
}

TEST_CASE("the posterior is a distribution over the active goals", "[inference]") {
    std::mt19937_64 rng(hrc::test::property_seed + 11);
    std::uniform_real_distribution<double> coord(0.0, 10.0), unit(0.0, 1.0);
    const int cases = std::max(1, hrc::test::property_cases / 10);
    // The MAP goal by brute force: the highest log posterior of an active goal, ties to the lowest index.
    const auto brute_map = [](const GoalInference& b) {
        int best = -1;
        for (int g = 0; g < b.size(); ++g)
            if (b.active(g) && (best < 0 || b.log_posterior()[g] > b.log_posterior()[best])) best = g;
        return best;
    };
    for (int c = 0; c < cases; ++c) {
        const int n = 1 + c % 12;
        GoalInference b(random_goals(rng, n), InferenceParams{.beta = 5 * unit(rng)});
        check_distribution(b);
        CHECK(b.map_goal() == brute_map(b));
        Vec2 h(coord(rng), coord(rng));
        for (int k = 0; k < 100; ++k) {
            // Mostly small steps, some large, some removals and restarts.
            const double u = unit(rng);
            if (u < 0.03 && b.active_count() > 0) b.remove(static_cast<int>(unit(rng) * n) % n);
            else if (u < 0.05) b.restart();
            REQUIRE(b.map_goal() == brute_map(b));
            const Vec2 next = unit(rng) < 0.1 ? Vec2(coord(rng), coord(rng)) : h + 0.1 * Vec2(unit(rng) - 0.5, unit(rng) - 0.5);
            b.observe(h, next);
            h = next;
            check_distribution(b);
            const int map = b.map_goal();
            REQUIRE(map == brute_map(b));
            if (b.active_count() == 0) {
                CHECK(map == -1);
            } else {
                REQUIRE(map >= 0);
                CHECK(b.active(map));
                for (int g = 0; g < n; ++g) CHECK(b.posterior()[map] >= b.posterior()[g]);
            }
        }
    }
}

TEST_CASE("beta = 0 keeps the belief uniform", "[inference]") {
    GoalInference b(ring_goals(5), InferenceParams{.beta = 0.0});
    Vec2 h(5, 5);
    for (int k = 0; k < 50; ++k) {
        const Vec2 next = h + Vec2(0.1, 0.03 * k);
        b.observe(h, next);
        h = next;
    }
    for (double p : b.posterior()) CHECK(p == Approx(0.2).epsilon(1e-15));
    CHECK(b.map_goal() == 0);  // an exact tie: the first goal
}

TEST_CASE("walking to a goal makes it the MAP well before arrival", "[inference]") {
    const auto goals = ring_goals();
    const Vec2 start(5, 5);
    for (int target = 0; target < 6; ++target) {
        for (Side side : {side_none, side_left, side_right}) {
            INFO("target " << target << " side " << to_string(side));
            GoalInference b(goals);
            const Path path = make_path(start, goals[target], side);
            const Trajectory tr = sample_path(path, 1.0, 0.05);
            double prev = b.posterior()[target];
            int first_map = -1;
            for (std::size_t k = 1; k < tr.size(); ++k) {
                b.observe(tr[k - 1].pos, tr[k].pos);
                const double p = b.posterior()[target];
                if (side == side_none) CHECK(p >= prev);  // a straight walk only ever adds evidence
                prev = p;
                if (b.map_goal() == target && first_map < 0) first_map = static_cast<int>(k);
                if (b.map_goal() != target) first_map = -1;
            }
            // MAP from 40% of the way on (a curved path first heads elsewhere), and near-certain at the end.
            REQUIRE(first_map > 0);
            CHECK(first_map < (side == side_none ? 0.1 : 0.4) * static_cast<double>(tr.size()));
            CHECK(b.posterior()[target] > (side == side_none ? 0.99 : 0.9));
        }
    }
}

TEST_CASE("mirror goals get equal probabilities", "[inference]") {
    // Goals mirrored in the line y = 5; the human walks along it.
    GoalInference b({Vec2(8, 2), Vec2(8, 8), Vec2(2, 3), Vec2(2, 7), Vec2(9, 5)});
    Vec2 h(1, 5);
    for (int k = 0; k < 60; ++k) {
        const Vec2 next = h + Vec2(0.1, 0);
        b.observe(h, next);
        h = next;
        const auto p = b.posterior();
        CHECK(p[0] == Approx(p[1]).epsilon(1e-13));
        CHECK(p[2] == Approx(p[3]).epsilon(1e-13));
    }
    CHECK(b.map_goal() == 4);
}

TEST_CASE("remove renormalises, restart and reset make the belief uniform", "[inference]") {
    GoalInference b(ring_goals(4));
    Vec2 h(5, 5);
    for (int k = 0; k < 10; ++k) {
        const Vec2 next = h + Vec2(0.1, 0.05);
        b.observe(h, next);
        h = next;
    }
    const std::vector<double> before(b.posterior().begin(), b.posterior().end());
    b.remove(1);
    CHECK(!b.active(1));
    CHECK(b.active_count() == 3);
    CHECK(b.posterior()[1] == 0);
    CHECK(std::isinf(b.log_posterior()[1]));
    for (int g : {0, 2, 3}) CHECK(b.posterior()[g] == Approx(before[g] / (1 - before[1])).epsilon(1e-13));
    b.remove(1);  // again: nothing
    CHECK(b.active_count() == 3);
    check_distribution(b);
    b.restart();
    for (int g : {0, 2, 3}) CHECK(b.posterior()[g] == Approx(1.0 / 3).epsilon(1e-15));
    CHECK(b.posterior()[1] == 0);
    CHECK(b.map_goal() == 0);
    b.remove(0);
    CHECK(b.map_goal() == 2);  // the uniform tie goes to the first active goal in layout order
    b.remove(2);
    b.remove(3);
    CHECK(b.map_goal() == -1);
    for (double p : b.posterior()) CHECK(p == 0);
    b.observe(Vec2(0, 0), Vec2(1, 1));  // nothing to update
    CHECK(b.map_goal() == -1);
    b.reset();
    CHECK(b.active_count() == 4);
    for (double p : b.posterior()) CHECK(p == 0.25);
}

TEST_CASE("a step of length zero leaves the belief unchanged", "[inference]") {
    GoalInference b(ring_goals());
    b.observe(Vec2(5, 5), Vec2(5.2, 5.1));
    const std::vector<double> before(b.posterior().begin(), b.posterior().end());
    const std::vector<double> log_before(b.log_posterior().begin(), b.log_posterior().end());
    b.observe(Vec2(5.2, 5.1), Vec2(5.2, 5.1));
    for (std::size_t g = 0; g < before.size(); ++g) {
        CHECK(b.posterior()[g] == before[g]);
        CHECK(b.log_posterior()[g] == log_before[g]);
    }
    CHECK(b.log_likelihood(0, Vec2(1, 1), Vec2(1, 1)) == 0);
}

TEST_CASE("infer_trajectory gives one row per position, the prior first", "[inference]") {
    const auto goals = ring_goals(3);
    const std::vector<Vec2> pos = {Vec2(5, 5), Vec2(5.1, 5), Vec2(5.2, 5.05)};
    const BeliefTrace tr = infer_trajectory(goals, pos);
    REQUIRE(tr.steps() == 3);
    CHECK(tr.goals == 3);
    for (double p : tr.row(0)) CHECK(p == Approx(1.0 / 3));
    GoalInference b(goals);
    b.observe(pos[0], pos[1]);
    b.observe(pos[1], pos[2]);
    for (int g = 0; g < 3; ++g) CHECK(tr.row(2)[g] == b.posterior()[g]);
    CHECK(tr.map[2] == b.map_goal());
}

TEST_CASE("trajectory CSV reads what it writes, exactly", "[inference][csv]") {
    std::mt19937_64 rng(hrc::test::property_seed + 12);
    std::uniform_real_distribution<double> coord(-1e3, 1e3);
    Trajectory tr;
    for (int k = 0; k < 200; ++k) tr.push_back({k * 0.05, Vec2(coord(rng), coord(rng) * 1e-7)});
    std::ostringstream out;
    write_trajectory_csv(out, tr);
    std::istringstream in(out.str());
    const Trajectory back = parse_trajectory_csv(in, "mem");
    REQUIRE(back.size() == tr.size());
    for (std::size_t k = 0; k < tr.size(); ++k) {
        CHECK(back[k].t == tr[k].t);
        CHECK(back[k].pos == tr[k].pos);
    }
    CHECK(format_number(0.1) == "0.1");
    CHECK(format_number(-0.0) == "0");
    CHECK(format_number(5) == "5");
}

TEST_CASE("trajectory CSV accepts reordered and extra columns, CRLF, blank lines", "[inference][csv]") {
    std::istringstream in("\xEF\xBB\xBFstep, y ,x,t\r\n0,2,1,0\r\n\r\n1,+2.5,1.5e0,0.05\r\n");
    const Trajectory tr = parse_trajectory_csv(in, "mem");
    REQUIRE(tr.size() == 2);
    CHECK(tr[1].t == 0.05);
    CHECK(tr[1].pos == Vec2(1.5, 2.5));
}

TEST_CASE("bad trajectory CSV names the source and the line", "[inference][csv]") {
    const auto parse = [](const std::string& text) {
        std::istringstream in(text);
        return parse_trajectory_csv(in, "walk.csv");
    };
    CHECK_THROWS_AS(parse(""), InputError);
    CHECK_THROWS_WITH(parse(""), Contains("walk.csv") && Contains("empty"));
    CHECK_THROWS_WITH(parse("t,x\n0,1\n"), Contains("walk.csv:1") && Contains("\"y\""));
    CHECK_THROWS_WITH(parse("t,x,x,y\n"), Contains("walk.csv:1") && Contains("twice"));
    CHECK_THROWS_WITH(parse("t,x,y\n"), Contains("walk.csv") && Contains("no data rows"));
    CHECK_THROWS_WITH(parse("t,x,y\n0,1,2\n0.1,1,abc\n"), Contains("walk.csv:3") && Contains("column y") && Contains("\"abc\""));
    CHECK_THROWS_WITH(parse("t,x,y\n0,1,2\n0.1,1\n"), Contains("walk.csv:3") && Contains("expected 3 fields"));
    CHECK_THROWS_WITH(parse("t,x,y\n0,nan,2\n"), Contains("walk.csv:2") && Contains("not finite"));
    CHECK_THROWS_WITH(parse("t,x,y\n0,1,inf\n"), Contains("walk.csv:2") && Contains("not finite"));
    CHECK_THROWS_WITH(parse("t,x,y\n0,1e999,2\n"), Contains("walk.csv:2") && Contains("not finite"));
    CHECK(parse("t,x,y\n0,1e-999,2\n")[0].pos.x() == Approx(0).margin(1e-300));  // underflow is a number
    CHECK_THROWS_WITH(parse("t,x,y\n0,1,\n"), Contains("walk.csv:2") && Contains("not a number"));
    CHECK_THROWS_WITH(parse("t,x,y\n0,1,2x\n"), Contains("walk.csv:2") && Contains("not a number"));
    CHECK_THROWS_WITH(parse("t,x,y\n1,1,2\n0.5,1,2\n"), Contains("walk.csv:3") && Contains("previous"));
    CHECK_THROWS_WITH(read_trajectory_csv("/nonexistent/walk.csv"), Contains("/nonexistent/walk.csv"));
}

TEST_CASE("belief CSV has a column per task and the MAP id", "[inference][csv]") {
    Layout layout;
    layout.tasks = {{"a", TaskKind::single, Vec2(8, 5)}, {"b,c", TaskKind::joint, Vec2(2, 5)}};
    const Trajectory tr = {{0, Vec2(5, 5)}, {0.5, Vec2(5.5, 5)}};
    const BeliefTrace trace = infer_trajectory({Vec2(8, 5), Vec2(2, 5)}, std::vector<Vec2>{tr[0].pos, tr[1].pos});
    std::ostringstream out;
    write_belief_csv(out, layout, tr, trace);
    std::istringstream lines(out.str());
    std::string header, row0, row1;
    std::getline(lines, header);
    std::getline(lines, row0);
    std::getline(lines, row1);
    CHECK(header == "step,t,x,y,a,\"b,c\",map");
    CHECK(row0 == "0,0,5,5,0.5,0.5,a");
    CHECK(row1.rfind("1,0.5,5.5,5,", 0) == 0);
    CHECK(row1.substr(row1.size() - 2) == ",a");
    CHECK_THROWS_AS(write_belief_csv(out, layout, Trajectory{tr[0]}, trace), ParameterError);
}

TEST_CASE("exp_branchless is within an ulp of std::exp", "[inference]") {
    std::mt19937_64 rng(hrc::test::property_seed + 13);
    std::uniform_real_distribution<double> wide(-708.0, 709.0), narrow(-1.0, 0.0);
    double worst = 0;
    for (int i = 0; i < 200 * hrc::test::property_cases; ++i) {
        const double x = i % 2 ? wide(rng) : narrow(rng) * std::ldexp(1.0, -(i % 60));
        const double e = std::exp(x);
        worst = std::max(worst, std::abs(detail::exp_branchless(x) - e) / e);
    }
    CHECK(worst <= 2.3e-16);
    CHECK(detail::exp_branchless(0.0) == 1.0);
    CHECK(detail::exp_branchless(-0.0) == 1.0);
    CHECK(detail::exp_branchless(-708.0) == Approx(std::exp(-708.0)).epsilon(1e-15));
    CHECK(detail::exp_branchless(-709.0) >= 0.0);  // subnormal results: 0 or the value
    CHECK(detail::exp_branchless(-800.0) == 0.0);
    CHECK(detail::exp_branchless(-1e10) == 0.0);
}

TEST_CASE("the update kernel gives the bits of its scalar definition", "[inference]") {
    // Whichever clone the loader picked (AVX2 or the baseline), the kernel must
    // do exactly these operations in this order: the same bits on every machine.
    std::mt19937_64 rng(hrc::test::property_seed + 14);
    std::uniform_real_distribution<double> coord(-10.0, 10.0), unit(0.0, 1.0);
    for (int c = 0; c < std::max(1, hrc::test::property_cases / 10); ++c) {
        const std::size_t n = 1 + static_cast<std::size_t>(c % 13), k = 3 + static_cast<std::size_t>(c % 40);
        const double r = 2 * unit(rng), scale = 40 * unit(rng) - 5, log_gamma = std::log(0.05 + 0.9 * unit(rng));
        std::vector<double> dx(n), dy(n), rc(k), rs(k), work(n * k), out(n);
        for (std::size_t j = 0; j < n; ++j) dx[j] = coord(rng), dy[j] = coord(rng);
        for (std::size_t i = 0; i < k; ++i) {
            rc[i] = r * std::cos(2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(k));
            rs[i] = r * std::sin(2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(k));
        }
        detail::log_partitions(dx.data(), dy.data(), n, rc.data(), rs.data(), k, scale, log_gamma, work.data(),
                               out.data());
        for (std::size_t j = 0; j < n; ++j) {
            std::vector<double> z(k);
            for (std::size_t i = 0; i < k; ++i) {
                const double ex = dx[j] - rc[i], ey = dy[j] - rs[i];
                z[i] = scale * detail::exp_branchless(log_gamma * std::sqrt(ex * ex + ey * ey));
            }
            const double m = *std::max_element(z.begin(), z.end());
            double s[4] = {0, 0, 0, 0};
            std::size_t i = 0;
            for (; i + 4 <= k; i += 4)
                for (std::size_t l = 0; l < 4; ++l) s[l] += detail::exp_branchless(z[i + l] - m);
            for (; i < k; ++i) s[0] += detail::exp_branchless(z[i] - m);
            const double expect = m + std::log((s[0] + s[1]) + (s[2] + s[3]));
            INFO("case " << c << " goal " << j);
            CHECK(out[j] == expect);
            // And the reference with std::exp, to 1e-13.
            double ref = 0;
            for (std::size_t h = 0; h < k; ++h) ref += std::exp(z[h] - m);
            CHECK(out[j] == Approx(m + std::log(ref)).epsilon(1e-13));
        }
    }
}
