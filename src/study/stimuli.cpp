// The study's layouts (docs/study.md): the stimuli, the practice layouts and
// the completion times the bonus compares with.

#include "hrc/study/stimuli.hpp"

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/parallel.hpp"
#include "hrc/stimuli.hpp"
#include "hrc/study/design.hpp"

#include <algorithm>
#include <memory>
#include <string>

namespace hrc::study {

Stimuli load_stimuli(const std::filesystem::path& dir, int jobs) {
    Stimuli s;
    s.main = load_layout_dir(dir);
    const int n = static_cast<int>(s.main.size());
    if (n < 9 || n % 3 != 0)
        throw InputError(dir.string() +
                         ": the study needs a multiple of 3 stimulus layouts, at least 9 (the paper's "
                         "15); the folder has " +
                         std::to_string(n));
    // The practice trials' layouts: generated (docs/model.md §9.1) from their
    // own seed, so none of them is a stimulus.
    GenerationSettings practice;
    practice.seed = 4;
    practice.count = practice_trials;
    practice.prefix = "practice";
    for (int k = 1; k <= practice_trials; ++k) {
        Layout l = generate_layout(practice, k);
        s.practice.push_back({generated_layout_name(practice.prefix, k), l});
    }
    // The bonus compares a time with all the times achievable with that robot
    // on that layout (the paper's footnote): the decision tree's leaves.
    std::vector<std::pair<int, RobotKind>> keys;
    for (int l = 0; l < n; ++l)
        for (RobotKind r : all_robot_kinds) keys.emplace_back(l, r);
    std::vector<std::vector<double>> times(keys.size());
    std::vector<TrialExpectation> expected(keys.size());
    DecisionTreeOptions options;
    options.motion = avatar_model().motion;
    parallel_for(
        keys.size(), std::max(1, jobs), [] { return make_search_allocator(); },
        [&](std::unique_ptr<Allocator>& allocator, std::size_t i) {
            const auto tree = evaluate_decision_tree(s.main[static_cast<std::size_t>(keys[i].first)].layout,
                                                     keys[i].second, *allocator, options);
            for (const DecisionLeaf& leaf : tree.leaves) {
                times[i].push_back(leaf.completion_time);
                expected[i].decisions += leaf.probability * static_cast<double>(leaf.choices.size());
            }
            expected[i].time = tree.expected_time;
        });
    for (std::size_t i = 0; i < keys.size(); ++i) {
        s.achievable[keys[i]] = std::move(times[i]);
        s.expected[keys[i]] = expected[i];
    }
    return s;
}

SessionEstimate estimate_session(const Stimuli& stimuli, double choice_seconds, double ready_seconds) {
    // The screens between the trials [s]: one person's pace through them in our own sessions.
    constexpr double instructions = 90, attention = 15, result_screen = 3, preference = 10, survey = 150, final = 5;
    SessionEstimate out;
    const auto trial = [&](const TrialExpectation& e) {
        out.trials += e.time + e.decisions * choice_seconds;
        out.screens += ready_seconds + result_screen;
    };
    TrialExpectation reactive;  // the practice's gray robot is the reactive one: the main trials' mean
    for (std::size_t i = 0; i < stimuli.main.size(); ++i) {
        const int l = static_cast<int>(i);
        const auto& with = [&](RobotKind r) -> const TrialExpectation& { return stimuli.expected.at({l, r}); };
        // The predictive robot is the oracle or the bayesian, by condition: their mean.
        trial(with(RobotKind::fixed));
        trial(with(RobotKind::reactive));
        trial({(with(RobotKind::oracle).time + with(RobotKind::bayesian).time) / 2,
               (with(RobotKind::oracle).decisions + with(RobotKind::bayesian).decisions) / 2});
        reactive.time += with(RobotKind::reactive).time / static_cast<double>(stimuli.main.size());
        reactive.decisions += with(RobotKind::reactive).decisions / static_cast<double>(stimuli.main.size());
    }
    for (std::size_t k = 0; k < stimuli.practice.size(); ++k) trial(reactive);
    out.screens += instructions + attention + survey + final +
                   preference * static_cast<double>(stimuli.main.size() * roles / trials_per_block);
    return out;
}

}  // namespace hrc::study
