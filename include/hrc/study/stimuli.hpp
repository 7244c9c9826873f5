#pragma once
// The layouts of a study (docs/study.md): the stimuli of the main trials, the
// practice trials' layouts, and what the bonus compares a time with.

#include "hrc/layout.hpp"
#include "hrc/replanner.hpp"

#include <filesystem>
#include <map>
#include <utility>
#include <vector>

namespace hrc::study {

/// A trial's expected course with the avatar choosing (docs/model.md §9.2:
/// the decision tree's leaves weighted by their probabilities).
struct TrialExpectation {
    double time = 0;       // [s] completion time
    double decisions = 0;  // the human's picks
};

/// The layouts of the study: the stimuli of the main trials and the practice
/// trials' layouts, and for the bonus every stimulus's achievable completion
/// times with each robot (the decision tree's leaves, docs/model.md §9.2).
struct Stimuli {
    std::vector<NamedLayout> main;
    std::vector<NamedLayout> practice;
    std::map<std::pair<int, RobotKind>, std::vector<double>> achievable;  // (main layout index, robot) -> times [s]
    std::map<std::pair<int, RobotKind>, TrialExpectation> expected;       // (main layout index, robot) -> expectation
};

/// Loads the stimuli from `dir` (a multiple of 3 layouts, at least 9),
/// generates the four practice layouts, and walks the decision trees on `jobs` threads.
Stimuli load_stimuli(const std::filesystem::path& dir, int jobs);

/// A session's duration, estimated from the design (the consent's "about N
/// minutes", docs/study.md "Consent"): the trials (every trial's expected
/// completion time and the human's expected decisions at `choice_seconds`
/// each, Stimuli::expected), `ready_seconds` before each trial (the keys
/// study's cue) and the screens between them at a person's pace.
struct SessionEstimate {
    double trials = 0;   // [s]
    double screens = 0;  // [s] instructions, results, preferences, survey
    double total() const { return trials + screens; }
};
SessionEstimate estimate_session(const Stimuli& stimuli, double choice_seconds, double ready_seconds = 0);

}  // namespace hrc::study
