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

/// The layouts of the study: the stimuli of the main trials and the practice
/// trials' layouts, and for the bonus every stimulus's achievable completion
/// times with each robot (the decision tree's leaves, docs/model.md §9.2).
struct Stimuli {
    std::vector<NamedLayout> main;
    std::vector<NamedLayout> practice;
    std::map<std::pair<int, RobotKind>, std::vector<double>> achievable;  // (main layout index, robot) -> times [s]
};

/// Loads the stimuli from `dir` (a multiple of 3 layouts, at least 9),
/// generates the four practice layouts, and walks the decision trees on `jobs` threads.
Stimuli load_stimuli(const std::filesystem::path& dir, int jobs);

}  // namespace hrc::study
