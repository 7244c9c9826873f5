// hrc header-only (tests/consumer/header_only.sh): this program includes the
// umbrella header and calls the core, with nothing built or linked but the
// standard library (and Eigen's headers). header_only_second.cpp includes the
// same headers in a second translation unit, so a definition that is not
// inline fails to link. The consumer test builds the same program against
// the installed, precompiled hrc::hrc; both must print the same text.
// Every check knows its answer: a hand computation or a property.

#include <hrc/hrc.hpp>
// Opt-in, not in hrc.hpp: the fit (choice_probabilities below) and the
// calibration, included in both units so that their definitions are checked too.
#include <hrc/calibration.hpp>
#include <hrc/fit.hpp>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

// Defined in header_only_second.cpp: hrc::find_task from the other translation unit.
int find_in_second_unit(const hrc::Layout& layout, const std::string& id);

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
    std::cout << (ok ? "ok   " : "FAIL ") << what << "\n";
    failures += ok ? 0 : 1;
}

}  // namespace

int main() {
    std::cout.precision(17);

    // A layout built in code (docs/model.md §1): two single tasks and a joint one.
    hrc::Layout layout;
    layout.name = "in-code";
    layout.human = {0, 0};
    layout.robot = {10, 0};
    layout.tasks = {{"east", hrc::TaskKind::single, {10, 0}},
                    {"west", hrc::TaskKind::single, {-10, 0}},
                    {"north", hrc::TaskKind::joint, {0, 10}}};
    hrc::validate_layout(layout);
    check(hrc::find_task(layout, "west") == 1 && find_in_second_unit(layout, "north") == 2 &&
              hrc::find_task(layout, "none") == -1,
          "find_task in both translation units");
    hrc::Layout twin = layout;
    twin.tasks[1].id = "east";
    try {
        hrc::validate_layout(twin);
        check(false, "a duplicate id is rejected");
    } catch (const hrc::InputError& e) {
        check(std::string(e.what()) == "layout: tasks[1].id \"east\" is a duplicate", "duplicate id: " +
              std::string(e.what()));
    }

    // Motion (docs/model.md §2): a 3-4-5 straight path and a curved one.
    const hrc::Path straight = hrc::straight_path({0, 0}, {3, 4});
    check(straight.length() == 5 && (straight.position_at(2.5) - hrc::Vec2(1.5, 2)).norm() < 1e-15,
          "straight path: length 5, midpoint (1.5, 2)");
    const hrc::Path curved = hrc::make_path({0, 0}, {10, 0}, hrc::side_left);
    const hrc::Trajectory samples = hrc::sample_path(curved, 1.0, 0.5);
    check(curved.length() > 10 && samples.back().pos == hrc::Vec2(10, 0) &&
              std::abs(samples.back().t - curved.length()) < 1e-12,
          "curved path: longer than the chord, sampled to its target at t = length");
    std::cout << "curved length " << curved.length() << ", " << samples.size() << " samples\n";

    // Goal inference (docs/model.md §4) over the points of a walk toward "east".
    std::vector<hrc::Vec2> goals;
    for (const hrc::Task& t : layout.tasks) goals.push_back(t.pos);
    std::vector<hrc::Vec2> walk;
    for (int k = 0; k <= 8; ++k) walk.emplace_back(0.5 * k, 0.0);
    const hrc::BeliefTrace belief = hrc::infer_trajectory(goals, walk);
    double sum = 0;
    for (double p : belief.row(belief.steps() - 1)) sum += p;
    bool rising = true;
    for (std::size_t k = 1; k < belief.steps(); ++k) rising = rising && belief.row(k)[0] > belief.row(k - 1)[0];
    check(belief.row(0)[0] == 1.0 / 3 && rising && belief.map.back() == 0 && belief.row(belief.steps() - 1)[0] > 0.95 &&
              std::abs(sum - 1) < 1e-12,
          "inference: uniform prior, rises at every step toward the goal walked to, sums to 1");
    std::cout << "P(east) after the walk " << belief.row(belief.steps() - 1)[0] << "\n";

    // Seeds, trials and shards (docs/model.md §3.7, §8).
    hrc::ExperimentSettings settings;
    settings.participants = 2;
    const std::vector<hrc::NamedLayout> layouts = {{"in-code", layout}};
    const std::vector<hrc::TrialSpec> trials = hrc::make_trials(settings, layouts);
    check(trials.size() == 6 && trials[0].seed <= hrc::max_seed &&
              trials[0].seed == hrc::trial_seed(1, 0, "in-code", hrc::RobotKind::fixed),
          "make_trials: 2 participants x 3 robots, seeds from trial_seed");
    check(hrc::shard_range(10, hrc::parse_shard("2/3")) == std::pair<std::size_t, std::size_t>(3, 6),
          "shard 2/3 of 10 trials is [3, 6)");
    std::cout << "first trial seed " << trials[0].seed << "\n";

    // Stimuli (docs/model.md §9): a generated layout and the movement side rule.
    hrc::GenerationSettings generation;
    generation.count = 1;
    const hrc::Layout generated = hrc::generate_layout(generation, 1);
    hrc::validate_layout(generated);
    check(generated.name == "candidate-001" && generated.tasks.size() >= 5,
          "generate_layout: candidate-001, valid");
    std::cout << "candidate-001 task 0 at " << generated.tasks[0].pos.x() << ", " << generated.tasks[0].pos.y()
              << "; side " << static_cast<int>(hrc::movement_side(generated, -1, 0)) << "\n";

    // The choice model (docs/fitting.md): two equidistant tasks are equally likely.
    hrc::Decision decision;
    decision.distance = {2.0, 2.0, 5.0};
    const std::vector<double> p = hrc::choice_probabilities(decision, hrc::ChoiceModel::blind, {});
    check(p[0] == p[1] && p[0] > p[2] && std::abs(p[0] + p[1] + p[2] - 1) < 1e-15,
          "choice probabilities: ties equal, nearer likelier, sum 1");

    std::cout << (failures == 0 ? "all passed" : "FAILED") << "\n";
    return failures == 0 ? 0 : 1;
}
