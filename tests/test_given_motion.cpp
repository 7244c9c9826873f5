// A human given by its motion (docs/model.md §3.10, §3.11): the disc crossings
// against hand computation and brute force, the trial rules by hand, and the
// replay property: the steering human's own samples, replayed as a recorded
// trajectory (whole or in live batches), give the same trial.

#include "hrc/error.hpp"
#include "hrc/given_motion.hpp"
#include "hrc/simulation.hpp"
#include "hrc/stimuli.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace hrc;

namespace {

using test::line_layout;

/// The human walking the x axis at speed 1 from its start through `stops`
/// (x, t) pairs, sampled every 0.05 s in between (exact ends).
Trajectory walk(double x0, std::vector<std::pair<double, double>> stops) {
    Trajectory t{{0.0, Vec2(x0, 0)}};
    double x = x0, time = 0;
    for (auto [to, at] : stops) {
        const int n = std::max(1, static_cast<int>(std::ceil((at - time) / 0.05 - 1e-9)));
        for (int k = 1; k <= n; ++k) {
            const double f = static_cast<double>(k) / n;
            t.push_back({time + (at - time) * f, Vec2(x + (to - x) * f, 0)});
        }
        x = to, time = at;
    }
    return t;
}

HumanModel trajectory_human(Trajectory samples, double radius = 0.5) {
    HumanModel h;
    h.kind = HumanKind::trajectory;
    h.trajectory = std::move(samples);
    h.reach_radius = radius;
    return h;
}

TrialResult run(const Layout& layout, RobotKind robot, const HumanModel& human, std::uint64_t seed = 1) {
    auto allocator = make_search_allocator();
    auto policy = make_robot(robot, layout);
    return run_trial(layout, *policy, human, seed, *allocator);
}

void check_same(const TrialResult& a, const TrialResult& b) {
    CHECK(a.status == b.status);
    CHECK(a.completion_time == b.completion_time);  // exactly
    CHECK(a.robot_single == b.robot_single);
    CHECK(a.human_single == b.human_single);
    CHECK(a.both_single == b.both_single);
    CHECK(a.contested == b.contested);
    CHECK(a.robot_contested == b.robot_contested);
    CHECK(a.human_contested == b.human_contested);
    CHECK(a.replans == b.replans);
    CHECK(a.inference_steps == b.inference_steps);
    CHECK(a.inference_errors == b.inference_errors);
    CHECK(a.inference_belief_errors == b.inference_belief_errors);
    CHECK(a.error_rate == b.error_rate);
    CHECK(a.error_rate_belief == b.error_rate_belief);
}

}  // namespace

TEST_CASE("given motion: crossings by hand", "[given_motion]") {
    const Layout l = line_layout({{3, false}, {6, true}}, 0, 10);
    GivenMotion m(l, 0.5);
    m.append({1.0, Vec2(1, 0)});
    m.append({3.0, Vec2(3, 0)});  // enters task 0's disc at x = 2.5, t = 2.5
    REQUIRE(m.crossings().size() == 1);
    CHECK(m.crossings()[0].task == 0);
    CHECK(m.crossings()[0].enters);
    CHECK(m.crossings()[0].t == Approx(2.5).margin(1e-12));
    m.append({7.0, Vec2(7, 0)});  // leaves 0 at 3.5; enters 1 at 5.5, leaves it at 6.5
    REQUIRE(m.crossings().size() == 4);
    CHECK(!m.crossings()[1].enters);
    CHECK(m.crossings()[1].t == Approx(3.5).margin(1e-12));
    CHECK(m.crossings()[2].task == 1);
    CHECK(m.crossings()[2].t == Approx(5.5).margin(1e-12));
    CHECK(m.crossings()[3].t == Approx(6.5).margin(1e-12));
    // Linear in time between samples, the ends held outside them.
    CHECK(m.position_at(2.0).x() == Approx(2.0).margin(1e-12));
    CHECK(m.position_at(0.5).x() == Approx(0.5).margin(1e-12));
    CHECK(m.position_at(-1) == Vec2(0, 0));
    CHECK(m.position_at(99) == Vec2(7, 0));
    CHECK(m.position_at(3.0) == Vec2(3, 0));

    // A start inside a disc enters it at t = 0.
    const Layout inside = line_layout({{0.2, false}, {5, false}}, 0, 10);
    GivenMotion s(inside, 0.5);
    REQUIRE(s.crossings().size() == 1);
    CHECK(s.crossings()[0].t == 0);
}

TEST_CASE("given motion: crossings against brute force", "[given_motion][property]") {
    std::mt19937_64 rng(test::property_seed + 41);
    std::uniform_real_distribution<double> coord(0, 10), unit(0, 1);
    for (int c = 0; c < test::property_cases; ++c) {
        Layout l;
        l.human = Vec2(coord(rng), coord(rng));
        l.robot = Vec2(0, 0);
        l.tasks = {{"a", TaskKind::single, Vec2(2, 5)},
                   {"b", TaskKind::joint, Vec2(7, 3)},
                   {"c", TaskKind::single, Vec2(5, 8)}};
        const double radius = 0.3 + 1.5 * unit(rng);
        GivenMotion m(l, radius);
        double t = 0;
        Vec2 p = l.human;
        std::vector<std::pair<double, Vec2>> points{{0, p}};
        for (int k = 0; k < 12; ++k) {
            const double dt = 0.1 + 3 * unit(rng);
            const double angle = 6.283185307179586 * unit(rng);
            p += unit(rng) * dt * Vec2(std::cos(angle), std::sin(angle));
            t += dt;
            m.append({t, p});
            points.push_back({t, p});
        }
        // Brute force: the inside/outside state on a fine grid of each segment;
        // every change of state must be a crossing of that task within a grid
        // cell, and every crossing a change.
        std::vector<DiscCrossing> expected;
        for (std::size_t i = 0; i < l.tasks.size(); ++i) {
            auto inside = [&](Vec2 q) { return (q - l.tasks[i].pos).norm() <= radius; };
            bool was = inside(points[0].second);
            if (was) expected.push_back({0, static_cast<TaskIndex>(i), true});
            for (std::size_t s = 1; s < points.size(); ++s) {
                const int n = 5000;
                for (int j = 1; j <= n; ++j) {
                    const double f = static_cast<double>(j) / n;
                    const bool is = inside(points[s - 1].second + (points[s].second - points[s - 1].second) * f);
                    if (is != was)
                        expected.push_back({points[s - 1].first + (points[s].first - points[s - 1].first) * f,
                                            static_cast<TaskIndex>(i), is});
                    was = is;
                }
            }
        }
        std::vector<DiscCrossing> got = m.crossings();
        INFO("case " << c);
        REQUIRE(got.size() == expected.size());  // a tangent within a grid cell is too rare to meet here
        for (std::size_t k = 1; k < got.size(); ++k) CHECK(got[k - 1].t <= got[k].t);
        std::sort(expected.begin(), expected.end(), [](auto& x, auto& y) { return x.t < y.t; });
        for (std::size_t k = 0; k < got.size(); ++k) {
            CHECK(got[k].task == expected[k].task);
            CHECK(got[k].enters == expected[k].enters);
            CHECK(got[k].t == Approx(expected[k].t).margin(3.2 / 5000));
        }
    }
}

TEST_CASE("given motion: bad samples and radii are refused by name", "[given_motion]") {
    const Layout l = line_layout({{3, false}, {4, false}}, 0, 10);
    CHECK_THROWS_WITH(GivenMotion(l, 0.5), Catch::Contains("reach radius 0.5") && Catch::Contains("\"t0\" and \"t1\""));
    CHECK_THROWS_AS(GivenMotion(l, 0), ParameterError);
    CHECK_THROWS_AS(GivenMotion(l, std::nan("")), ParameterError);
    GivenMotion m(l, 0.4);
    m.append({1, Vec2(1, 0)});
    CHECK_THROWS_WITH(m.append({1, Vec2(1, 0)}), Catch::Contains("sample 2 (t = 1)") && Catch::Contains("after"));
    CHECK_THROWS_WITH(m.append({0.5, Vec2(1, 0)}), Catch::Contains("after the previous sample's t = 1"));
    CHECK_THROWS_WITH(m.append({2, Vec2(2.1, 0)}), Catch::Contains("sample 2") && Catch::Contains("faster"));
    m.append({2, Vec2(2.04, 0)});  // 4% over the speed: within the tolerance
    CHECK_THROWS_WITH(m.append({std::nan(""), Vec2(1, 0)}), Catch::Contains("finite"));
    CHECK_THROWS_WITH(m.append({3, Vec2(1, INFINITY)}), Catch::Contains("finite"));
    // A batch is checked whole before any of it is taken.
    const Trajectory batch{{2.5, Vec2(2.3, 0)}, {3, Vec2(9, 0)}};
    CHECK_THROWS_WITH(m.check(batch), Catch::Contains("sample 4 (t = 3)"));
    CHECK(m.samples().size() == 3);

    CHECK_THROWS_WITH(given_motion(l, {{0.5, Vec2(0, 0)}}, 0.4), Catch::Contains("at t = 0"));
    CHECK_THROWS_WITH(given_motion(l, {{0, Vec2(1, 0)}}, 0.4), Catch::Contains("human start (0, 0)"));
    CHECK_THROWS_WITH(given_motion(l, {}, 0.4), Catch::Contains("no samples"));
    CHECK_THROWS_WITH(given_motion(l, {{0, Vec2(0, 0)}, {1, Vec2(5, 0)}}, 0.4), Catch::Contains("sample 1"));

    // A trial checks its trajectory once, as it builds the motion: the same errors.
    const auto robot = make_robot(RobotKind::fixed, l);
    const HumanModel too_fast = trajectory_human({{0, Vec2(0, 0)}, {1, Vec2(5, 0)}}, 0.4);
    CHECK_THROWS_WITH(Trial(l, *robot, too_fast, 1), Catch::Contains("sample 1") && Catch::Contains("faster"));
    CHECK_THROWS_WITH(validate(too_fast, l), Catch::Contains("sample 1") && Catch::Contains("faster"));
    CHECK_THROWS_WITH(Trial(l, *robot, trajectory_human({}, 0.4), 1), Catch::Contains("no samples"));
}

TEST_CASE("given motion: trials by hand", "[given_motion][simulation]") {
    SECTION("a single task is done on entering its disc") {
        const Layout l = line_layout({{3, false}}, 0, 10);
        for (RobotKind robot : {RobotKind::fixed, RobotKind::reactive, RobotKind::bayesian, RobotKind::oracle}) {
            INFO(to_string(robot));
            const TrialResult r = run(l, robot, trajectory_human(walk(0, {{3, 3}})));
            CHECK(r.status == TrialStatus::ok);
            CHECK(r.completion_time == Approx(2.5).margin(1e-12));
            CHECK(r.human_single == 1);
            CHECK(r.robot_single == 0);
        }
    }
    SECTION("a joint task: waiting is being in its disc; leaving ends it") {
        // Joint task at 3, robot from 10 arrives at t = 7.
        const Layout l = line_layout({{3, true}}, 0, 10);
        // In the disc from 2.5 on, standing at 2.8: done when the robot arrives.
        TrialResult r = run(l, RobotKind::fixed, trajectory_human(walk(0, {{2.8, 2.8}, {2.8, 9}})));
        CHECK(r.completion_time == Approx(7.0).margin(1e-12));
        // Out of the disc from 5.5 s (back at 2 at 6 s) until 9.5 s: done on re-entering.
        r = run(l, RobotKind::fixed, trajectory_human(walk(0, {{3, 3}, {3, 5}, {2, 6}, {2, 9}, {3, 10}})));
        CHECK(r.completion_time == Approx(9.5).margin(1e-9));
    }
    SECTION("the robot's single task is contested when the human walks on into it") {
        // Single tasks at 3 and -4, robot at 4.5: the robot does 3 at t = 1.5
        // (its plan: human -4), the human walks on toward 3 and into its disc at
        // 2.5, then turns to -4 and reaches its disc (at -3.5) at 2.6 + 6.1 = 8.7.
        const Layout l = line_layout({{3, false}, {-4, false}}, 0, 4.5);
        const TrialResult walked_on = run(l, RobotKind::fixed, trajectory_human(walk(0, {{2.6, 2.6}, {-3.6, 8.8}})));
        CHECK(walked_on.robot_single == 1);
        CHECK(walked_on.robot_contested == 1);
        CHECK(walked_on.contested == 1);
        CHECK(walked_on.completion_time == Approx(8.7).margin(1e-9));
        // Turning back at 2 (before the disc) it never reaches 3: no contest.
        const TrialResult turned = run(l, RobotKind::fixed, trajectory_human(walk(0, {{2, 2}, {-3.6, 7.6}})));
        CHECK(turned.robot_single == 1);
        CHECK(turned.contested == 0);
    }
    SECTION("the bayesian robot's error rate is judged against the next task reached") {
        // Tasks at 3 and -3, the robot far away; the human walks to 3 (its disc
        // at 2.5), on to x = 3 and back to -3 (its disc at -2.5, t = 8.5). Every
        // observation on the way out points at 3, the MAP goal after the first
        // step; after 3 is done only -3 is left. So no step is an error, and
        // every observation is a step: 0.05, ..., 8.5 (the one at 2.5 comes after
        // the completion and is judged against -3, the one at 8.5 is after the end).
        const Layout l = line_layout({{3, false}, {-3, false}}, 0, 20);
        const TrialResult r = run(l, RobotKind::bayesian, trajectory_human(walk(0, {{3, 3}, {-3, 9}})));
        CHECK(r.human_single == 2);
        CHECK(r.completion_time == Approx(8.5).margin(1e-9));
        REQUIRE(r.error_rate.has_value());
        CHECK(r.inference_errors == 0);
        CHECK(r.inference_steps == 169);
    }
    SECTION("a trajectory that ends short of the work fails at the time limit") {
        const Layout l = line_layout({{3, true}}, 0, 10);
        const TrialResult r = run(l, RobotKind::fixed, trajectory_human(walk(0, {{1, 1}})));
        CHECK(r.status == TrialStatus::failed);
    }
}

TEST_CASE("given motion: the steering human replays exactly as a trajectory", "[given_motion][simulation]") {
    GenerationSettings generation;
    auto allocator = make_search_allocator();
    std::mt19937_64 rng(test::property_seed + 43);
    const int cases = std::max(4, test::property_cases / 20);
    for (int c = 0; c < cases; ++c) {
        const Layout layout = generate_layout(generation, c + 1);
        for (RobotKind robot : {RobotKind::fixed, RobotKind::reactive, RobotKind::bayesian}) {
            INFO("layout " << c << " robot " << to_string(robot));
            const auto policy = make_robot(robot, layout);
            HumanModel steering;
            steering.kind = HumanKind::steering;
            steering.steering.change_rate = c % 2 ? 0.3 : 0.0;
            const std::uint64_t seed = rng() >> 11;
            Trial live(layout, *policy, steering, seed, allocator.get());
            while (live.advance()) {
            }
            REQUIRE(live.finished());
            const TrialResult original = live.result();
            const Trajectory samples(live.human_samples().begin(), live.human_samples().end());

            // The whole trajectory at once.
            check_same(run_trial(layout, *policy, trajectory_human(samples, steering.reach_radius), 1, *allocator),
                       original);

            // The same samples as a live participant's, in batches of 1 to 6.
            HumanModel open = trajectory_human({samples.front()}, steering.reach_radius);
            open.trajectory_open = true;
            Trial batches(layout, *policy, open, 1, allocator.get());
            std::size_t next = 1;
            while (!batches.finished()) {
                batches.advance();
                if (batches.finished()) break;
                REQUIRE(next < samples.size());
                const std::size_t n = std::min<std::size_t>(1 + rng() % 6, samples.size() - next);
                batches.add_human_samples(std::span(samples).subspan(next, n));
                next += n;
            }
            check_same(batches.result(), original);
        }
    }
}

TEST_CASE("given motion: the steering human", "[given_motion][simulation]") {
    SECTION("a very rational one walks straight and reaches the disc exactly") {
        const Layout l = line_layout({{3, false}}, 0, 20);
        HumanModel h;
        h.kind = HumanKind::steering;
        h.steering.beta = 1e6;
        const TrialResult r = run(l, RobotKind::fixed, h);
        CHECK(r.completion_time == Approx(3 - default_reach_radius).margin(1e-9));
        CHECK(r.human_single == 1);
    }
    SECTION("the same seed gives the same trial; another seed another") {
        const Layout l = generate_layout(GenerationSettings{}, 3);
        HumanModel h;
        h.kind = HumanKind::steering;
        h.steering.change_rate = 0.5;
        const TrialResult a = run(l, RobotKind::bayesian, h, 7), b = run(l, RobotKind::bayesian, h, 7),
                          other = run(l, RobotKind::bayesian, h, 8);
        check_same(a, b);
        CHECK(a.completion_time != other.completion_time);
    }
    SECTION("its walk is noisier with a smaller beta") {
        // Mean time to a single task 4 units away, over seeds: straighter with a larger beta.
        const Layout l = line_layout({{4, false}}, 0, 40);
        auto mean_time = [&](double beta) {
            HumanModel h;
            h.kind = HumanKind::steering;
            h.steering.beta = beta;
            double sum = 0;
            for (std::uint64_t s = 1; s <= 40; ++s) sum += run(l, RobotKind::fixed, h, s).completion_time;
            return sum / 40;
        };
        const double straight = 4 - default_reach_radius;
        const double at_default = mean_time(SteeringParams{}.beta), noisy = mean_time(20);
        CHECK(at_default > straight);
        CHECK(noisy > at_default);
    }
    SECTION("it changes its mind at its rate") {
        // One task 4 units away: it picks once at rate 0, and anew at every step
        // (but the one where it stands on the task) when the rate is huge.
        const Layout l = line_layout({{4, false}}, 0, 40);
        auto decisions = [&](double rate) {
            HumanModel h;
            h.kind = HumanKind::steering;
            h.steering.beta = 1e6;
            h.steering.change_rate = rate;
            TrialOptions options;
            options.record_decisions = true;
            auto allocator = make_search_allocator();
            const auto robot = make_robot(RobotKind::fixed, l);
            return run_trial(l, *robot, h, 1, *allocator, options).decisions.size();
        };
        CHECK(decisions(0) == 1);
        // At the boundaries 0, 0.05, ..., 3.5: it enters the disc at 3.55 s, and the trial ends.
        CHECK(decisions(1e12) == 71);
    }
}

TEST_CASE("given motion: live samples", "[given_motion][simulation]") {
    // A single task at 3, the robot at 5 (it arrives at t = 2), the human at 0.
    const Layout l = line_layout({{3, false}}, 0, 5);
    auto allocator = make_search_allocator();
    HumanModel open = trajectory_human({{0, Vec2(0, 0)}});
    open.trajectory_open = true;
    TrialSettings settings;
    settings.robot = RobotKind::oracle;
    settings.human = open;
    CHECK_THROWS_WITH(validate(settings, l), Catch::Contains("oracle"));
    const auto fixed = make_robot(RobotKind::fixed, l);
    Trial trial(l, *fixed, open, 1, allocator.get());
    CHECK(!trial.advance());
    CHECK(!trial.finished());
    const Trajectory bad{{1, Vec2(1, 0)}, {1.5, Vec2(3, 0)}};
    CHECK_THROWS_WITH(trial.add_human_samples(bad), Catch::Contains("sample 2 (t = 1.5)"));
    CHECK(trial.human_samples().size() == 1);  // all or none
    trial.add_human_samples(Trajectory{{1, Vec2(1, 0)}, {2, Vec2(2, 0)}});
    trial.advance();
    // The robot's arrival at 2 waits for the samples after it: a crossing within
    // 1e-9 s would be the same instant.
    CHECK(!trial.finished());
    CHECK(trial.time() < 2.0);
    trial.add_human_samples(Trajectory{{2.1, Vec2(2.1, 0)}});
    trial.advance();
    REQUIRE(trial.finished());
    CHECK(trial.result().robot_single == 1);
    CHECK(trial.result().completion_time == Approx(2.0).margin(1e-12));
    CHECK_THROWS_AS(trial.add_human_samples(Trajectory{{3, Vec2(2.1, 0)}}), ParameterError);  // still open, but over
    // Only a trajectory human takes samples.
    HumanModel bezier;
    Trial other(l, *fixed, bezier, 1, allocator.get());
    CHECK_THROWS_AS(other.add_human_samples(Trajectory{{1, Vec2(1, 0)}}), ParameterError);
}
