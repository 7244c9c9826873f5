#pragma once
// The paper's stimuli (docs/model.md §9): candidate generation, the decision tree of
// the human's choices, and the selection by rank ratio. docs/layouts.md.

#include "hrc/stimuli.hpp"
#include "hrc/error.hpp"
#include "hrc/random.hpp"
#include "hrc/parallel.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <mutex>

namespace hrc {
namespace detail {

/// A uniform index in [0, n) from one draw.
template <class Rng>
std::size_t uniform_index(Rng& rng, std::size_t n) {
    const auto i = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(n));
    return std::min(i, n - 1);
}

/// A coordinate uniform in [0, size], rounded to 1e-3 units (readable files
/// whose numbers round-trip exactly through JSON).
template <class Rng>
double coordinate(Rng& rng, double size) {
    return std::round(uniform01(rng) * size * 1000.0) / 1000.0;
}

HRC_INLINE std::string task_id(char kind, int k) {
    std::string id(1, kind);
    id += std::to_string(k);
    return id;
}

}  // namespace detail

// ---------------------------------------------------------------------------
// Generation.

HRC_INLINE void validate(const GenerationSettings& s) {
    if (s.count < 0) throw ParameterError("count " + std::to_string(s.count) + " must be >= 0");
    if (s.task_counts.empty()) throw ParameterError("tasks: the list of task counts is empty");
    if (s.single_counts.empty()) throw ParameterError("single: the list of single-task counts is empty");
    for (int n : s.task_counts)
        if (n < 1 || n > 1000) throw ParameterError("tasks: task count " + std::to_string(n) + " must be in [1, 1000]");
    const int fewest = *std::min_element(s.task_counts.begin(), s.task_counts.end());
    for (int n : s.single_counts)
        if (n < 0 || n > fewest)
            throw ParameterError("single: single-task count " + std::to_string(n) +
                                 " must be in [0, the smallest task count " + std::to_string(fewest) + "]");
    if (!(std::isfinite(s.size) && s.size > 0 && s.size <= 1e6))
        throw ParameterError("size " + number(s.size) + " must be a number of units in (0, 1e6]");
    if (!(std::isfinite(s.min_separation) && s.min_separation >= 0))
        throw ParameterError("min-separation " + number(s.min_separation) +
                             " must be a number of units >= 0");
    if (s.prefix.empty()) throw ParameterError("prefix: the layout name prefix is empty");
    for (char c : s.prefix)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
            throw ParameterError("prefix \"" + s.prefix + "\" may only contain letters, digits, '-', '_' and '.'");
    if (s.attempts < 1) throw ParameterError("attempts " + std::to_string(s.attempts) + " must be >= 1");
}

HRC_INLINE std::string generated_layout_name(std::string_view prefix, int index) {
    std::string digits = std::to_string(index);
    if (digits.size() < 3) digits.insert(0, 3 - digits.size(), '0');
    std::string name(prefix);
    name += '-';
    name += digits;
    return name;
}

HRC_INLINE Layout generate_layout(const GenerationSettings& s, int index) {
    validate(s);
    if (index < 1) throw ParameterError("layout index " + std::to_string(index) + " must be >= 1");
    SplitMix64 rng(derive_seed({s.seed, static_cast<std::uint64_t>(index)}));
    const int n = s.task_counts[detail::uniform_index(rng, s.task_counts.size())];
    const int n_single = s.single_counts[detail::uniform_index(rng, s.single_counts.size())];
    const std::size_t points = static_cast<std::size_t>(n) + 2;  // human, robot, tasks

    constexpr int restarts = 100;
    std::vector<Vec2> placed;
    for (int restart = 0; restart < restarts && placed.size() < points; ++restart) {
        placed.clear();
        while (placed.size() < points) {
            bool ok = false;
            for (int attempt = 0; attempt < s.attempts && !ok; ++attempt) {
                // y is drawn before x (docs/model.md §9.1): the order GCC gave the
                // two arguments of Vec2(x, y), whose evaluation order C++ leaves
                // unspecified, made explicit so that every compiler draws the same layouts.
                const double y = detail::coordinate(rng, s.size);
                const double x = detail::coordinate(rng, s.size);
                const Vec2 p(x, y);
                ok = std::all_of(placed.begin(), placed.end(),
                                 [&](const Vec2& q) { return (p - q).norm() >= s.min_separation; });
                if (ok) placed.push_back(p);
            }
            if (!ok) break;  // start the layout over
        }
    }
    const std::string name = generated_layout_name(s.prefix, index);
    if (placed.size() < points)
        throw ParameterError("layouts generate: cannot place " + std::to_string(points) + " points (2 starts, " +
                             std::to_string(n) + " tasks) at least " + number(s.min_separation) +
                             " apart in [0, " + number(s.size) + "]^2 for layout " + name + " (" +
                             std::to_string(restarts) + " restarts of " + std::to_string(s.attempts) +
                             " attempts per point); lower --min-separation or raise --size");

    Layout layout;
    layout.name = name;
    layout.human = placed[0];
    layout.robot = placed[1];
    for (int t = 0; t < n; ++t) {
        const bool single = t < n_single;
        layout.tasks.push_back({single ? detail::task_id('s', t + 1) : detail::task_id('j', t - n_single + 1),
                                single ? TaskKind::single : TaskKind::joint, placed[static_cast<std::size_t>(t) + 2]});
    }
    validate_layout(layout, name);
    return layout;
}

HRC_INLINE std::vector<Layout> generate_layouts(const GenerationSettings& settings) {
    validate(settings);
    std::vector<Layout> out;
    out.reserve(static_cast<std::size_t>(settings.count));
    for (int k = 1; k <= settings.count; ++k) out.push_back(generate_layout(settings, k));
    return out;
}

// ---------------------------------------------------------------------------
// The decision tree.

HRC_INLINE Side movement_side(const Layout& layout, TaskIndex from, TaskIndex to) {
    const auto n = static_cast<TaskIndex>(layout.tasks.size());
    if (to < 0 || to >= n || from < -1 || from >= n)
        throw ParameterError("movement_side: task " + std::to_string(from) + " -> " + std::to_string(to) +
                             " is not a movement of layout \"" + layout.name + "\"");
    const Vec2 a = from < 0 ? layout.human : layout.tasks[static_cast<std::size_t>(from)].pos;
    const Vec2 b = layout.tasks[static_cast<std::size_t>(to)].pos;
    // + 0.0 maps -0.0 to 0.0: equal points give equal sides.
    auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x + 0.0); };
    const std::uint64_t h =
        derive_seed({0x5349444552554C45ull /* "SIDERULE" */, bits(a.x()), bits(a.y()), bits(b.x()), bits(b.y())});
    return (h & 1u) ? side_left : side_right;
}

HRC_INLINE double expected_rank(const std::vector<DecisionLeaf>& leaves, double value, double tie) {
    if (leaves.empty()) return 0.0;
    double below = 0, tied = 0;
    for (const DecisionLeaf& l : leaves) {
        if (std::abs(l.completion_time - value) <= tie)
            ++tied;
        else if (l.completion_time < value)
            ++below;
    }
    return (below + 0.5 * tied) / static_cast<double>(leaves.size());
}

namespace detail {

/// Depth-first walk of the human's decisions. The trial at a node is copied
/// for every branch but the last, which takes the node's trial itself.
class TreeWalker {
public:
    TreeWalker(const Layout& layout, const DecisionTreeOptions& options, DecisionTreeStats& out)
        : layout_(layout), options_(options), out_(out) {}

    void walk(Trial& trial, TaskIndex from, double probability) {
        if (!trial.advance()) {
            leaf(trial, probability);
            return;
        }
        ++out_.decision_points;
        const std::vector<TaskIndex> remaining = trial.remaining();
        const Vec2 h = trial.human_position();
        // docs/model.md §9.2, §3.2: exp(-beta d), relative to the nearest task so that no weight underflows.
        std::vector<double> weights(remaining.size());
        double nearest = std::numeric_limits<double>::infinity();
        for (TaskIndex t : remaining) nearest = std::min(nearest, (pos(t) - h).norm());
        double sum = 0;
        for (std::size_t i = 0; i < remaining.size(); ++i)
            sum += weights[i] = std::exp(-options_.beta_choice * ((pos(remaining[i]) - h).norm() - nearest));
        for (std::size_t i = 0; i < remaining.size(); ++i) {
            const TaskIndex target = remaining[i];
            Trial branch = i + 1 < remaining.size() ? Trial(trial) : std::move(trial);
            branch.decide(target, movement_side(layout_, from, target));
            choices_.push_back(target);
            walk(branch, target, probability * (weights[i] / sum));
            choices_.pop_back();
        }
    }

private:
    Vec2 pos(TaskIndex t) const { return layout_.tasks[static_cast<std::size_t>(t)].pos; }

    void leaf(const Trial& trial, double probability) {
        const TrialResult& r = trial.result();
        if (r.status != TrialStatus::ok) {
            std::string picks;
            for (TaskIndex t : choices_) {
                if (!picks.empty()) picks += ", ";
                picks += layout_.tasks[static_cast<std::size_t>(t)].id;
            }
            throw Error("decision tree of layout \"" + layout_.name + "\", robot " +
                        std::string(to_string(out_.robot)) + ": the trial failed (time limit " +
                        number(options_.trial.time_limit) + " s) after the human's picks " + picks);
        }
        if (out_.leaves.size() >= options_.max_leaves)
            throw ParameterError("decision tree of layout \"" + layout_.name + "\": more than " +
                                 std::to_string(options_.max_leaves) + " leaves (too many tasks)");
        out_.leaves.push_back({choices_, r.completion_time, probability});
    }

    const Layout& layout_;
    const DecisionTreeOptions& options_;
    DecisionTreeStats& out_;
    std::vector<TaskIndex> choices_;
};

}  // namespace detail

HRC_INLINE DecisionTreeStats evaluate_decision_tree(const Layout& layout, RobotKind robot, Allocator& allocator,
                                         const DecisionTreeOptions& options) {
    if (!(std::isfinite(options.beta_choice) && options.beta_choice >= 0))
        throw ParameterError("beta_choice " + number(options.beta_choice) + " must be finite and >= 0");
    if (!(options.tie >= 0))
        throw ParameterError("tie " + number(options.tie) + " must be >= 0 seconds");
    validate_layout(layout, layout.name);
    HumanModel human;  // only its motion matters: every pick is external
    human.beta_choice = options.beta_choice;
    human.motion = options.motion;
    TrialOptions trial_options = options.trial;
    trial_options.observer = nullptr;
    const auto policy = make_robot(robot, layout, options.inference);

    DecisionTreeStats out;
    out.robot = robot;
    // The walk is synchronous: every trial copy shares the caller's layout and
    // allocator, and none outlives this call.
    Trial root(layout, *policy, human, 0, &allocator, trial_options, true);
    detail::TreeWalker(layout, options, out).walk(root, -1, 1.0);

    out.min_time = std::numeric_limits<double>::infinity();
    out.max_time = -std::numeric_limits<double>::infinity();
    for (const DecisionLeaf& l : out.leaves) {
        out.expected_time += l.probability * l.completion_time;
        out.probability_sum += l.probability;
        out.min_time = std::min(out.min_time, l.completion_time);
        out.max_time = std::max(out.max_time, l.completion_time);
    }
    out.leaf_count = out.leaves.size();
    out.rank = expected_rank(out.leaves, out.expected_time, options.tie);
    return out;
}

// ---------------------------------------------------------------------------
// Selection.

HRC_INLINE CandidateEvaluation evaluate_candidate(const NamedLayout& candidate, Allocator& allocator,
                                       const DecisionTreeOptions& options, bool keep_leaves) {
    CandidateEvaluation e;
    e.name = candidate.name;
    e.tasks = static_cast<int>(candidate.layout.tasks.size());
    for (const Task& t : candidate.layout.tasks) e.single += is_joint(t) ? 0 : 1;
    e.reactive = evaluate_decision_tree(candidate.layout, RobotKind::reactive, allocator, options);
    e.bayesian = evaluate_decision_tree(candidate.layout, RobotKind::bayesian, allocator, options);
    if (e.reactive.rank > 0) e.ratio = e.bayesian.rank / e.reactive.rank;
    if (!keep_leaves) {
        e.reactive.leaves = {};
        e.bayesian.leaves = {};
    }
    return e;
}

HRC_INLINE std::vector<CandidateEvaluation> evaluate_candidates(const std::vector<NamedLayout>& candidates,
                                                     const DecisionTreeOptions& options, int jobs,
                                                     const std::function<void(std::size_t, std::size_t)>& on_progress) {
    if (jobs < 1) throw ParameterError("jobs " + std::to_string(jobs) + " must be >= 1");
    const std::size_t total = candidates.size();
    std::vector<CandidateEvaluation> out(total);
    std::mutex mutex;
    std::size_t done = 0;
    parallel_for(
        total, jobs, [] { return make_search_allocator(); },
        [&](std::unique_ptr<Allocator>& allocator, std::size_t i) {
            out[i] = evaluate_candidate(candidates[i], *allocator, options);
            std::lock_guard lock(mutex);
            ++done;
            if (on_progress) on_progress(done, total);
        });
    return out;
}

HRC_INLINE void validate(const SelectionSettings& s) {
    if (!(std::isfinite(s.high) && s.high > 0))
        throw ParameterError("high " + number(s.high) + " must be > 0");
    if (!(std::isfinite(s.low) && s.low > 0))
        throw ParameterError("low " + number(s.low) + " must be > 0");
    if (s.low > s.high)
        throw ParameterError("low " + number(s.low) + " must not be above high " +
                             number(s.high));
    if (s.keep_high < 0) throw ParameterError("keep-high " + std::to_string(s.keep_high) + " must be >= 0");
    if (s.keep_low < 0) throw ParameterError("keep-low " + std::to_string(s.keep_low) + " must be >= 0");
}

HRC_INLINE Selection select_stimuli(const std::vector<CandidateEvaluation>& evaluations,
                                    const SelectionSettings& settings) {
    validate(settings);
    std::vector<std::size_t> high, low;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
        if (!evaluations[i].ratio) continue;
        if (*evaluations[i].ratio > settings.high) high.push_back(i);
        if (*evaluations[i].ratio < settings.low) low.push_back(i);
    }
    auto ratio = [&](std::size_t i) { return *evaluations[i].ratio; };
    std::stable_sort(high.begin(), high.end(), [&](std::size_t a, std::size_t b) { return ratio(a) > ratio(b); });
    std::stable_sort(low.begin(), low.end(), [&](std::size_t a, std::size_t b) { return ratio(a) < ratio(b); });
    Selection s;
    s.high_available = static_cast<int>(high.size());
    s.low_available = static_cast<int>(low.size());
    for (std::size_t k = 0; k < high.size() && k < static_cast<std::size_t>(settings.keep_high); ++k)
        s.selected.push_back({high[k], true});
    for (std::size_t k = 0; k < low.size() && k < static_cast<std::size_t>(settings.keep_low); ++k)
        s.selected.push_back({low[k], false});
    return s;
}

}  // namespace hrc
