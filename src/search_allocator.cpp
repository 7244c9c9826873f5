// The exact combinatorial allocator (docs/model.md §5; docs/allocation.md).
//
// Both agents leave a joint task together, so a plan splits into segments
// between consecutive joint tasks. Inside a segment each agent walks a path
// through its own single tasks; the segment lasts max(human path, robot path).
// A state where both agents stand on joint task j with a set of tasks left is
// independent of how it was reached, so a dynamic program over
// (j, joint tasks left, single tasks left) is exact. The lexicographic
// objective (makespan, then the sum of completion times) composes over
// segments: from a state with k tasks left, a segment of duration D and
// completion-time sum s followed by the rest (M', T') costs
// (D + M', s + k_after * D + T'), monotone in (M', T').
//
// Inside a segment the makespan only needs each agent's shortest path, but the
// second objective needs, per agent, every order of its tasks that is not
// dominated in (path length, sum of completion times): Held-Karp tables whose
// entries are small Pareto sets of such labels.
//
// Before the exact search, a greedy insertion plus local search builds a valid
// plan, so that a time limit or a problem too large for the tables still
// returns a good plan (status time_limit).

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <limits>

namespace hrc {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double inf = std::numeric_limits<double>::infinity();

struct TimeUp {};

// One agent's path through a set of single tasks: arrival at its last task and
// the sum of its single tasks' completion times, both relative to the segment
// start [s]. Back pointers recover the order.
struct Label {
    double len = 0;
    double sum = 0;
    int prev_last = -1;   // single before `last` in the path, -1 = the start
    int prev_label = -1;  // index of that label in the table
};

// Cost of the rest of a plan, relative to the time it starts from.
struct Cost {
    double makespan = inf;
    double total = inf;
};
bool better(const Cost& a, const Cost& b) { return lex_better(a.makespan, a.total, b.makespan, b.total); }

// Removes labels dominated in (len, sum); of equal labels the first stays.
// The sets are tiny (a handful of labels), so a quadratic scan beats sorting.
template <class L>
void pareto_prune(std::vector<L>& labels, std::size_t begin) {
    const std::size_t n = labels.size() - begin;
    if (n <= 1) return;
    if (n > 64) {  // rare: sort by (len, sum) and sweep
        std::stable_sort(labels.begin() + static_cast<std::ptrdiff_t>(begin), labels.end(),
                         [](const L& a, const L& b) { return a.len < b.len || (a.len == b.len && a.sum < b.sum); });
        double best_sum = inf;
        std::size_t out = begin;
        for (std::size_t i = begin; i < labels.size(); ++i)
            if (labels[i].sum < best_sum) best_sum = labels[i].sum, labels[out++] = labels[i];
        labels.resize(out);
        return;
    }
    std::uint64_t keep = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const L& x = labels[begin + i];
        bool dominated = false;
        for (std::size_t j = 0; j < n && !dominated; ++j) {
            if (j == i) continue;
            const L& y = labels[begin + j];
            dominated = y.len <= x.len && y.sum <= x.sum && (y.len < x.len || y.sum < x.sum || j < i);
        }
        if (!dominated) keep |= std::uint64_t{1} << i;
    }
    std::size_t out = begin;
    for (std::size_t i = 0; i < n; ++i)
        if (keep >> i & 1u) labels[out++] = labels[begin + i];
    labels.resize(out);
}

struct Range {
    std::uint32_t begin = 0, end = 0;
};

// A segment end's labels: (len to the end point, sum), pointing into a path table.
struct EndLabel {
    double len = 0;
    double sum = 0;
    int last = -1;   // last single of the path, -1 = none
    int label = -1;  // its label in the path table
};

class SearchAllocator final : public Allocator {
public:
    explicit SearchAllocator(AllocatorOptions options) : options_(options) {}
    std::string_view name() const override { return "search"; }
    Plan solve(const AllocationProblem& problem) override;

private:
    // --- problem data, rebuilt per solve ---
    const AllocationProblem* problem_ = nullptr;
    int n_single_ = 0;          // free single tasks (not forced on an agent)
    int n_joint_ = 0;
    std::vector<int> single_;   // free single -> problem task
    std::vector<int> joint_;    // joint -> problem task
    std::vector<double> time_;  // travel times between points [s], see point ids
    int n_points_ = 0;
    int point_single(int s) const { return s; }
    int point_joint(int j) const { return n_single_ + j; }
    int point_start(int agent) const { return n_single_ + n_joint_ + agent; }
    double tt(int a, int b) const { return time_[static_cast<std::size_t>(a * n_points_ + b)]; }

    // Path tables, one per start: joints 0..J-1, then human, robot.
    struct PathTable {
        int start_point = 0;
        Label base;
        std::vector<Label> labels;
        std::vector<Range> range;  // [mask * (n_single + 1) + last + 1]
        // End tables: for each end (joints 0..J-1, J = open end) and mask.
        std::vector<EndLabel> end_labels;
        std::vector<Range> end_range;  // [end * 2^n + mask]
    };
    std::vector<PathTable> tables_;
    void build_table(PathTable& table);
    const EndLabel* end_begin(const PathTable& t, int end, std::uint32_t mask) const {
        return t.end_labels.data() + t.end_range[static_cast<std::size_t>(end) << n_single_ | mask].begin;
    }
    const EndLabel* end_end(const PathTable& t, int end, std::uint32_t mask) const {
        return t.end_labels.data() + t.end_range[static_cast<std::size_t>(end) << n_single_ | mask].end;
    }

    // Best split of a segment between two agents.
    struct Split {
        double duration = inf;  // max of both paths [s]
        double sum = inf;       // completion times of its single tasks [s]
        std::uint32_t mask = 0;        // the segment's single tasks, both agents
        std::uint32_t human_mask = 0;  // the human's part of them
        const EndLabel* human = nullptr;
        const EndLabel* robot = nullptr;
    };
    Split best_split(const PathTable& human, const PathTable& robot, int end, std::uint32_t mask,
                     bool human_empty, bool robot_empty) const;

    // Memo of segment splits from joint j to end e over mask, and of states.
    struct SegmentMemo {
        Split split;
        bool done = false;
    };
    std::vector<SegmentMemo> segment_;
    const Split& segment(int from, int end, std::uint32_t mask);
    struct StateMemo {
        Cost cost;
        int next = -1;  // next joint, -1 = open end
        std::uint32_t mask = 0;
        bool done = false;
    };
    std::vector<StateMemo> state_;
    const StateMemo& state(int at, std::uint32_t joints_left, std::uint32_t singles_left);

    Clock::time_point deadline_;
    std::uint64_t work_ = 0;
    void tick() {
        if ((++work_ & 1023u) == 0 && Clock::now() > deadline_) throw TimeUp{};
    }

    void append_path(std::vector<int>& seq, const PathTable& table, const EndLabel& end) const;

    AllocatorOptions options_;
};

void SearchAllocator::build_table(PathTable& t) {
    const int n = n_single_;
    const std::uint32_t full = 1u << n;
    t.labels.clear();
    t.range.assign(static_cast<std::size_t>(full) * static_cast<std::size_t>(n + 1), Range{});
    // mask 0, last = start: the base label.
    t.labels.push_back(t.base);
    t.range[0] = {0, 1};
    for (std::uint32_t mask = 1; mask < full; ++mask) {
        for (int last = 0; last < n; ++last) {
            if (!(mask >> last & 1u)) continue;
            tick();
            const std::uint32_t prev = mask ^ (1u << last);
            const std::size_t begin = t.labels.size();
            auto extend = [&](int prev_last, std::uint32_t lo, std::uint32_t hi, int from_point) {
                const double step = tt(from_point, point_single(last));
                for (std::uint32_t i = lo; i < hi; ++i) {
                    const Label& l = t.labels[i];
                    const double len = l.len + step;
                    t.labels.push_back({len, l.sum + len, prev_last, static_cast<int>(i)});
                }
            };
            if (prev == 0) {
                extend(-1, 0, 1, t.start_point);
            } else {
                for (int p = 0; p < n; ++p) {
                    if (!(prev >> p & 1u)) continue;
                    const Range r = t.range[prev * static_cast<std::size_t>(n + 1) + static_cast<std::size_t>(p + 1)];
                    extend(p, r.begin, r.end, point_single(p));
                }
            }
            pareto_prune(t.labels, begin);
            t.range[mask * static_cast<std::size_t>(n + 1) + static_cast<std::size_t>(last + 1)] = {
                static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(t.labels.size())};
        }
    }
    // End tables: walk to joint e (or stop: e == n_joint_).
    t.end_labels.clear();
    t.end_range.assign(static_cast<std::size_t>(n_joint_ + 1) << n, Range{});
    std::vector<Label> tmp;
    for (int e = 0; e <= n_joint_; ++e) {
        for (std::uint32_t mask = 0; mask < full; ++mask) {
            tick();
            tmp.clear();
            auto add = [&](int last, std::uint32_t lo, std::uint32_t hi, int from_point) {
                const double step = e < n_joint_ ? tt(from_point, point_joint(e)) : 0.0;
                for (std::uint32_t i = lo; i < hi; ++i)
                    tmp.push_back({t.labels[i].len + step, t.labels[i].sum, last, static_cast<int>(i)});
            };
            if (mask == 0) {
                add(-1, 0, 1, t.start_point);
            } else {
                for (int last = 0; last < n; ++last) {
                    if (!(mask >> last & 1u)) continue;
                    const Range r =
                        t.range[mask * static_cast<std::size_t>(n + 1) + static_cast<std::size_t>(last + 1)];
                    add(last, r.begin, r.end, point_single(last));
                }
            }
            pareto_prune(tmp, 0);
            const auto begin = static_cast<std::uint32_t>(t.end_labels.size());
            for (const Label& l : tmp) t.end_labels.push_back({l.len, l.sum, l.prev_last, l.prev_label});
            t.end_range[static_cast<std::size_t>(e) << n | mask] = {begin,
                                                                     static_cast<std::uint32_t>(t.end_labels.size())};
        }
    }
}

SearchAllocator::Split SearchAllocator::best_split(const PathTable& human, const PathTable& robot, int end,
                                                   std::uint32_t mask, bool human_empty, bool robot_empty) const {
    Split best;
    // Enumerate the human's part as every submask of mask (including 0 and mask).
    std::uint32_t a = mask;
    for (;;) {
        const std::uint32_t b = mask ^ a;
        if (!(human_empty && a != 0) && !(robot_empty && b != 0)) {
            for (const EndLabel* x = end_begin(human, end, a); x != end_end(human, end, a); ++x) {
                for (const EndLabel* y = end_begin(robot, end, b); y != end_end(robot, end, b); ++y) {
                    const double d = std::max(x->len, y->len);
                    const double s = x->sum + y->sum;
                    if (lex_better(d, s, best.duration, best.sum)) best = {d, s, mask, a, x, y};
                }
            }
        }
        if (a == 0) break;
        a = (a - 1) & mask;
    }
    return best;
}

const SearchAllocator::Split& SearchAllocator::segment(int from, int end, std::uint32_t mask) {
    SegmentMemo& m =
        segment_[((static_cast<std::size_t>(from) * static_cast<std::size_t>(n_joint_ + 1) + static_cast<std::size_t>(end))
                  << n_single_) |
                 mask];
    if (!m.done) {
        tick();
        m.split = best_split(tables_[from], tables_[from], end, mask, false, false);
        m.done = true;
    }
    return m.split;
}

const SearchAllocator::StateMemo& SearchAllocator::state(int at, std::uint32_t joints_left,
                                                         std::uint32_t singles_left) {
    StateMemo& m = state_[((static_cast<std::size_t>(at) << n_joint_ | joints_left) << n_single_) | singles_left];
    if (m.done) return m;
    tick();
    Cost best;
    if (joints_left == 0) {
        const Split& s = segment(at, n_joint_, singles_left);
        best = {s.duration, s.sum};
        m.next = -1;
        m.mask = singles_left;
    } else {
        const int k = std::popcount(joints_left) + std::popcount(singles_left);
        for (int q = 0; q < n_joint_; ++q) {
            if (!(joints_left >> q & 1u)) continue;
            const std::uint32_t rest_joints = joints_left ^ (1u << q);
            std::uint32_t c = singles_left;
            for (;;) {
                const Split& s = segment(at, q, c);
                const StateMemo& after = state(q, rest_joints, singles_left ^ c);
                const int k_after = k - 1 - std::popcount(c);
                const Cost cost{s.duration + after.cost.makespan,
                                s.sum + s.duration + k_after * s.duration + after.cost.total};
                if (better(cost, best)) {
                    best = cost;
                    m.next = q;
                    m.mask = c;
                }
                if (c == 0) break;
                c = (c - 1) & singles_left;
            }
        }
    }
    m.cost = best;
    m.done = true;
    return m;
}

void SearchAllocator::append_path(std::vector<int>& seq, const PathTable& table, const EndLabel& end) const {
    std::vector<int> rev;
    int last = end.last;
    int label = end.label;
    while (last >= 0) {
        rev.push_back(single_[static_cast<std::size_t>(last)]);
        const Label& l = table.labels[static_cast<std::size_t>(label)];
        last = l.prev_last;
        label = l.prev_label;
    }
    seq.insert(seq.end(), rev.rbegin(), rev.rend());
}

// ---------------------------------------------------------------------------
// Heuristic: joint order plus, per agent and segment, a list of single tasks.

struct SlotPlan {
    std::vector<int> joints;                          // problem task indices, in order
    std::array<std::vector<std::vector<int>>, 2> slot;  // [agent][segment 0..J] singles
};

std::array<std::vector<int>, 2> flatten(const SlotPlan& p) {
    std::array<std::vector<int>, 2> seq;
    for (int a = 0; a < 2; ++a) {
        for (std::size_t k = 0; k <= p.joints.size(); ++k) {
            const auto& s = p.slot[static_cast<std::size_t>(a)][k];
            seq[static_cast<std::size_t>(a)].insert(seq[static_cast<std::size_t>(a)].end(), s.begin(), s.end());
            if (k < p.joints.size()) seq[static_cast<std::size_t>(a)].push_back(p.joints[k]);
        }
    }
    return seq;
}

// Times a slot plan that may hold only some of the tasks (docs/model.md §5.3 timing).
Cost evaluate(const AllocationProblem& problem, const SlotPlan& p) {
    std::array<Vec2, 2> pos;
    for (int a = 0; a < 2; ++a) {
        const AgentStart& s = problem.agents[a];
        pos[a] = s.waiting ? problem.tasks[s.first].pos : s.pos;
    }
    std::array<double, 2> time = {0, 0};
    Cost cost{0, 0};
    for (std::size_t k = 0; k <= p.joints.size(); ++k) {
        for (int a = 0; a < 2; ++a) {
            for (int t : p.slot[a][k]) {
                time[a] += (problem.tasks[t].pos - pos[a]).norm() / problem.speed;
                pos[a] = problem.tasks[t].pos;
                cost.total += time[a];
                cost.makespan = std::max(cost.makespan, time[a]);
            }
            if (k < p.joints.size()) {
                time[a] += (problem.tasks[p.joints[k]].pos - pos[a]).norm() / problem.speed;
                pos[a] = problem.tasks[p.joints[k]].pos;
            }
        }
        if (k < p.joints.size()) {
            const double done = std::max(time[0], time[1]);
            time = {done, done};
            cost.total += done;
            cost.makespan = std::max(cost.makespan, done);
        }
    }
    return cost;
}

// Greedy insertion of every task at its best place, then first-improvement
// moves (relocate a single task, move a joint task in the order) until none
// helps or the deadline passes. Forced first tasks stay first.
SlotPlan heuristic_plan(const AllocationProblem& problem, Clock::time_point deadline) {
    const int n = static_cast<int>(problem.tasks.size());
    const int fh = problem.agents[0].first, fr = problem.agents[1].first;
    SlotPlan plan;
    plan.slot[0].resize(1);
    plan.slot[1].resize(1);
    // Forced tasks first.
    int forced_joint = -1;
    for (int a = 0; a < 2; ++a) {
        const int f = problem.agents[a].first;
        if (f < 0) continue;
        if (problem.tasks[f].joint)
            forced_joint = f;
        else
            plan.slot[a][0].push_back(f);
    }
    if (forced_joint >= 0) {
        plan.joints.push_back(forced_joint);
        plan.slot[0].emplace_back();
        plan.slot[1].emplace_back();
    }
    auto locked_joint = [&](std::size_t k) { return k == 0 && forced_joint >= 0; };
    // Joint tasks can be inserted at position 0 only without a forced joint,
    // and singles in segment 0 of an agent forced to a joint never.
    auto slot_open = [&](int a, std::size_t k) {
        const int f = problem.agents[a].first;
        return !(k == 0 && f >= 0 && problem.tasks[f].joint);
    };
    auto first_pos = [&](int a, std::size_t k) -> std::size_t {
        const int f = problem.agents[a].first;
        return (k == 0 && f >= 0 && !problem.tasks[f].joint) ? 1 : 0;
    };

    auto insert_joint = [&](SlotPlan& p, int t, std::size_t k) {
        p.joints.insert(p.joints.begin() + static_cast<std::ptrdiff_t>(k), t);
        // Segment k splits: the singles before the new joint stay in k; after it, k+1 starts empty.
        for (int a = 0; a < 2; ++a)
            p.slot[a].insert(p.slot[a].begin() + static_cast<std::ptrdiff_t>(k) + 1, std::vector<int>{});
    };

    // Joint tasks by nearest insertion, then singles.
    std::vector<int> order;
    for (int t = 0; t < n; ++t)
        if (problem.tasks[t].joint && t != forced_joint) order.push_back(t);
    for (int t = 0; t < n; ++t)
        if (!problem.tasks[t].joint && t != fh && t != fr) order.push_back(t);
    for (int t : order) {
        SlotPlan best_plan;
        Cost best;
        if (problem.tasks[t].joint) {
            for (std::size_t k = forced_joint >= 0 ? 1 : 0; k <= plan.joints.size(); ++k) {
                SlotPlan p = plan;
                insert_joint(p, t, k);
                const Cost c = evaluate(problem, p);
                if (better(c, best)) best = c, best_plan = std::move(p);
            }
        } else {
            for (int a = 0; a < 2; ++a)
                for (std::size_t k = 0; k <= plan.joints.size(); ++k) {
                    if (!slot_open(a, k)) continue;
                    for (std::size_t i = first_pos(a, k); i <= plan.slot[a][k].size(); ++i) {
                        SlotPlan p = plan;
                        p.slot[a][k].insert(p.slot[a][k].begin() + static_cast<std::ptrdiff_t>(i), t);
                        const Cost c = evaluate(problem, p);
                        if (better(c, best)) best = c, best_plan = std::move(p);
                    }
                }
        }
        plan = std::move(best_plan);
    }

    // Local search.
    Cost current = evaluate(problem, plan);
    bool improved = true;
    while (improved && Clock::now() < deadline) {
        improved = false;
        // Relocate each single task.
        for (int a0 = 0; a0 < 2 && !improved; ++a0)
            for (std::size_t k0 = 0; k0 <= plan.joints.size() && !improved; ++k0)
                for (std::size_t i0 = first_pos(a0, k0); i0 < plan.slot[a0][k0].size() && !improved; ++i0) {
                    SlotPlan base = plan;
                    const int t = base.slot[a0][k0][i0];
                    base.slot[a0][k0].erase(base.slot[a0][k0].begin() + static_cast<std::ptrdiff_t>(i0));
                    for (int a = 0; a < 2 && !improved; ++a)
                        for (std::size_t k = 0; k <= base.joints.size() && !improved; ++k) {
                            if (!slot_open(a, k)) continue;
                            for (std::size_t i = first_pos(a, k); i <= base.slot[a][k].size(); ++i) {
                                SlotPlan p = base;
                                p.slot[a][k].insert(p.slot[a][k].begin() + static_cast<std::ptrdiff_t>(i), t);
                                const Cost c = evaluate(problem, p);
                                if (better(c, current)) {
                                    current = c, plan = std::move(p), improved = true;
                                    break;
                                }
                            }
                        }
                }
        // Swap two joint tasks in the order.
        for (std::size_t x = 0; x < plan.joints.size() && !improved; ++x)
            for (std::size_t y = x + 1; y < plan.joints.size() && !improved; ++y) {
                if (locked_joint(x)) continue;
                SlotPlan p = plan;
                std::swap(p.joints[x], p.joints[y]);
                const Cost c = evaluate(problem, p);
                if (better(c, current)) current = c, plan = std::move(p), improved = true;
            }
    }
    return plan;
}

Plan SearchAllocator::solve(const AllocationProblem& problem) {
    const auto started = Clock::now();
    validate_problem(problem);
    problem_ = &problem;
    deadline_ = started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.time_limit));
    work_ = 0;
    const int n = static_cast<int>(problem.tasks.size());
    const int fh = problem.agents[0].first, fr = problem.agents[1].first;

    Plan plan;
    auto finish = [&](Plan& p) -> Plan& {
        p.solve_seconds = std::chrono::duration<double>(Clock::now() - started).count();
        return p;
    };
    auto set_sequences = [&](Plan& p, std::array<std::vector<int>, 2> seq) {
        const auto schedule = schedule_plan(problem, seq[0], seq[1]);
        if (!schedule) throw SolverError("search allocator: internal error, built an invalid plan");
        p.sequence = std::move(seq);
        p.completion = schedule->completion;
        p.makespan = schedule->makespan;
        p.total = schedule->total;
    };

    // Forced first tasks that no plan can satisfy: two different joint tasks
    // (the joint order would differ), or one single task for both agents.
    if (fh >= 0 && fr >= 0) {
        const bool both_joint = problem.tasks[fh].joint && problem.tasks[fr].joint;
        if ((both_joint && fh != fr) || (fh == fr && !problem.tasks[fh].joint)) {
            plan.status = SolveStatus::infeasible;
            return finish(plan);
        }
    }
    if (n == 0) {
        plan.status = SolveStatus::optimal;
        return finish(plan);
    }

    single_.clear();
    joint_.clear();
    for (int t = 0; t < n; ++t) {
        if (problem.tasks[t].joint)
            joint_.push_back(t);
        else if (t != fh && t != fr)
            single_.push_back(t);
    }
    n_single_ = static_cast<int>(single_.size());
    n_joint_ = static_cast<int>(joint_.size());

    // A heuristic incumbent guards against the time limit. Small problems (all
    // the simulator's) skip it: the exact search is faster than the heuristic.
    bool have_incumbent = false;
    auto use_heuristic = [&](Clock::time_point deadline) {
        set_sequences(plan, flatten(heuristic_plan(problem, deadline)));
        plan.status = SolveStatus::time_limit;
        have_incumbent = true;
    };
    const double states = std::ldexp(static_cast<double>(n_joint_ + 1), n_joint_ + n_single_);
    const double paths = std::ldexp(static_cast<double>((n_joint_ + 2) * (n_single_ + n_joint_ + 2)), n_single_);
    if (states > 2e4 || paths > 2e5) use_heuristic(deadline_);
    if (n_single_ > 20 || n_joint_ > 12 || states > 4e6 || paths > 2e7) return finish(plan);  // tables too big

    try {
        // Points: free singles, joints, the human's and the robot's path start.
        n_points_ = n_single_ + n_joint_ + 2;
        std::vector<Vec2> point(static_cast<std::size_t>(n_points_));
        for (int s = 0; s < n_single_; ++s) point[s] = problem.tasks[single_[s]].pos;
        for (int j = 0; j < n_joint_; ++j) point[point_joint(j)] = problem.tasks[joint_[j]].pos;
        tables_.resize(static_cast<std::size_t>(n_joint_ + 2));
        for (int a = 0; a < 2; ++a) {
            const AgentStart& s = problem.agents[a];
            PathTable& t = tables_[static_cast<std::size_t>(n_joint_ + a)];
            t.base = Label{};
            Vec2 p = s.pos;
            if (s.first >= 0 && !problem.tasks[s.first].joint) {
                // A forced single task starts this agent's path: it begins there.
                const double d = (problem.tasks[s.first].pos - s.pos).norm() / problem.speed;
                t.base = {d, d, -1, -1};
                p = problem.tasks[s.first].pos;
            } else if (s.waiting) {
                p = problem.tasks[s.first].pos;
            }
            point[point_start(a)] = p;
            t.start_point = point_start(a);
        }
        time_.resize(static_cast<std::size_t>(n_points_ * n_points_));
        for (int i = 0; i < n_points_; ++i)
            for (int j = 0; j < n_points_; ++j)
                time_[static_cast<std::size_t>(i * n_points_ + j)] = (point[i] - point[j]).norm() / problem.speed;
        for (int j = 0; j < n_joint_; ++j) {
            tables_[j].start_point = point_joint(j);
            tables_[j].base = Label{};
        }
        for (auto& t : tables_) build_table(t);
        segment_.assign((static_cast<std::size_t>(n_joint_) * static_cast<std::size_t>(n_joint_ + 1)) << n_single_,
                        SegmentMemo{});
        state_.assign((static_cast<std::size_t>(n_joint_) << n_joint_) << n_single_, StateMemo{});

        // The first segment, from the agents' own starts.
        const PathTable& human = tables_[static_cast<std::size_t>(n_joint_)];
        const PathTable& robot = tables_[static_cast<std::size_t>(n_joint_ + 1)];
        const std::uint32_t all_singles = (1u << n_single_) - 1;
        const std::uint32_t all_joints = (1u << n_joint_) - 1;
        auto joint_id = [&](int task) { return static_cast<int>(std::find(joint_.begin(), joint_.end(), task) - joint_.begin()); };
        const int forced = fh >= 0 && problem.tasks[fh].joint ? joint_id(fh)
                           : fr >= 0 && problem.tasks[fr].joint ? joint_id(fr)
                                                                : -1;
        const bool human_empty = fh >= 0 && problem.tasks[fh].joint;
        const bool robot_empty = fr >= 0 && problem.tasks[fr].joint;
        const int k_tasks = n_joint_ + n_single_;  // tasks after the forced singles
        Cost best;
        Split best_first;
        int best_next = -1;
        if (n_joint_ == 0) {
            best_first = best_split(human, robot, n_joint_, all_singles, human_empty, robot_empty);
            best = {best_first.duration, best_first.sum};
        } else {
            for (int q = 0; q < n_joint_; ++q) {
                if (forced >= 0 && q != forced) continue;
                std::uint32_t c = all_singles;
                for (;;) {
                    const Split s = best_split(human, robot, q, c, human_empty, robot_empty);
                    if (s.human) {
                        const StateMemo& after = state(q, all_joints ^ (1u << q), all_singles ^ c);
                        const int k_after = k_tasks - 1 - std::popcount(c);
                        const Cost cost{s.duration + after.cost.makespan,
                                        s.sum + s.duration + k_after * s.duration + after.cost.total};
                        if (better(cost, best)) best = cost, best_first = s, best_next = q;
                    }
                    if (c == 0) break;
                    c = (c - 1) & all_singles;
                }
            }
        }
        if (!best_first.human) return finish(plan);  // cannot happen for a feasible problem

        // Rebuild the sequences.
        std::array<std::vector<int>, 2> seq;
        for (int a = 0; a < 2; ++a) {
            const int f = problem.agents[a].first;
            if (f >= 0 && !problem.tasks[f].joint) seq[a].push_back(f);
        }
        append_path(seq[0], human, *best_first.human);
        append_path(seq[1], robot, *best_first.robot);
        int at = best_next;
        std::uint32_t joints_left = all_joints;
        std::uint32_t singles_left = all_singles ^ best_first.mask;
        while (at >= 0) {
            seq[0].push_back(joint_[at]);
            seq[1].push_back(joint_[at]);
            joints_left ^= 1u << at;
            const StateMemo& m = state(at, joints_left, singles_left);
            const int end = m.next < 0 ? n_joint_ : m.next;
            const Split& s = segment(at, end, m.mask);
            append_path(seq[0], tables_[at], *s.human);
            append_path(seq[1], tables_[at], *s.robot);
            singles_left ^= m.mask;
            at = m.next;
        }
        Plan exact;
        set_sequences(exact, std::move(seq));
        // The re-simulated plan must reach the optimum the tables claim, and be
        // no worse than the heuristic; otherwise keep the heuristic (a bug guard).
        if (std::abs(exact.makespan - best.makespan) > 1e-6 || std::abs(exact.total - best.total) > 1e-6)
            throw SolverError("search allocator: internal error, plan does not match its cost");
        exact.status = SolveStatus::optimal;
        if (have_incumbent && lex_better(plan.makespan, plan.total, exact.makespan, exact.total))
            throw SolverError("search allocator: internal error, heuristic beat the exact search");
        plan = std::move(exact);
    } catch (const TimeUp&) {
        if (!have_incumbent) use_heuristic(Clock::now());  // greedy insertion only
    }
    return finish(plan);
}

}  // namespace

std::unique_ptr<Allocator> make_search_allocator(AllocatorOptions options) {
    if (!(options.time_limit > 0)) throw ParameterError("search allocator: time_limit must be > 0 seconds");
    return std::make_unique<SearchAllocator>(options);
}

}  // namespace hrc
