#pragma once
// The search allocator's exact search (docs/allocation.md "The search
// allocator"): internal to the search allocator. It finds the canonical plan of docs/model.md
// §5: lexicographically optimal (makespan, total), and among plans tied on
// both, the one with the lexicographically smallest human sequence, then robot
// sequence (task indices in problem order, which is layout order).

// Internal: include hrc/allocation.hpp before it. Used header-only, the
// public header's implementation includes this one, so it cannot be the
// first hrc header a translation unit includes.
#include "hrc/allocation.hpp"
#include "hrc/detail/plans.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

namespace hrc::detail {

/// Thrown by ExactSearch::solve when its deadline passes.
struct SearchTimeUp {};

/// What the exact search of a problem costs, known before it runs.
struct ExactSearchSize {
    int singles = 0;  // free single tasks (not forced on an agent)
    int joints = 0;
    double bytes = 0;  // its tables and, at most, its labels [bytes]
    double steps = 0;  // inner-loop steps of its first phase (about 1.3 ns each)
};
/// For a valid problem and its forced first tasks (forced_firsts).
ExactSearchSize exact_search_size(const AllocationProblem& problem, const Firsts& first);

/// The exact dynamic program. Keeps its tables between solves (one instance
/// per thread).
class ExactSearch {
public:
    /// The canonical optimal plan's sequences and the cost the search found
    /// for them (which their re-simulation must confirm).
    struct Result {
        Sequences sequence;
        double makespan = 0;  // [s]
        double total = 0;     // [s]
    };
    /// `problem` must be valid, have a task, and forced first tasks (`first`,
    /// from forced_firsts) that some plan satisfies. Throws SearchTimeUp when `deadline` passes, LogicError on an
    /// internal inconsistency. The result is this object's and valid until the
    /// next solve: its sequences keep their capacity, as the tables do, so
    /// that a small solve allocates nothing of its own.
    const Result& solve(const AllocationProblem& problem, const Firsts& first,
                        std::chrono::steady_clock::time_point deadline);

private:
    // An agent's path through single tasks, relative to its segment's start:
    // arrival at its last task [s], the sum of its tasks' completion times [s],
    // and a back pointer (the single before the last, -1 = the start).
    struct Label {
        double len = 0;
        double sum = 0;
        int prev_last = -1;
        int prev_label = -1;
    };
    struct Range {
        std::uint32_t begin = 0, end = 0;
        bool done = false;
    };
    // The best path of one agent in one segment (last = -1: no single task).
    struct PathChoice {
        double len = 0;
        double sum = 0;
        int last = -1;
        int label = -1;
        bool found = false;
    };
    // A phase-2 state's choice: its cost from the state on, the segment it
    // starts with (each agent's tasks in it, ending with the joint task) and
    // the state after it.
    struct Node {
        double makespan = 0;                          // [s]
        double total = 0;                             // [s]
        std::array<std::uint32_t, 2> begin{}, end{};  // each agent's segment in words_
        int child = -1;                               // the next node, -1 = none
    };

    // Problem data.
    const AllocationProblem* problem_ = nullptr;
    int s_ = 0, j_ = 0;                         // free singles, joints
    std::vector<ProblemIndex> single_, joint_;  // search index -> problem task
    int forced_joint_ = -1;                     // search index of the forced joint task, -1 = none
    std::array<bool, 2> empty_first_{};         // the agent's first segment is empty (forced to a joint task)
    std::array<Label, 2> base_{};               // each agent's forced single task, if any, as a path start
    int n_points_ = 0;
    std::vector<Vec2> point_;
    std::vector<double> time_;  // travel times between points [s]
    double tt(int a, int b) const { return time_[static_cast<std::size_t>(a * n_points_ + b)]; }
    int joint_point(int j) const { return s_ + j; }
    // Path starts: joints 0..J-1, then the human (J) and the robot (J+1).
    int start_point(int st) const { return s_ + st; }
    Label base(int st) const { return st < j_ ? Label{} : base_[static_cast<std::size_t>(st - j_)]; }

    // Phase 1: the optimal makespan of every state.
    std::vector<double> path_;  // Held-Karp of one start [mask * S + last]
    std::vector<double> end_;   // shortest path start -> mask -> end [(st * (J+1) + e) << S | mask]
    std::vector<double> seg_;   // shortest segment [(from * (J+1) + e) << S | mask], from J = the first
    std::vector<double> rest_;  // optimal makespan of a state [((at << J) | joints left) << S | singles left]
    double* end_row(int st, int e) { return end_.data() + (static_cast<std::size_t>(st * (j_ + 1) + e) << s_); }
    double* seg_row(int from, int e) { return seg_.data() + (static_cast<std::size_t>(from * (j_ + 1) + e) << s_); }
    double* rest_row(int at, std::uint32_t joints) {
        return rest_.data() + (((static_cast<std::size_t>(at) << j_) | joints) << s_);
    }
    void build_paths();
    void build_segments();
    void build_rest();

    // Phase 2: the canonical plan among the makespan-optimal ones.
    std::vector<Label> labels_;
    std::vector<std::vector<Range>> label_range_;  // per start [mask * S + last], filled on demand
    double len_cap_ = 0;                           // no segment is longer than the optimal makespan [s]
    std::vector<int> node_of_;                     // per state, -1 = not visited
    std::vector<Node> nodes_;
    std::vector<ProblemIndex> words_;  // segments' task sequences
    std::vector<char> keep_;
    std::vector<ProblemIndex> word_a_, word_b_;
    Result result_;
    Range labels(int st, std::uint32_t mask, int last);
    void prune(int last, std::size_t begin);
    bool path_less(int last_a, int label_a, int last_b, int label_b);
    void path_word(int last, int label, std::vector<ProblemIndex>& out) const;
    PathChoice best_path(int st, int e, std::uint32_t mask, double bound);
    Node best_split(int from, int e, std::uint32_t mask, double bound);
    int visit(int at, std::uint32_t joints, std::uint32_t singles, double target);
    void full_word(const Node& node, int agent, std::vector<ProblemIndex>& out) const;

    std::chrono::steady_clock::time_point deadline_;
    std::uint64_t work_ = 0;
    void tick() {
        if ((++work_ & 1023u) == 0 && std::chrono::steady_clock::now() > deadline_) throw SearchTimeUp{};
    }
};

}  // namespace hrc::detail

#ifndef HRC_COMPILED
#include "hrc/impl/search_exact_inl.hpp"
#endif
