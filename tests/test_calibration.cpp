// Calibration by the paper's estimator (include/hrc/calibration.hpp,
// docs/model.md §8.4): the bracket it returns, its determinism, and the
// median it finds where the answer is known.

#include "hrc/calibration.hpp"
#include "hrc/error.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace hrc;

namespace {

// A small pilot on random layouts: quick, and enough decisions to tell.
std::vector<NamedLayout> pilot_layouts(int count) {
    std::mt19937_64 rng(test::property_seed + 31);
    std::vector<NamedLayout> layouts;
    for (int i = 0; i < count; ++i) {
        std::string name = "pilot-";
        name += std::to_string(i);  // not "pilot-" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
        layouts.push_back({name, test::random_layout(rng, 6, 0.3)});
    }
    return layouts;
}

const AllocatorFactory search = [] { return make_search_allocator(); };

}  // namespace

TEST_CASE("calibration: a pilot is every participant on every layout with its robot, or with all four", "[calibration]") {
    const auto layouts = pilot_layouts(3);
    PilotDesign pilot;
    pilot.settings.participants = 5;
    pilot.robot = RobotKind::reactive;
    const auto one = pilot_trials(pilot, layouts);
    REQUIRE(one.size() == 5 * 3);
    for (const TrialSpec& t : one) CHECK(t.robot == RobotKind::reactive);
    pilot.robot.reset();
    const auto all = pilot_trials(pilot, layouts);
    CHECK(all.size() == 5 * 3 * 4);
    // The same participant, layout and robot has the same seed in both.
    for (const TrialSpec& t : one) {
        const auto same = std::find_if(all.begin(), all.end(), [&](const TrialSpec& u) {
            return u.participant == t.participant && u.layout == t.layout && u.robot == t.robot;
        });
        REQUIRE(same != all.end());
        CHECK(same->seed == t.seed);
    }
}

TEST_CASE("calibration: the estimator's crossing is bracketed, deterministic, and the blind human's own beta",
          "[calibration]") {
    const auto layouts = pilot_layouts(4);
    PilotDesign pilot;
    pilot.robot = RobotKind::fixed;
    pilot.settings.participants = 40;
    pilot.settings.human.kind = HumanKind::boltzmann;
    pilot.settings.spread.beta_choice = 0;
    CalibrationOptions options;
    options.target = 1.05;
    options.lower = 0.3;
    options.upper = 4;
    options.tolerance = 1e-3;
    options.jobs = 2;
    const CalibrationResult r = calibrate_beta_choice(pilot, layouts, options, search);
    // The bracket's ends straddle the target (run again, independently of the search).
    const double below = pilot_estimate(pilot, layouts, r.median / (1 + options.tolerance), 1, search).beta.value;
    const double above = pilot_estimate(pilot, layouts, r.median * (1 + options.tolerance), 1, search).beta.value;
    CHECK(below < options.target);
    CHECK(above >= options.target);
    // The fit reported is the pilot's at the median.
    CHECK(r.fit.beta.value == pilot_estimate(pilot, layouts, r.median, 1, search).beta.value);
    CHECK(r.trials == 40 * 4);
    // Bisection: both ends, about log2(ln(4 / 0.3) / 1e-3) = 11.3 halvings, the
    // median and the two points of the slope.
    CHECK(r.evaluations.size() == 2 + 12 + 3);
    // The model is the truth here (blind humans alike, a blind fit): the
    // estimator is consistent, so the median is the target within its error.
    REQUIRE(r.fit.beta.se.has_value());
    CHECK(std::abs(r.median - options.target) < 4 * r.median_se);
    CHECK(r.slope == Approx(1).margin(0.3));
    // Deterministic: the same settings, the same answer at any thread count.
    options.jobs = 1;
    const CalibrationResult again = calibrate_beta_choice(pilot, layouts, options, search);
    CHECK(again.median == r.median);
    CHECK(again.fit.beta.value == r.fit.beta.value);
}

TEST_CASE("calibration: humans who see the robot and differ need a higher median", "[calibration][large]") {
    // The sees-robot human avoids the robot's visible target: its choices look
    // less distance-driven to the blind model, and a spread of betas pooled
    // reads lower than their median (docs/model.md §8.4).
    // (A coarse bracket: the sanitizer build runs this too, at a tenth of the speed.)
    const auto layouts = pilot_layouts(4);
    PilotDesign pilot;
    pilot.settings.participants = 30;
    pilot.settings.spread.beta_choice = 0.3;
    CalibrationOptions options;
    options.lower = 0.5;
    options.upper = 4;
    options.tolerance = 2e-2;
    options.jobs = 2;
    const CalibrationResult r = calibrate_beta_choice(pilot, layouts, options, search);
    CHECK(r.median > options.target);
    CHECK(pilot_estimate(pilot, layouts, options.target, 2, search).beta.value < options.target);
}

TEST_CASE("calibration: options out of range and an unbracketed target are errors", "[calibration]") {
    const auto layouts = pilot_layouts(2);
    PilotDesign pilot;
    pilot.settings.participants = 4;
    CalibrationOptions options;
    options.target = 0;
    CHECK_THROWS_AS(calibrate_beta_choice(pilot, layouts, options, search), ParameterError);
    options = {};
    options.lower = 2, options.upper = 1;
    CHECK_THROWS_AS(calibrate_beta_choice(pilot, layouts, options, search), ParameterError);
    options = {};
    options.tolerance = 0;
    CHECK_THROWS_AS(calibrate_beta_choice(pilot, layouts, options, search), ParameterError);
    options = {};
    options.lower = 5, options.upper = 6;  // every estimate above 1.05
    CHECK_THROWS_WITH(calibrate_beta_choice(pilot, layouts, options, search), Catch::Contains("is not between them"));
}
