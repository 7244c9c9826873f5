// Fitting the human's choice model (docs/fitting.md): hand-computed
// likelihoods and estimates, recovery of known parameters from simulated
// choices, and the maximum's properties.

#include "hrc/io/choices.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/fit.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/random.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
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
        const FitResult r = fit_choice_model(ChoiceData{{}, 3}, ChoiceModel::blind);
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
        layout.name = "L" + std::to_string(trial);
        const int n = 5 + static_cast<int>(u() * 4);
        for (int i = 0; i < n; ++i)
            layout.tasks.push_back({"t" + std::to_string(i), u() < 1.0 / 3 ? TaskKind::joint : TaskKind::single,
                                    Vec2(10 * u(), 10 * u())});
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
    const auto trials = make_trials(s, layouts);
    std::vector<std::vector<ChoiceRecord>> rows(trials.size());
    RunCallbacks cb;
    cb.on_row = [&](std::size_t i, const TrialRow& row) {
        rows[i] = choice_records(layouts[static_cast<std::size_t>(row.spec.layout)].layout, row.spec, row.layout_name,
                                 row.result.decisions);
    };
    run_trials(
        s, layouts, trials, available_cpus(), [] { return make_search_allocator(); }, cb);
    std::vector<ChoiceRecord> records;
    for (auto& r : rows) records.insert(records.end(), r.begin(), r.end());
    std::vector<Layout> named;
    for (auto& l : layouts) {
        l.layout.name = l.name;
        named.push_back(std::move(l.layout));
    }
    return prepare_choices(records, named, "experiment");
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
