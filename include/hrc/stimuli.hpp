#pragma once
// The paper's stimuli (docs/model.md §9, paper section "Layout Generation"): random
// candidate layouts from a seed, the tree of every choice the human can make
// on a layout with the robot's answers simulated, and the selection of the
// layouts on which the bayesian and the reactive robot differ most.
// docs/layouts.md shows how the shipped set was made.

#include "hrc/error.hpp"
#include "hrc/config.hpp"

#include "hrc/experiment.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/simulation.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

// ---------------------------------------------------------------------------
// Generation.

/// How candidate layouts are drawn. Layout k (1-based) draws from its own
/// stream SplitMix64(derive_seed({seed, k})): its number of tasks (uniform
/// over `task_counts`), its number of single tasks (uniform over
/// `single_counts`), then the human's start, the robot's start and every task
/// uniform in [0, size]^2 (y drawn before x), rounded to 1e-3 units, each
/// point rejected and redrawn while it is closer than `min_separation` to a
/// point placed before (docs/model.md §9.1). So layout k does not depend on
/// `count`, and a seed gives the same layouts on every platform.
struct GenerationSettings {
    std::uint64_t seed = 1;
    int count = 104;
    std::vector<int> task_counts = {5, 6};    ///< each >= 1
    std::vector<int> single_counts = {2, 3};  ///< each in [0, min(task_counts)]
    double size = 10.0;                       ///< side of the square domain [units]
    double min_separation = 1.0;              ///< between any two tasks or starts [units]
    std::string prefix = "candidate";         ///< layout names: PREFIX-001, PREFIX-002, ...
    int attempts = 10000;                     ///< draws per point before the layout starts over (at most 100 times)
};

/// Throws ParameterError naming the setting when one is out of range.
void validate(const GenerationSettings& settings);

/// "PREFIX-NNN": the index zero-padded to at least three digits.
std::string generated_layout_name(std::string_view prefix, int index);

/// Layout `index` (1-based) of the settings. Throws ParameterError when its
/// points cannot be placed min_separation apart within the attempts.
Layout generate_layout(const GenerationSettings& settings, int index);

/// Layouts 1..count.
std::vector<Layout> generate_layouts(const GenerationSettings& settings);

// ---------------------------------------------------------------------------
// The decision tree (docs/model.md §9.2-§9.4): every completion time the human's choices can
// produce on a layout with a given robot, and their Boltzmann probabilities.

/// The side of the human's curved movement (docs/model.md §9.3) from `from` (a task index, or -1
/// for the start) to task `to`: a pseudo-random but fixed function of the two
/// end points' coordinates, so that the tree is finite and both robots face
/// the same human. The bit 0 of SplitMix64 over the IEEE bits of the from
/// point (the start or task `from`) and of task `to`: 1 is side_left, 0
/// side_right. The layout's name plays no part.
Side movement_side(const Layout& layout, TaskIndex from, TaskIndex to);

struct DecisionTreeOptions {
    double beta_choice = 1.05;           ///< the Boltzmann human's choices [1/units] (docs/model.md §3.2)
    MotionParams motion;                 ///< the human's Bezier paths (docs/model.md §2.3)
    InferenceParams inference;           ///< the bayesian robot's inference (docs/model.md §4)
    TrialOptions trial;                  ///< dt and the time limit (trace ignored)
    double tie = 1e-9;                   ///< completion times this close count as equal in the rank [s]
    std::size_t max_leaves = 2'000'000;  ///< a tree larger than this is an error, not a hang
};

/// One way the trial can go: the human's picks in order (layout indices; a
/// task the robot completed first is never picked), the trial's completion
/// time, and the probability of those picks under the Boltzmann human.
struct DecisionLeaf {
    std::vector<TaskIndex> choices;
    double completion_time = 0;  // [s]
    double probability = 0;
};

struct DecisionTreeStats {
    RobotKind robot = RobotKind::reactive;
    /// Depth first; at each decision the branches in layout order.
    std::vector<DecisionLeaf> leaves;
    std::size_t leaf_count = 0;  ///< leaves.size(), kept when the leaves are dropped
    long decision_points = 0;    ///< nodes of the tree where the human picks
    double expected_time = 0;    ///< sum of probability * completion time over the leaves [s]
    double probability_sum = 0;  ///< 1 up to rounding
    double min_time = 0;         ///< [s]
    double max_time = 0;         ///< [s]
    /// Where expected_time falls among the leaves' completion times, every
    /// leaf counted once: (leaves faster than it + half the leaves tied with
    /// it) / leaves, in (0, 1] (see expected_rank).
    double rank = 0;
};

/// Walks every choice of the human on `layout` with `robot` (a Trial with
/// external decisions, copied at each decision point so that branches share
/// their prefix). At a decision every remaining task is a branch with
/// probability exp(-beta_choice d(h, g)) / sum over the remaining tasks, h the
/// human's position then; each movement veers to movement_side(). Throws
/// ParameterError for bad options or a tree beyond max_leaves, and Error when
/// a branch's trial fails (reaches the time limit).
DecisionTreeStats evaluate_decision_tree(const Layout& layout, RobotKind robot, Allocator& allocator,
                                         const DecisionTreeOptions& options = {});

/// The mid-rank of `value` among the leaves' completion times, normalised to
/// (0, 1]: (#{t < value - tie} + #{|t - value| <= tie} / 2) / #leaves. Leaves
/// count once each, whatever their probability. 0 for no leaves.
double expected_rank(const std::vector<DecisionLeaf>& leaves, double value, double tie = 1e-9);

// ---------------------------------------------------------------------------
// Selection (docs/model.md §9.5).

struct CandidateEvaluation {
    std::string name;  ///< file stem
    int tasks = 0;
    int single = 0;
    DecisionTreeStats reactive;
    DecisionTreeStats bayesian;
    /// rank(bayesian) / rank(reactive); empty when the reactive rank is 0,
    /// which expected_rank never gives for a non-empty tree (the expected time
    /// is a convex combination of the leaves, so at least one leaf is faster
    /// or tied). An empty ratio is never selected.
    std::optional<double> ratio;
};

/// Both robots' trees of one candidate; the trees keep only their statistics
/// unless `keep_leaves`.
CandidateEvaluation evaluate_candidate(const NamedLayout& candidate, Allocator& allocator,
                                       const DecisionTreeOptions& options = {}, bool keep_leaves = false);

/// evaluate_candidate for every candidate on `jobs` threads, each with its own
/// search allocator; the result is in the candidates' order whatever `jobs`.
/// `on_progress(done, total)` is called from the worker threads, one at a time.
std::vector<CandidateEvaluation> evaluate_candidates(
    const std::vector<NamedLayout>& candidates, const DecisionTreeOptions& options, int jobs,
    const std::function<void(std::size_t, std::size_t)>& on_progress = {});

struct SelectionSettings {
    double high = 1.5;  ///< keep layouts with ratio > high ...
    double low = 0.6;   ///< ... or ratio < low
    int keep_high = 9;  ///< at most this many, the highest ratios
    int keep_low = 6;   ///< at most this many, the lowest ratios
};
void validate(const SelectionSettings& settings);  // throws ParameterError

struct SelectedLayout {
    std::size_t candidate = 0;  ///< index into the evaluations
    bool high = true;           ///< above `high` (else below `low`)
};

struct Selection {
    std::vector<SelectedLayout> selected;  ///< the high ones by ratio descending, then the low ones ascending
    int high_available = 0;                ///< candidates with ratio > high (before the keep limit)
    int low_available = 0;                 ///< candidates with ratio < low
};

/// The keep_high candidates with the highest ratios above `high` and the
/// keep_low with the lowest below `low`; equal ratios in candidate order.
Selection select_stimuli(const std::vector<CandidateEvaluation>& evaluations, const SelectionSettings& settings);

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/stimuli_inl.hpp"
#endif
