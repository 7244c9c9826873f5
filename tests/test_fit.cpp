// Fitting the human's choice model (docs/fitting.md): hand-computed
// likelihoods and estimates, recovery of known parameters from simulated
// choices, and the maximum's properties.

#include "hrc/calibration.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/fit.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/random.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <sstream>

using namespace hrc;
using Catch::Matchers::Contains;

namespace {

using test::inf;

/// Human at (0,0); a (1,0) and b (0,2) one-agent, j (3,4) joint.
Layout tiny_layout() {
    Layout l;
    l.name = "tiny";
    l.tasks = {
        {"a", TaskKind::single, Vec2(1, 0)}, {"b", TaskKind::single, Vec2(0, 2)}, {"j", TaskKind::joint, Vec2(3, 4)}};
    return l;
}

ChoiceRecord record(int decision, Vec2 human, std::vector<std::string> remaining, std::string target, bool visible,
                    std::string chosen, std::uint64_t seed = 1) {
    ChoiceRecord r;
    r.robot = "reactive";
    r.layout = "tiny";
    r.seed = seed;
    r.decision = decision;
    r.human = human;
    r.remaining = std::move(remaining);
    r.robot_target = std::move(target);
    r.robot_target_visible = visible;
    r.chosen = std::move(chosen);
    return r;
}

/// The tiny log: trial 1 has decisions 0-2, trial 2 decision 0.
std::vector<ChoiceRecord> tiny_log() {
    std::vector<ChoiceRecord> log = {
        // D0: d = (1, 2, 5); the robot visibly goes to b; the human picks a.
        record(0, Vec2(0, 0), {"a", "b", "j"}, "b", true, "a"),
        // D1: at a, d(b) = sqrt 5, d(j) = sqrt 20; the robot's target j is joint: never penalised.
        record(1, Vec2(1, 0), {"b", "j"}, "j", true, "j"),
        // D2: one task left: probability 1, skipped.
        record(2, Vec2(3, 4), {"b"}, "b", true, "b"),
        // D3: d = (1, 2); the robot visibly goes to a, and the human picks a anyway.
        record(0, Vec2(0, 0), {"a", "b"}, "a", true, "a", 2),
    };
    for (std::size_t i = 0; i < log.size(); ++i) log[i].line = static_cast<long>(i) + 2;  // after the header
    return log;
}

}  // namespace

TEST_CASE("fit: the tiny log's likelihoods by hand", "[fit]") {
    const std::vector<Layout> layouts = {tiny_layout()};
    const ChoiceData data = prepare_choices(tiny_log(), layouts, "tiny.csv");
    REQUIRE(data.decisions.size() == 3);
    CHECK(data.skipped == 1);
    CHECK(data.decisions[0].visible == 1);   // b
    CHECK(data.decisions[1].visible == -1);  // j is joint
    CHECK(data.decisions[2].visible == 0);   // a
    CHECK(data.decisions[1].distance[0] == Approx(std::sqrt(5.0)));

    // beta = 1.05, computed with python3 (math.exp/log):
    // blind D0 = -1.05 - log(e^-1.05 + e^-2.1 + e^-5.25)               = -0.31110558197261307
    //       D1 = -1.05 sqrt20 - log(e^-1.05 sqrt5 + e^-1.05 sqrt20)    = -2.4391483277108756
    //       D3 = -1.05 - log(e^-1.05 + e^-2.1)                         = -0.3000584796176432
    //       sum                                                         = -3.050312389301132
    CHECK(choice_log_likelihood(data, ChoiceModel::blind, {1.05, 0}) == Approx(-3.050312389301132).epsilon(1e-13));
    // sees-robot, lambda = 2: b costs 4 in D0, a costs 3 in D3, D1 as blind.
    //       D0 = -1.05 - log(e^-1.05 + e^-4.2 + e^-5.25)                = -0.056236375709396214
    //       D3 = -3.15 - log(e^-3.15 + e^-2.1)                          = -1.3500584796176434
    //       sum                                                         = -3.845443183037915
    CHECK(choice_log_likelihood(data, ChoiceModel::sees_robot, {1.05, 2}) == Approx(-3.845443183037915).epsilon(1e-13));
    // lambda = 0 is the blind model; the blind model ignores lambda.
    CHECK(choice_log_likelihood(data, ChoiceModel::sees_robot, {1.05, 0}) == Approx(-3.050312389301132).epsilon(1e-13));
    CHECK(choice_log_likelihood(data, ChoiceModel::blind, {1.05, 7}) == Approx(-3.050312389301132).epsilon(1e-13));
    // lambda = inf: D3 chose the visible target with b left: probability 0.
    CHECK(choice_log_likelihood(data, ChoiceModel::sees_robot, {1.05, inf}) == -inf);
    // Without trial 2: D0 = -1.05 - log(e^-1.05 + e^-5.25) = -0.014884254671918118, + D1 = -2.4540325823827938.
    const auto trial1 = tiny_log();
    const ChoiceData d1 = prepare_choices(std::span(trial1).first(3), layouts, "tiny.csv");
    CHECK(choice_log_likelihood(d1, ChoiceModel::sees_robot, {1.05, inf}) ==
          Approx(-2.4540325823827938).epsilon(1e-13));

    // Probabilities: D0 under lambda = inf is (a, j) = (e^-1.05, e^-5.25) normalised, b = 0.
    const auto p = choice_probabilities(data.decisions[0], ChoiceModel::sees_robot, {1.05, inf});
    CHECK(p[1] == 0);
    CHECK(p[0] == Approx(1 / (1 + std::exp(-4.2))));
    CHECK(p[0] + p[2] == Approx(1.0));
    // The only task left is taken even when the robot visibly goes to it.
    const Decision only{{2.0}, 0, 0};
    CHECK(choice_probabilities(only, ChoiceModel::sees_robot, {1.05, inf})[0] == 1);
    CHECK_THROWS_AS(choice_probabilities(only, ChoiceModel::blind, {-1, 0}), ParameterError);
    CHECK_THROWS_AS(choice_log_likelihood(data, ChoiceModel::sees_robot, {1, -1}), ParameterError);
}

TEST_CASE("fit: records are resolved against their layouts with errors naming line and column", "[fit]") {
    const std::vector<Layout> layouts = {tiny_layout()};
    auto log = tiny_log();
    log[1].layout = "nope";
    CHECK_THROWS_WITH(prepare_choices(log, layouts, "t.csv"),
                      Contains("t.csv:3: column 4 (layout): \"nope\" is not one of the layouts (tiny)"));
    log = tiny_log();
    log[0].remaining = {"a", "zz"};
    CHECK_THROWS_WITH(prepare_choices(log, layouts, "t.csv"),
                      Contains("t.csv:2: column 10 (remaining): task \"zz\" is not in layout \"tiny\""));
    log = tiny_log();
    log[3].robot_target = "q";
    CHECK_THROWS_WITH(prepare_choices(log, layouts, "t.csv"), Contains("t.csv:5: column 11 (robot_target)"));
    const std::vector<Layout> twice = {tiny_layout(), tiny_layout()};
    CHECK_THROWS_WITH(prepare_choices(tiny_log(), twice, "t.csv"), Contains("two layouts are named \"tiny\""));
    // A robot target that is no longer remaining (the human just finished it) is no penalty.
    log = tiny_log();
    log[1].robot_target = "a";
    CHECK(prepare_choices(log, layouts, "t.csv").decisions[1].visible == -1);
    // An invisible target is no penalty either.
    log = tiny_log();
    log[0].robot_target_visible = false;
    CHECK(prepare_choices(log, layouts, "t.csv").decisions[0].visible == -1);
}

namespace {

/// `n` decisions between two tasks at distances 1 and 2 (chosen: the far one
/// for the first `far`), and `m` between two at distance 1 whose first is the
/// robot's visible target (chosen: the visible one for the first `visible`).
ChoiceData two_groups(int n, int far, int m, int visible) {
    ChoiceData data;
    for (int i = 0; i < n; ++i) data.decisions.push_back({{1.0, 2.0}, i < far ? 1 : 0, -1});
    for (int i = 0; i < m; ++i) data.decisions.push_back({{1.0, 1.0}, i < visible ? 0 : 1, 0});
    return data;
}

}  // namespace

TEST_CASE("fit: estimates and standard errors by hand", "[fit]") {
    // Group A (4 decisions, distances 1 and 2, the far one chosen once):
    // P(far) = 1 / (1 + e^beta) = 1/4 at the MLE, so beta = ln 3, and the
    // information is 4 p (1 - p) (2 - 1)^2 = 3/4: se = 1 / sqrt(3/4).
    // Group B (4 decisions, equal distances, the visible target chosen once):
    // no information on beta; P(visible) = 1 / (1 + e^mu) = 1/4, so
    // mu = beta lambda = ln 3 and lambda = 1; information on mu 3/4 too.
    // Delta method to lambda = mu / beta: var = (mu/beta^2)^2 (4/3) + (1/beta)^2 (4/3) = 8 / (3 ln^2 3).
    const ChoiceData data = two_groups(4, 1, 4, 1);
    const double ln3 = std::log(3.0);

    const FitResult blind = fit_choice_model(data, ChoiceModel::blind);
    CHECK(blind.converged);
    CHECK(blind.beta.bound == Bound::interior);
    CHECK(blind.beta.value == Approx(ln3).epsilon(1e-9));
    REQUIRE(blind.beta.se);
    CHECK(*blind.beta.se == Approx(1 / std::sqrt(0.75)).epsilon(1e-6));
    CHECK(blind.lambda.bound == Bound::fixed);
    CHECK(blind.lambda.value == 0);
    // ll = 3 log 3/4 + log 1/4 + 4 log 1/2 (group B is a coin under the blind model).
    const double ll_a = 3 * std::log(0.75) + std::log(0.25);
    CHECK(blind.log_likelihood == Approx(ll_a + 4 * std::log(0.5)).epsilon(1e-12));
    CHECK(blind.decisions == 8);
    CHECK(blind.parameters == 1);
    CHECK(blind.aic == Approx(2 - 2 * blind.log_likelihood));

    const FitResult sees = fit_choice_model(data, ChoiceModel::sees_robot);
    CHECK(sees.converged);
    CHECK(sees.beta.bound == Bound::interior);
    CHECK(sees.lambda.bound == Bound::interior);
    CHECK(sees.beta.value == Approx(ln3).epsilon(1e-9));
    CHECK(sees.lambda.value == Approx(1.0).epsilon(1e-9));
    REQUIRE(sees.beta.se);
    REQUIRE(sees.lambda.se);
    CHECK(*sees.beta.se == Approx(1 / std::sqrt(0.75)).epsilon(1e-6));
    CHECK(*sees.lambda.se == Approx(std::sqrt(8.0 / 3.0) / ln3).epsilon(1e-6));
    // Cov(beta, lambda) = (-mu / beta^2) var(beta) = -(1 / ln 3)(4/3).
    CHECK(sees.covariance == Approx(-4.0 / 3.0 / ln3).epsilon(1e-6));
    const double ll_sees = ll_a + std::log(0.25) + 3 * std::log(0.75);
    CHECK(sees.log_likelihood == Approx(ll_sees).epsilon(1e-12));
    CHECK(sees.parameters == 2);
    CHECK(sees.aic == Approx(4 - 2 * ll_sees));

    // LR: 2 (log 1/4 + 3 log 3/4 - 4 log 1/2) = 1.0464962875290...; p = 0.5 P(chi2_1 > stat).
    const LikelihoodRatioTest lr = likelihood_ratio_test(blind, sees);
    const double stat = 2 * (std::log(0.25) + 3 * std::log(0.75) - 4 * std::log(0.5));
    CHECK(lr.statistic == Approx(stat).epsilon(1e-9));
    CHECK(lr.p_value == Approx(0.5 * std::erfc(std::sqrt(stat / 2))).epsilon(1e-9));
    CHECK(lr.p_value == Approx(0.1531).margin(1e-4));  // 0.5 * 0.3062 (chi2_1 table at 1.0465)
    CHECK_THROWS_AS(likelihood_ratio_test(sees, blind), ParameterError);
}

TEST_CASE("fit: boundaries are decided exactly", "[fit]") {
    SECTION("lambda = inf: the visible target is never chosen while another remains") {
        const FitResult r = fit_choice_model(two_groups(4, 1, 4, 0), ChoiceModel::sees_robot);
        CHECK(r.lambda.bound == Bound::infinite);
        CHECK(r.lambda.value == inf);
        CHECK_FALSE(r.lambda.se);
        CHECK(r.beta.value == Approx(std::log(3.0)).epsilon(1e-9));
        REQUIRE(r.beta.se);
        // The limit: group B's decisions have probability 1 there.
        CHECK(r.log_likelihood == Approx(3 * std::log(0.75) + std::log(0.25)).epsilon(1e-12));
        CHECK(r.log_likelihood >
              choice_log_likelihood(two_groups(4, 1, 4, 0), ChoiceModel::sees_robot, {r.beta.value, 30}));
    }
    SECTION("lambda = 0: the visible target is chosen at least as often as without a penalty") {
        const ChoiceData data = two_groups(4, 1, 4, 3);
        const FitResult r = fit_choice_model(data, ChoiceModel::sees_robot);
        CHECK(r.converged);
        CHECK(r.lambda.bound == Bound::zero);
        CHECK(r.lambda.value == 0);
        CHECK_FALSE(r.lambda.se);
        CHECK(r.beta.value == Approx(std::log(3.0)).epsilon(1e-9));
        const FitResult blind = fit_choice_model(data, ChoiceModel::blind);
        CHECK(r.log_likelihood == Approx(blind.log_likelihood).epsilon(1e-12));
        const auto lr = likelihood_ratio_test(blind, r);
        CHECK(lr.statistic == Approx(0).margin(1e-9));
        CHECK(lr.p_value > 0.49);
        // At lambda = 0 the sees-robot model is the blind one: the same fit to the last digit.
        CHECK(r.beta.value == blind.beta.value);
        CHECK(r.beta.se == blind.beta.se);
        CHECK(r.log_likelihood == blind.log_likelihood);
        CHECK(lr.statistic == 0);
        CHECK(lr.p_value == 1);
    }
    SECTION("lambda not identified: no decision had a visible one-agent target") {
        const FitResult r = fit_choice_model(two_groups(4, 1, 0, 0), ChoiceModel::sees_robot);
        CHECK(r.lambda.bound == Bound::not_identified);
        CHECK(std::isnan(r.lambda.value));
        CHECK(r.beta.value == Approx(std::log(3.0)).epsilon(1e-9));
    }
    SECTION("beta = 0: the near and the far task chosen equally often") {
        const FitResult r = fit_choice_model(two_groups(4, 2, 0, 0), ChoiceModel::blind);
        CHECK(r.beta.bound == Bound::zero);
        CHECK(r.beta.value == 0);
        CHECK(r.log_likelihood == Approx(4 * std::log(0.5)));
    }
    SECTION("beta = inf: always the nearest task") {
        const FitResult r = fit_choice_model(two_groups(4, 0, 0, 0), ChoiceModel::blind);
        CHECK(r.beta.bound == Bound::infinite);
        CHECK(r.beta.value == inf);
        CHECK(r.log_likelihood == 0);
    }
    SECTION("beta = inf with the visible target chosen: lambda = 0") {
        ChoiceData data = two_groups(3, 0, 0, 0);
        data.decisions.push_back({{1.0, 2.0}, 0, 0});  // the near task, which the robot visibly goes to
        const FitResult r = fit_choice_model(data, ChoiceModel::sees_robot);
        CHECK(r.converged);
        CHECK(r.beta.bound == Bound::infinite);
        CHECK(r.lambda.bound == Bound::zero);
        CHECK(r.log_likelihood == 0);
        CHECK(choice_log_likelihood(data, ChoiceModel::sees_robot, {40, 0}) > -1e-15);
    }
    SECTION("no informative decision") {
        ChoiceData none;
        none.skipped = 3;
        const FitResult r = fit_choice_model(none, ChoiceModel::blind);
        CHECK(r.beta.bound == Bound::not_identified);
        CHECK(r.skipped == 3);
        CHECK(r.decisions == 0);
    }
}

namespace {

struct Truth {
    double beta = 1.05;
    double lambda = 2;  // +inf: never the visible target while another task remains
};

/// Choices simulated independently of hrc's likelihood code: trials on random
/// layouts of 5-8 tasks uniform in [0,10]^2 (a third joint); the human starts
/// anywhere, and at each decision the robot has a random remaining target,
/// visible with probability 0.7, and finishes it (if one-agent and not the
/// human's choice) with probability 0.5 before the next decision. The human
/// walks to its choice and picks again there.
std::pair<std::vector<ChoiceRecord>, std::vector<Layout>> simulate(std::uint64_t seed, int trials, Truth truth) {
    std::mt19937_64 rng(seed);
    const auto u = [&] { return uniform01(rng); };
    std::vector<ChoiceRecord> records;
    std::vector<Layout> layouts;
    for (int trial = 0; trial < trials; ++trial) {
        Layout layout;
        // Appended, not "L" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329).
        layout.name = "L";
        layout.name += std::to_string(trial);
        const int n = 5 + static_cast<int>(u() * 4);
        for (int i = 0; i < n; ++i) {
            std::string id = "t";
            id += std::to_string(i);
            layout.tasks.push_back({id, u() < 1.0 / 3 ? TaskKind::joint : TaskKind::single,
                                    Vec2(10 * u(), 10 * u())});
        }
        std::vector<int> left(static_cast<std::size_t>(n));
        std::iota(left.begin(), left.end(), 0);
        Vec2 human(10 * u(), 10 * u());
        for (int decision = 0; !left.empty(); ++decision) {
            const int target = left[static_cast<std::size_t>(u() * static_cast<double>(left.size()))];
            const bool visible = u() < 0.7;
            const bool avoid = visible && !is_joint(layout.tasks[static_cast<std::size_t>(target)]) && left.size() > 1;
            std::vector<double> w;
            for (int g : left) {
                const double d = (layout.tasks[static_cast<std::size_t>(g)].pos - human).norm();
                if (avoid && g == target)
                    w.push_back(std::isinf(truth.lambda) ? 0.0 : std::exp(-truth.beta * (d + truth.lambda)));
                else
                    w.push_back(std::exp(-truth.beta * d));
            }
            const int chosen = left[static_cast<std::size_t>(categorical(rng, std::span<const double>(w)))];
            ChoiceRecord r;
            r.participant = trial % 10;
            r.robot = "test";
            r.layout = layout.name;
            r.seed = seed;
            r.decision = decision;
            r.human = human;
            for (int g : left) r.remaining.push_back(layout.tasks[static_cast<std::size_t>(g)].id);
            r.robot_target = layout.tasks[static_cast<std::size_t>(target)].id;
            r.robot_target_visible = visible;
            r.chosen = layout.tasks[static_cast<std::size_t>(chosen)].id;
            records.push_back(std::move(r));
            human = layout.tasks[static_cast<std::size_t>(chosen)].pos;
            std::erase(left, chosen);
            if (target != chosen && !is_joint(layout.tasks[static_cast<std::size_t>(target)]) && u() < 0.5)
                std::erase(left, target);
        }
        layouts.push_back(std::move(layout));
    }
    return {records, layouts};
}

ChoiceData simulated_data(std::uint64_t seed, int trials, Truth truth) {
    auto [records, layouts] = simulate(seed, trials, truth);
    // Through the CSV and back, as `hrc fit` reads it.
    std::stringstream csv;
    write_choices_header(csv);
    for (const auto& r : records) write_choice_row(csv, r);
    const auto read = read_choices(csv, "sim.csv");
    REQUIRE(read.size() == records.size());
    return prepare_choices(read, layouts, "sim.csv");
}

/// log L at the estimate is >= at every perturbation of it inside the parameter space.
void check_maximum(const ChoiceData& data, const FitResult& r) {
    const double beta = r.beta.value;
    const double lambda = r.model == ChoiceModel::blind ? 0 : r.lambda.value;
    CHECK(choice_log_likelihood(data, r.model, {beta, lambda}) == Approx(r.log_likelihood).epsilon(1e-12));
    for (double db : {-0.1, -1e-3, 0.0, 1e-3, 0.1}) {
        for (double dl : {-0.5, -1e-3, 0.0, 1e-3, 0.5}) {
            const double b = beta + db * std::max(1.0, beta);
            double l = lambda + dl;
            if (std::isinf(lambda)) l = dl == 0 ? inf : 20 + 10 * dl;  // finite values below the limit
            if (b < 0 || l < 0) continue;
            CHECK(choice_log_likelihood(data, r.model, {b, l}) <= r.log_likelihood + 1e-9);
        }
    }
}

}  // namespace

TEST_CASE("fit: known parameters are recovered within 3 standard errors", "[fit][recovery]") {
    const auto seed = test::property_seed;
    SECTION("blind human, beta = 1.05") {
        const ChoiceData data = simulated_data(seed, 300, {1.05, 0});
        const FitResult r = fit_choice_model(data, ChoiceModel::blind);
        INFO("beta " << r.beta.value << " se " << r.beta.se.value_or(-1) << " decisions " << r.decisions);
        REQUIRE(r.converged);
        REQUIRE(r.beta.se);
        CHECK(std::abs(r.beta.value - 1.05) < 3 * *r.beta.se);
        CHECK(*r.beta.se < 0.1);  // the data say something
        check_maximum(data, r);
        // The blind truth: the penalty is not needed.
        const FitResult sees = fit_choice_model(data, ChoiceModel::sees_robot);
        check_maximum(data, sees);
        CHECK(sees.log_likelihood >= r.log_likelihood - 1e-9);
    }
    SECTION("sees-robot human, beta = 1.05, lambda = 2") {
        const ChoiceData data = simulated_data(seed, 300, {1.05, 2});
        const FitResult r = fit_choice_model(data, ChoiceModel::sees_robot);
        INFO("beta " << r.beta.value << " se " << r.beta.se.value_or(-1) << " lambda " << r.lambda.value << " se "
                     << r.lambda.se.value_or(-1) << " decisions " << r.decisions << " iterations " << r.iterations);
        REQUIRE(r.converged);
        REQUIRE(r.lambda.bound == Bound::interior);
        REQUIRE(r.beta.se);
        REQUIRE(r.lambda.se);
        CHECK(std::abs(r.beta.value - 1.05) < 3 * *r.beta.se);
        CHECK(std::abs(r.lambda.value - 2) < 3 * *r.lambda.se);
        CHECK(*r.lambda.se < 0.6);
        check_maximum(data, r);
        const FitResult blind = fit_choice_model(data, ChoiceModel::blind);
        const auto lr = likelihood_ratio_test(blind, r);
        CHECK(lr.p_value < 1e-6);
        CHECK(r.aic < blind.aic);
    }
    SECTION("sees-robot human, lambda = inf") {
        const ChoiceData data = simulated_data(seed, 300, {1.05, inf});
        const FitResult r = fit_choice_model(data, ChoiceModel::sees_robot);
        REQUIRE(r.converged);
        CHECK(r.lambda.bound == Bound::infinite);
        CHECK(r.lambda.value == inf);
        CHECK_FALSE(r.lambda.se);
        REQUIRE(r.beta.se);
        CHECK(std::abs(r.beta.value - 1.05) < 3 * *r.beta.se);
        check_maximum(data, r);
    }
}

TEST_CASE("fit: standard errors match the spread of estimates over replications", "[fit][recovery]") {
    // 100 replications of 40 trials: the SD of the estimates is within 25% of
    // the mean standard error (the SD's own sampling error is about 7%).
    const int reps = 100;
    std::vector<double> betas, lambdas, beta_se, lambda_se;
    for (int i = 0; i < reps; ++i) {
        const ChoiceData data =
            simulated_data(test::property_seed * 1000 + static_cast<std::uint64_t>(i), 40, {1.05, 2});
        const FitResult r = fit_choice_model(data, ChoiceModel::sees_robot);
        REQUIRE(r.lambda.bound == Bound::interior);
        betas.push_back(r.beta.value);
        lambdas.push_back(r.lambda.value);
        beta_se.push_back(*r.beta.se);
        lambda_se.push_back(*r.lambda.se);
    }
    const auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
    const auto sd = [&](const std::vector<double>& v) {
        const double m = mean(v);
        double s = 0;
        for (double x : v) s += (x - m) * (x - m);
        return std::sqrt(s / (v.size() - 1));
    };
    INFO("beta: sd " << sd(betas) << " mean se " << mean(beta_se) << "; lambda: sd " << sd(lambdas) << " mean se "
                     << mean(lambda_se));
    CHECK(sd(betas) / mean(beta_se) == Approx(1).margin(0.25));
    CHECK(sd(lambdas) / mean(lambda_se) == Approx(1).margin(0.25));
}

TEST_CASE("fit: no point of a fine grid beats the estimate (brute force)", "[fit]") {
    // Small logs (8 trials), where boundaries and flat likelihoods are common:
    // the fitted log-likelihood is >= the best of a 120 x 120 grid over
    // beta in (0, 6] and lambda in [0, 12] plus lambda = inf.
    const int cases = std::max(5, test::property_cases / 25);
    for (int c = 0; c < cases; ++c) {
        const double lambda_true = c % 3 == 0 ? inf : 0.5 * (c % 7);
        const ChoiceData data = simulated_data(test::property_seed + 7919 * static_cast<std::uint64_t>(c), 8,
                                               {0.3 + 0.2 * (c % 9), lambda_true});
        for (ChoiceModel model : {ChoiceModel::blind, ChoiceModel::sees_robot}) {
            const FitResult r = fit_choice_model(data, model);
            INFO("case " << c << " model " << to_string(model) << " beta " << r.beta.value << " ("
                         << to_string(r.beta.bound) << ") lambda " << r.lambda.value << " ("
                         << to_string(r.lambda.bound) << ") ll " << r.log_likelihood);
            CHECK(r.converged);
            double best = -inf;
            for (int i = 1; i <= 120; ++i) {
                const double beta = 0.05 * i;
                for (int j = 0; j <= 121; ++j) {
                    const double lambda = j == 121 ? inf : 0.1 * j;
                    best = std::max(best, choice_log_likelihood(data, model, {beta, lambda}));
                    if (model == ChoiceModel::blind) break;
                }
            }
            CHECK(r.log_likelihood >= best - 1e-9);
            if (r.beta.bound == Bound::interior && r.lambda.bound != Bound::not_identified)
                CHECK(choice_log_likelihood(data, model, {r.beta.value, r.lambda.value}) ==
                      Approx(r.log_likelihood).epsilon(1e-12));
        }
    }
}

namespace {

/// The choices of `hrc experiment --human boltzmann --beta-choice BETA
/// --beta-choice-spread SPREAD --participants N --seed SEED` (the paper
/// design on the shipped stimuli), resolved against the layouts.
ChoiceData experiment_choices(int participants, std::uint64_t seed, double beta, double spread) {
    std::vector<NamedLayout> layouts = load_layout_dir(test::source_path("data/layouts/paper"));
    ExperimentSettings s;
    s.participants = participants;
    s.seed = seed;
    s.human.kind = HumanKind::boltzmann;
    s.human.beta_choice = beta;
    s.spread.beta_choice = spread;
    s.trial.record_decisions = true;
    return simulated_choices(s, layouts, make_trials(s, layouts), available_cpus(),
                             [] { return make_search_allocator(); });
}

}  // namespace

TEST_CASE("fit: the sees-robot fit converges where the line search can no longer tell better from worse", "[fit]") {
    // 100 blind participants alike (beta 2), seed 9: about 16,000 decisions,
    // log L about -5,000. A line search used to stall here near the maximum
    // (expected gains of 1e-10, below the rounding of log L: 200 iterations,
    // "converged": false); the Newton steps proven to ascend now skip it.
    const ChoiceData data = experiment_choices(100, 9, 2.0, 0.0);
    REQUIRE(data.decisions.size() > 15000);
    const FitResult sees = fit_choice_model(data, ChoiceModel::sees_robot);
    const FitResult blind = fit_choice_model(data, ChoiceModel::blind);
    // The log of `hrc experiment --participants 100 --seed 9 ...`, which stalled.
    CHECK(blind.log_likelihood == Approx(-5151.6772684156322).epsilon(1e-12));
    INFO("beta " << sees.beta.value << " lambda " << sees.lambda.value << " iterations " << sees.iterations);
    CHECK(sees.converged);
    CHECK(sees.iterations <= 12);
    check_maximum(data, sees);
    // This log's maximum is at lambda = 0: the sees-robot fit is the blind fit, exactly.
    CHECK(sees.lambda.bound == Bound::zero);
    CHECK(sees.beta.value == blind.beta.value);
    CHECK(likelihood_ratio_test(blind, sees).p_value == 1);
    // So do the two halves of the log (every other decision).
    for (int half = 0; half < 2; ++half) {
        ChoiceData part;
        for (std::size_t i = static_cast<std::size_t>(half); i < data.decisions.size(); i += 2)
            part.decisions.push_back(data.decisions[i]);
        const FitResult r = fit_choice_model(part, ChoiceModel::sees_robot);
        CHECK(r.converged);
        CHECK(r.iterations <= 12);
        check_maximum(part, r);
    }
}

TEST_CASE("fit: participant-clustered standard errors by hand", "[fit]") {
    // Blind, 8 decisions between distances 1 and 2: participant 1 always near,
    // participant 2 far twice in four. P(far) = 1/4 at beta = ln 3; each near
    // choice scores 1 + p - 1 = 1/4, each far one -3/4: participant scores
    // +1 and -1. Information A = 8 p (1 - p) = 3/2; meat B = 2/(2-1) (1 + 1) =
    // 4; clustered variance B / A^2 = 16/9: se 4/3 (model-based 1/sqrt(3/2)).
    ChoiceData data = two_groups(4, 0, 0, 0);
    for (int i = 0; i < 4; ++i) data.decisions.push_back({{1.0, 2.0}, i < 2 ? 1 : 0, -1});
    data.participant = {1, 1, 1, 1, 2, 2, 2, 2};
    const FitResult r = fit_choice_model(data, ChoiceModel::blind);
    CHECK(r.beta.value == Approx(std::log(3.0)).epsilon(1e-9));
    CHECK(r.participants == 2);
    REQUIRE(r.beta_se_clustered);
    CHECK(*r.beta_se_clustered == Approx(4.0 / 3.0).epsilon(1e-6));
    CHECK(*r.beta.se == Approx(1 / std::sqrt(1.5)).epsilon(1e-6));
    CHECK_FALSE(r.lambda_se_clustered);
    // Without participants (or with one) there is none.
    data.participant.clear();
    CHECK_FALSE(fit_choice_model(data, ChoiceModel::blind).beta_se_clustered);
    data.participant.assign(8, 5);
    CHECK_FALSE(fit_choice_model(data, ChoiceModel::blind).beta_se_clustered);
}

TEST_CASE("fit: clustered standard errors match the model's when decisions are independent", "[fit]") {
    // Every decision its own participant: the sandwich estimates the same
    // variance as the information when the model is right.
    ChoiceData data = simulated_data(test::property_seed, 300, {1.05, 2});
    data.participant.resize(data.decisions.size());
    std::iota(data.participant.begin(), data.participant.end(), 0);
    const FitResult r = fit_choice_model(data, ChoiceModel::sees_robot);
    REQUIRE(r.lambda.bound == Bound::interior);
    REQUIRE(r.beta_se_clustered);
    REQUIRE(r.lambda_se_clustered);
    INFO("beta se " << *r.beta.se << " clustered " << *r.beta_se_clustered << "; lambda se " << *r.lambda.se
                    << " clustered " << *r.lambda_se_clustered);
    CHECK(*r.beta_se_clustered / *r.beta.se == Approx(1).margin(0.2));
    CHECK(*r.lambda_se_clustered / *r.lambda.se == Approx(1).margin(0.2));
}

namespace {

/// A population of participants, each with beta_p = median e^(spread z_p),
/// z_p standard normal, on `trials` layouts of their own of 5 or 6 tasks
/// uniform in [0,10]^2 (a third joint), as simulate() (the robot's random
/// target visible with probability 0.7, avoided with penalty lambda; 0: the
/// blind human): generated directly as decisions, for speed. `avoiders` < 1:
/// each participant has the penalty lambda with that probability, else 0 (a
/// racer; the mixture).
ChoiceData population_data(std::uint64_t seed, int participants, int trials, double median, double spread,
                           double lambda = 0, double avoiders = 1) {
    std::mt19937_64 rng(seed);
    const auto u = [&] { return uniform01(rng); };
    ChoiceData data;
    for (int p = 0; p < participants; ++p) {
        const double beta = median * std::exp(spread * standard_normal(rng));
        const double penalty = avoiders < 1 && u() >= avoiders ? 0.0 : lambda;
        for (int trial = 0; trial < trials; ++trial) {
            const int n = 5 + static_cast<int>(u() * 2);
            std::vector<Vec2> pos;
            std::vector<bool> joint;
            for (int i = 0; i < n; ++i) {
                pos.emplace_back(10 * u(), 10 * u());
                joint.push_back(u() < 1.0 / 3);
            }
            std::vector<int> left(static_cast<std::size_t>(n));
            std::iota(left.begin(), left.end(), 0);
            Vec2 human(10 * u(), 10 * u());
            while (left.size() > 1) {
                const int target = left[static_cast<std::size_t>(u() * static_cast<double>(left.size()))];
                const bool visible = u() < 0.7 && !joint[static_cast<std::size_t>(target)];
                Decision d;
                std::vector<double> w;
                for (std::size_t k = 0; k < left.size(); ++k) {
                    const int g = left[k];
                    d.distance.push_back((pos[static_cast<std::size_t>(g)] - human).norm());
                    if (visible && g == target) d.visible = static_cast<int>(k);
                    w.push_back(std::exp(-beta * (d.distance.back() + (visible && g == target ? penalty : 0.0))));
                }
                d.chosen = categorical(rng, std::span<const double>(w));
                const int chosen = left[static_cast<std::size_t>(d.chosen)];
                data.decisions.push_back(std::move(d));
                data.participant.push_back(p);
                human = pos[static_cast<std::size_t>(chosen)];
                std::erase(left, chosen);
                if (target != chosen && !joint[static_cast<std::size_t>(target)] && u() < 0.5) std::erase(left, target);
            }
        }
    }
    return data;
}

/// The integral over t = ln beta of a participant's likelihood times the
/// normal density of t, by the trapezoid rule on 40,001 points over
/// m +- 12 s (spectrally accurate for this smooth, fast-decaying integrand).
double brute_force_population_ll(const ChoiceData& data, ChoiceModel model, const PopulationParams& params) {
    std::map<int, ChoiceData> people;
    for (std::size_t i = 0; i < data.decisions.size(); ++i)
        people[data.participant[i]].decisions.push_back(data.decisions[i]);
    const double m = std::log(params.beta_median), s = params.beta_spread;
    const int n = 40000;
    const double lo = m - 12 * s, h = 24 * s / n;
    double total = 0;
    for (const auto& [p, person] : people) {
        std::vector<double> a;
        for (int i = 0; i <= n; ++i) {
            const double t = lo + h * i, z = (t - m) / s;
            const double w = (i == 0 || i == n) ? 0.5 : 1.0;
            // The mixture: an avoider's (sees-robot, +inf) and a racer's (blind) likelihood, weighted.
            const double l = model != ChoiceModel::mixture
                                 ? choice_log_likelihood(person, model, {std::exp(t), params.lambda})
                                 : std::log(params.avoiders * std::exp(choice_log_likelihood(
                                                                  person, ChoiceModel::sees_robot,
                                                                  {std::exp(t), std::numeric_limits<double>::infinity()})) +
                                            (1 - params.avoiders) *
                                                std::exp(choice_log_likelihood(person, ChoiceModel::blind, {std::exp(t), 0})));
            a.push_back(std::log(w * h) + l - 0.5 * z * z - std::log(s * std::sqrt(2 * 3.141592653589793)));
        }
        const double amax = *std::max_element(a.begin(), a.end());
        double sum = 0;
        for (double x : a) sum += std::exp(x - amax);
        total += amax + std::log(sum);
    }
    return total;
}

}  // namespace

TEST_CASE("fit: the population likelihood's quadrature against brute-force integration", "[fit][population]") {
    const ChoiceData data = population_data(test::property_seed, 6, 10, 1.3, 0.3, 2);
    for (const auto& [model, params] : {std::pair{ChoiceModel::blind, PopulationParams{1.3, 0.3, 0}},
                                        std::pair{ChoiceModel::blind, PopulationParams{0.6, 1.2, 0}},
                                        std::pair{ChoiceModel::sees_robot, PopulationParams{1.1, 0.4, 1.5}},
                                        std::pair{ChoiceModel::sees_robot, PopulationParams{2.5, 0.05, 4}}}) {
        const double brute = brute_force_population_ll(data, model, params);
        const double quad = population_log_likelihood(data, model, params);
        INFO(to_string(model) << " median " << params.beta_median << " spread " << params.beta_spread << ": brute "
                              << brute << " quadrature (16 nodes) " << quad);
        // The default 16 nodes for spreads up to about 0.5; a wide spread over
        // participants with few decisions needs more (docs/fitting.md).
        const int nodes = params.beta_spread > 1 ? 48 : 16;
        CHECK(std::abs(population_log_likelihood(data, model, params, {nodes}) - brute) < 1e-8);
        if (nodes == 16) CHECK(quad == population_log_likelihood(data, model, params, {16}));
        // Three nodes are not enough: the test can tell.
        if (params.beta_spread > 0.2)
            CHECK(std::abs(population_log_likelihood(data, model, params, {3}) - brute) > 1e-6);
    }
    // Spread 0 is the pooled likelihood.
    CHECK(population_log_likelihood(data, ChoiceModel::sees_robot, {1.3, 0, 2}) ==
          choice_log_likelihood(data, ChoiceModel::sees_robot, {1.3, 2}));
    CHECK_THROWS_AS(population_log_likelihood(data, ChoiceModel::blind, {0, 0.3, 0}), ParameterError);
    CHECK_THROWS_AS(population_log_likelihood(data, ChoiceModel::blind, {1, -0.3, 0}), ParameterError);
    ChoiceData anonymous = data;
    anonymous.participant.clear();
    CHECK_THROWS_WITH(fit_random_effects(anonymous, ChoiceModel::blind), Contains("participant"));
}

namespace {

struct Coverage {
    bool median = false, spread = false;
};

/// Fits the population model to 196 participants x 45 trials (about 35,000
/// decisions) with median 1.3 and spread 0.3; checks the estimate, its
/// standard errors against finite differences, and the maximum.
Coverage check_population_recovery(std::uint64_t seed) {
    const ChoiceData data = population_data(seed, 196, 45, 1.3, 0.3);
    const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::blind);
    INFO("seed " << seed << ": median " << r.beta_median.value << " se " << r.beta_median.se.value_or(-1)
                 << ", spread " << r.beta_spread.value << " se " << r.beta_spread.se.value_or(-1) << ", iterations "
                 << r.iterations);
    CHECK(r.converged);
    CHECK(r.participants == 196);
    REQUIRE(r.beta_spread.bound == Bound::interior);
    REQUIRE(r.beta_median.se);
    REQUIRE(r.beta_spread.se);
    CHECK(std::abs(r.beta_median.value / 1.3 - 1) < 0.1);
    CHECK(std::abs(r.beta_spread.value - 0.3) < 0.08);
    const double ll =
        population_log_likelihood(data, ChoiceModel::blind, {r.beta_median.value, r.beta_spread.value, 0});
    CHECK(r.log_likelihood == Approx(ll).epsilon(1e-13));
    CHECK(r.aic == Approx(4 - 2 * ll));
    // The observed information by central differences of the log-likelihood
    // in (ln median, spread), step 1e-3: the same standard errors within 2%.
    const double m = std::log(r.beta_median.value), s = r.beta_spread.value, e = 1e-3;
    const auto f = [&](double dm, double ds) {
        return population_log_likelihood(data, ChoiceModel::blind, {std::exp(m + dm), s + ds, 0});
    };
    const double f0 = f(0, 0);
    const double hmm = (f(e, 0) - 2 * f0 + f(-e, 0)) / (e * e), hss = (f(0, e) - 2 * f0 + f(0, -e)) / (e * e);
    const double hms = (f(e, e) - f(e, -e) - f(-e, e) + f(-e, -e)) / (4 * e * e);
    const double det = hmm * hss - hms * hms;
    CHECK(r.beta_median.value * std::sqrt(-hss / det) == Approx(*r.beta_median.se).epsilon(0.02));
    CHECK(std::sqrt(-hmm / det) == Approx(*r.beta_spread.se).epsilon(0.02));
    CHECK(f(e, 0) < f0);
    CHECK(f(-e, 0) < f0);
    CHECK(f(0, e) < f0);
    CHECK(f(0, -e) < f0);
    // The pooled fit underestimates the uncertainty of a population: its
    // clustered standard error is the larger.
    const FitResult pooled = fit_choice_model(data, ChoiceModel::blind);
    REQUIRE(pooled.beta_se_clustered);
    CHECK(*pooled.beta_se_clustered > 1.5 * *pooled.beta.se);
    return {std::abs(r.beta_median.value - 1.3) < 1.96 * *r.beta_median.se,
            std::abs(r.beta_spread.value - 0.3) < 1.96 * *r.beta_spread.se};
}

}  // namespace

TEST_CASE("fit: the population model's median and spread are recovered", "[fit][population][recovery][large]") {
    int median = 0, spread = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const Coverage c = check_population_recovery(test::property_seed * 100 + seed);
        median += c.median;
        spread += c.spread;
    }
    // 95% intervals: at least 2 of 3 cover (fails by chance with probability 0.7%).
    CHECK(median >= 2);
    CHECK(spread >= 2);
}

// Not in the default run (hidden tag): hrc_tests "[coverage]". The 95%
// intervals must cover the truth on at least 90% of the seeds, 72 of seeds 1
// to 80 (docs/fitting.md): at nominal coverage that fails by chance with
// probability 0.02; 18 of 20 seeds, the same 90%, would fail with 0.075.
TEST_CASE("fit: the population model's standard errors cover the truth on 90% of 80 seeds", "[.coverage]") {
    int median = 0, spread = 0;
    for (std::uint64_t seed = 1; seed <= 80; ++seed) {
        const Coverage c = check_population_recovery(seed);
        median += c.median;
        spread += c.spread;
        if (seed % 20 == 0)
            WARN("95% intervals covering the truth in seeds 1 to " << seed << ": median " << median << ", spread "
                                                                  << spread);
    }
    CHECK(median >= 72);
    CHECK(spread >= 72);
}

TEST_CASE("fit: the population model with the sees-robot human and at spread 0", "[fit][population]") {
    SECTION("sees-robot, lambda 2") {
        const ChoiceData data = population_data(test::property_seed + 11, 100, 30, 1.3, 0.3, 2);
        const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::sees_robot);
        INFO("median " << r.beta_median.value << " spread " << r.beta_spread.value << " lambda " << r.lambda.value
                       << " se " << r.lambda.se.value_or(-1));
        CHECK(r.converged);
        REQUIRE(r.lambda.bound == Bound::interior);
        REQUIRE(r.lambda.se);
        CHECK(std::abs(r.lambda.value - 2) < 3 * *r.lambda.se);
        CHECK(std::abs(r.beta_median.value / 1.3 - 1) < 0.1);
        CHECK(r.parameters == 3);
        CHECK(r.log_likelihood == Approx(population_log_likelihood(data, ChoiceModel::sees_robot,
                                                                   {r.beta_median.value, r.beta_spread.value,
                                                                    r.lambda.value}))
                                      .epsilon(1e-13));
        const RandomEffectsResult blind = fit_random_effects(data, ChoiceModel::blind);
        CHECK(likelihood_ratio_test(blind, r).p_value < 1e-6);
    }
    SECTION("blind data: lambda = 0 is the blind population fit") {
        const ChoiceData data = population_data(test::property_seed + 12, 60, 20, 1.3, 0.3, 0);
        const RandomEffectsResult sees = fit_random_effects(data, ChoiceModel::sees_robot);
        const RandomEffectsResult blind = fit_random_effects(data, ChoiceModel::blind);
        if (sees.lambda.bound == Bound::zero) {
            CHECK(sees.beta_median.value == blind.beta_median.value);
            CHECK(sees.log_likelihood == blind.log_likelihood);
            CHECK(likelihood_ratio_test(blind, sees).statistic == 0);
        } else {
            CHECK(sees.log_likelihood >= blind.log_likelihood);
        }
    }
    SECTION("participants alike: the spread goes to 0 gracefully") {
        for (std::uint64_t seed = 1; seed <= 4; ++seed) {
            const ChoiceData data = population_data(test::property_seed * 10 + seed, 60, 20, 1.3, 0);
            const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::blind);
            INFO("seed " << seed << ": spread " << r.beta_spread.value << " (" << to_string(r.beta_spread.bound)
                         << ")");
            CHECK(r.converged);
            CHECK(r.beta_spread.value < 0.08);
            const FitResult pooled = fit_choice_model(data, ChoiceModel::blind);
            if (r.beta_spread.bound == Bound::zero) {
                CHECK(r.beta_median.value == pooled.beta.value);
                CHECK(r.beta_median.se == pooled.beta.se);
                CHECK(r.log_likelihood == pooled.log_likelihood);
            } else {
                CHECK(r.log_likelihood >= pooled.log_likelihood - 1e-9);
            }
        }
    }
}

// ---- The mixture of avoiders and racers (docs/fitting.md "Avoiders and racers").

TEST_CASE("fit: the mixture's likelihood against brute-force integration", "[fit][population][mixture][large]") {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const ChoiceData data = population_data(test::property_seed + 21, 8, 10, 1.3, 0.3, inf, 0.5);
    for (const PopulationParams& params :
         {PopulationParams{1.3, 0.3, inf, 0.5}, PopulationParams{0.8, 0.6, inf, 0.1}, PopulationParams{2, 0.2, inf, 0.9}}) {
        const double brute = brute_force_population_ll(data, ChoiceModel::mixture, params);
        INFO("median " << params.beta_median << " spread " << params.beta_spread << " avoiders " << params.avoiders
                       << ": brute " << brute);
        CHECK(std::abs(population_log_likelihood(data, ChoiceModel::mixture, params, {32}) - brute) < 1e-8);
    }
    // The fraction's ends are the two models.
    CHECK(population_log_likelihood(data, ChoiceModel::mixture, {1.3, 0.3, inf, 0}) ==
          Approx(population_log_likelihood(data, ChoiceModel::blind, {1.3, 0.3, 0})).epsilon(1e-13));
    ChoiceData avoiding = population_data(test::property_seed + 22, 8, 10, 1.3, 0.3, inf, 1);
    CHECK(population_log_likelihood(avoiding, ChoiceModel::mixture, {1.3, 0.3, inf, 1}) ==
          Approx(population_log_likelihood(avoiding, ChoiceModel::sees_robot, {1.3, 0.3, inf})).epsilon(1e-13));
    // A participant who chose a visible target is no avoider.
    CHECK(population_log_likelihood(data, ChoiceModel::mixture, {1.3, 0.3, inf, 1}) == -inf);
    // At spread 0: each participant's mixture at one beta, by hand.
    double by_hand = 0;
    std::map<int, ChoiceData> people;
    for (std::size_t i = 0; i < data.decisions.size(); ++i) people[data.participant[i]].decisions.push_back(data.decisions[i]);
    for (const auto& [p, person] : people)
        by_hand += std::log(0.3 * std::exp(choice_log_likelihood(person, ChoiceModel::sees_robot, {1.3, inf})) +
                            0.7 * std::exp(choice_log_likelihood(person, ChoiceModel::blind, {1.3, 0})));
    CHECK(population_log_likelihood(data, ChoiceModel::mixture, {1.3, 0, inf, 0.3}) == Approx(by_hand).epsilon(1e-13));
    CHECK_THROWS_WITH(population_log_likelihood(data, ChoiceModel::mixture, {1.3, 0.3, inf, 1.5}), Contains("avoiders"));
    // The mixture is no model of single decisions.
    CHECK_THROWS_WITH(fit_choice_model(data, ChoiceModel::mixture), Contains("fit_random_effects"));
    CHECK_THROWS_AS(choice_log_likelihood(data, ChoiceModel::mixture, {1, inf}), ParameterError);
    CHECK_THROWS_AS(choice_probabilities(data.decisions[0], ChoiceModel::mixture, {1, inf}), ParameterError);
    CHECK(parse_choice_model("mixture") == ChoiceModel::mixture);
    CHECK(to_string(ChoiceModel::mixture) == "mixture");
}

TEST_CASE("fit: the mixture's fraction, median and spread are recovered", "[fit][population][mixture][recovery][large]") {
    constexpr double inf = std::numeric_limits<double>::infinity();
    // 196 participants x 45 trials, half of them avoiders (drawn: the
    // estimate is of the population's fraction, the SE counts the draw).
    const ChoiceData data = population_data(test::property_seed + 23, 196, 45, 1.3, 0.3, inf, 0.5);
    const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::mixture);
    INFO("median " << r.beta_median.value << " spread " << r.beta_spread.value << " avoiders " << r.avoiders.value
                   << " se " << r.avoiders.se.value_or(-1) << ", iterations " << r.iterations);
    CHECK(r.converged);
    CHECK(r.parameters == 3);
    CHECK(r.lambda.bound == Bound::fixed);
    CHECK(r.lambda.value == inf);
    REQUIRE(r.avoiders.bound == Bound::interior);
    REQUIRE(r.avoiders.se);
    REQUIRE(r.beta_median.se);
    REQUIRE(r.beta_spread.se);
    CHECK(std::abs(r.avoiders.value - 0.5) < 3 * *r.avoiders.se);
    CHECK(std::abs(r.beta_median.value / 1.3 - 1) < 0.1);
    CHECK(std::abs(r.beta_spread.value - 0.3) < 0.08);
    const double m = std::log(r.beta_median.value), s = r.beta_spread.value, q = r.avoiders.value;
    const auto f = [&](double dm, double ds, double dq) {
        return population_log_likelihood(data, ChoiceModel::mixture, {std::exp(m + dm), s + ds, inf, q + dq});
    };
    const double f0 = f(0, 0, 0);
    CHECK(r.log_likelihood == Approx(f0).epsilon(1e-13));
    CHECK(r.aic == Approx(6 - 2 * f0));
    // The maximum, and the SEs against the observed information by central
    // differences in (ln median, spread, fraction), step 1e-3.
    const double e = 1e-3;
    const std::array<std::array<double, 3>, 3> unit = {{{e, 0, 0}, {0, e, 0}, {0, 0, e}}};
    double h[3][3];
    for (int a = 0; a < 3; ++a) {
        const auto& ua = unit[static_cast<std::size_t>(a)];
        CHECK(f(ua[0], ua[1], ua[2]) < f0);
        CHECK(f(-ua[0], -ua[1], -ua[2]) < f0);
        for (int b = 0; b < 3; ++b) {
            const auto& ub = unit[static_cast<std::size_t>(b)];
            h[a][b] = (f(ua[0] + ub[0], ua[1] + ub[1], ua[2] + ub[2]) - f(ua[0] - ub[0], ua[1] - ub[1], ua[2] - ub[2]) -
                       f(-ua[0] + ub[0], -ua[1] + ub[1], -ua[2] + ub[2]) +
                       f(-ua[0] - ub[0], -ua[1] - ub[1], -ua[2] - ub[2])) /
                      (4 * e * e);
        }
    }
    // The diagonal of (-h)^-1 by cofactors.
    const auto minor = [&](int i, int j) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
        return h[i1][j1] * h[i2][j2] - h[i1][j2] * h[i2][j1];
    };
    const double det = h[0][0] * minor(0, 0) + h[0][1] * minor(0, 1) + h[0][2] * minor(0, 2);
    const auto variance = [&](int i) { return -minor(i, i) / det; };  // (-h)^-1 = -(h^-1)
    CHECK(r.beta_median.value * std::sqrt(variance(0)) == Approx(*r.beta_median.se).epsilon(0.02));
    CHECK(std::sqrt(variance(1)) == Approx(*r.beta_spread.se).epsilon(0.02));
    CHECK(std::sqrt(variance(2)) == Approx(*r.avoiders.se).epsilon(0.02));
    // Against each end: the mixture is far more likely than either.
    const RandomEffectsResult blind = fit_random_effects(data, ChoiceModel::blind);
    CHECK(blind.avoiders.value == 0);
    CHECK(blind.avoiders.bound == Bound::fixed);
    CHECK(likelihood_ratio_test(blind, r).p_value < 1e-6);
    CHECK(r.log_likelihood > fit_random_effects(data, ChoiceModel::sees_robot).log_likelihood);
}

TEST_CASE("fit: the mixture's boundaries are decided exactly", "[fit][population][mixture]") {
    constexpr double inf = std::numeric_limits<double>::infinity();
    SECTION("everyone avoids: the fraction is 1, the sees-robot population at +inf") {
        const ChoiceData data = population_data(test::property_seed + 24, 60, 20, 1.3, 0.3, inf, 1);
        const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::mixture);
        const RandomEffectsResult sees = fit_random_effects(data, ChoiceModel::sees_robot);
        CHECK(r.avoiders.bound == Bound::one);
        CHECK(r.avoiders.value == 1);
        CHECK(r.beta_median.value == sees.beta_median.value);
        CHECK(r.log_likelihood == sees.log_likelihood);
        CHECK(r.parameters == 3);
    }
    SECTION("everyone races: the fraction is 0 (the blind population) or small") {
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            const ChoiceData data = population_data(test::property_seed * 10 + 30 + seed, 60, 20, 1.3, 0.3, 0, 1);
            const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::mixture);
            const RandomEffectsResult blind = fit_random_effects(data, ChoiceModel::blind);
            INFO("seed " << seed << ": avoiders " << r.avoiders.value << " (" << to_string(r.avoiders.bound) << ")");
            CHECK(r.converged);
            if (r.avoiders.bound == Bound::zero) {
                CHECK(r.avoiders.value == 0);
                CHECK(r.log_likelihood == blind.log_likelihood);
                CHECK(likelihood_ratio_test(blind, r).statistic == 0);
                CHECK(likelihood_ratio_test(blind, r).p_value == 1);
            } else {
                REQUIRE(r.avoiders.bound == Bound::interior);
                CHECK(r.avoiders.value < 0.2);
                CHECK(r.log_likelihood >= blind.log_likelihood);
            }
        }
    }
    SECTION("no visible target: the fraction is not identified") {
        ChoiceData data = population_data(test::property_seed + 25, 30, 10, 1.3, 0.3, 0, 1);
        for (Decision& d : data.decisions) d.visible = -1;
        const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::mixture);
        CHECK(r.avoiders.bound == Bound::not_identified);
        CHECK(r.log_likelihood == fit_random_effects(data, ChoiceModel::blind).log_likelihood);
    }
    SECTION("participants alike: the spread on its boundary, the fraction still estimated") {
        const ChoiceData data = population_data(test::property_seed + 26, 120, 30, 1.3, 0, inf, 0.5);
        const RandomEffectsResult r = fit_random_effects(data, ChoiceModel::mixture);
        INFO("spread " << r.beta_spread.value << " (" << to_string(r.beta_spread.bound) << "), avoiders "
                       << r.avoiders.value << " se " << r.avoiders.se.value_or(-1));
        CHECK(r.converged);
        CHECK(r.beta_spread.value < 0.08);
        REQUIRE(r.avoiders.bound == Bound::interior);
        REQUIRE(r.avoiders.se);
        CHECK(std::abs(r.avoiders.value - 0.5) < 3 * *r.avoiders.se);
        // At the estimate no nearby fraction or median is more likely.
        const double spread = r.beta_spread.bound == Bound::zero ? 0.0 : r.beta_spread.value;
        const auto f = [&](double median, double q) {
            return population_log_likelihood(data, ChoiceModel::mixture, {median, spread, inf, q});
        };
        const double f0 = f(r.beta_median.value, r.avoiders.value);
        CHECK(r.log_likelihood == Approx(f0).epsilon(1e-9));
        for (double d : {-1e-3, 1e-3}) {
            CHECK(f(r.beta_median.value * (1 + d), r.avoiders.value) < f0);
            CHECK(f(r.beta_median.value, r.avoiders.value + d) < f0);
        }
    }
}

TEST_CASE("fit: hrc fit's selections of models, whole and by participant", "[fit]") {
    CHECK(parse_choice_models("both") == std::vector<ChoiceModel>{ChoiceModel::blind, ChoiceModel::sees_robot});
    CHECK(parse_choice_models("all").size() == 3);
    CHECK(parse_choice_models("sees-robot") == std::vector<ChoiceModel>{ChoiceModel::sees_robot});
    CHECK_THROWS_AS(parse_choice_models("blnd"), ParameterError);

    std::vector<ChoiceRecord> log = tiny_log();
    for (ChoiceRecord r : tiny_log()) {  // a second participant: the same decisions, the other choice at D0
        r.participant = 7;
        if (r.decision == 0 && r.chosen == "a") r.chosen = "b";
        log.push_back(r);
    }
    const std::vector<Layout> layouts = {tiny_layout()};
    const ChoiceData data = prepare_choices(log, layouts, "log");
    const FitReport both = fit_choices(log, layouts, "log", parse_choice_models("both"));
    CHECK(both.records == static_cast<int>(log.size()));
    REQUIRE(both.models.size() == 2);
    CHECK(both.models[0].beta.value == fit_choice_model(data, ChoiceModel::blind).beta.value);
    CHECK(both.models[1].log_likelihood == fit_choice_model(data, ChoiceModel::sees_robot).log_likelihood);
    REQUIRE(both.lr);
    CHECK(both.lr->statistic == likelihood_ratio_test(both.models[0], both.models[1]).statistic);
    CHECK(!fit_choices(log, layouts, "log", parse_choice_models("blind")).lr);
    CHECK_THROWS_AS(fit_choices(log, layouts, "log", parse_choice_models("all")), ParameterError);

    const auto by = fit_choices_by_participant(log, layouts, "log", parse_choice_models("blind"));
    REQUIRE(by.size() == 2);
    CHECK(by[0].first == 0);
    CHECK(by[1].first == 7);
    const std::vector<ChoiceRecord> seventh(log.begin() + static_cast<std::ptrdiff_t>(tiny_log().size()), log.end());
    CHECK(by[1].second.models[0].beta.value ==
          fit_choice_model(prepare_choices(seventh, layouts, "log"), ChoiceModel::blind).beta.value);
    CHECK(by[1].second.records == static_cast<int>(seventh.size()));

    const PopulationFitReport population = fit_population(log, layouts, "log", parse_choice_models("all"));
    REQUIRE(population.models.size() == 3);
    CHECK(population.lr);
    CHECK(population.lr_mixture);
    CHECK(population.models[2].model == ChoiceModel::mixture);
}

TEST_CASE("fit: a caller's stop ends every fit with Stopped, and one never set changes nothing", "[fit]") {
    const ChoiceData data = population_data(test::property_seed + 13, 30, 10, 1.3, 0.3, 2, 0.6);
    const std::atomic<bool> go{false}, stop{true};
    FitOptions pooled;
    RandomEffectsOptions population;
    for (ChoiceModel m : {ChoiceModel::blind, ChoiceModel::sees_robot, ChoiceModel::mixture}) {
        INFO(to_string(m));
        population.stop = &go;
        const RandomEffectsResult free = fit_random_effects(data, m);
        const RandomEffectsResult watched = fit_random_effects(data, m, population);
        CHECK(watched.log_likelihood == free.log_likelihood);  // bit for bit
        CHECK(watched.beta_median.value == free.beta_median.value);
        CHECK(watched.beta_spread.value == free.beta_spread.value);
        CHECK(watched.iterations == free.iterations);
        population.stop = &stop;
        CHECK_THROWS_AS(fit_random_effects(data, m, population), Stopped);
        if (m == ChoiceModel::mixture) continue;
        pooled.stop = &go;
        CHECK(fit_choice_model(data, m, pooled).log_likelihood == fit_choice_model(data, m).log_likelihood);
        pooled.stop = &stop;
        CHECK_THROWS_AS(fit_choice_model(data, m, pooled), Stopped);
    }
    // What hrc fit runs: the selections, whole, by participant and as a population.
    std::vector<ChoiceRecord> log = tiny_log();
    for (ChoiceRecord r : tiny_log()) {
        r.participant = 7;
        if (r.decision == 0 && r.chosen == "a") r.chosen = "b";
        log.push_back(r);
    }
    const std::vector<Layout> layouts = {tiny_layout()};
    const auto both = parse_choice_models("both");
    CHECK_THROWS_AS(fit_choices(log, layouts, "log", both, pooled), Stopped);
    CHECK_THROWS_AS(fit_choices_by_participant(log, layouts, "log", both, pooled), Stopped);
    CHECK_THROWS_AS(fit_population(log, layouts, "log", parse_choice_models("all"), population), Stopped);
    pooled.stop = &go;
    CHECK(fit_choices(log, layouts, "log", both, pooled).models[1].log_likelihood ==
          fit_choices(log, layouts, "log", both).models[1].log_likelihood);
}
