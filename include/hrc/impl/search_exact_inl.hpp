#pragma once
// The search allocator's exact search (docs/model.md §5; docs/allocation.md).
//
// Both agents leave a joint task together, so a plan splits into segments
// between consecutive joint tasks; in a segment each agent walks a path
// through its own single tasks to the next joint task (or, in the last one,
// stops), and the segment lasts the longer of the two paths. The makespan is
// the sum of the segments' durations, and a state "both agents on joint task
// `at`, these joint and single tasks left" does not depend on how it was
// reached. So:
//
// Phase 1 (the makespan): Held-Karp shortest paths from every path start,
// the shortest segment for every (start, end, set of singles) as the best
// split of the set between the agents, and a dynamic program over the states
// for the optimal makespan of the rest of the plan from each.
//
// Phase 2 (the total, then the tie rule): in a lexicographically optimal plan
// every segment is makespan-tight (its duration plus the optimal rest equals
// the state's optimal makespan), so phase 2 follows only tight choices from
// the start. There the sum of completion times needs, per agent, the paths
// not dominated in (length, sum), found with Pareto labels over subsets on
// demand. From a state with k tasks left, a segment of duration D and sum s
// followed by a rest (M', T') costs (D + M', s + (k_after + 1) D + T'), which
// is monotone in the rest, so each state's own canonical rest is the one to
// use. Ties are broken by the canonical key (docs/model.md §5): the human's
// whole sequence, then the robot's, compared lexicographically.

#include "hrc/detail/search_exact.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace hrc::detail {

// Two makespans or totals within this are tied (docs/model.md §5) [s]: one
// tolerance for both, as makespan_tie == total_tie.
static_assert(makespan_tie == total_tie);
inline constexpr double exact_tie = makespan_tie;

constexpr int lowest(std::uint32_t bits) { return std::countr_zero(bits); }
constexpr std::uint32_t bit(int i) { return std::uint32_t{1} << i; }

// The minimum over the splits (c, set ^ c) of a set of combine(a[c], b[set ^ c]):
// the tables' inner loops, 3^S steps in all. The subsets come in pairs, with
// and without the set's lowest task, which go to two running minima: half the
// loop's steps, and two independent chains instead of one. A minimum is one of
// its values whatever the order, so the result is the same number as a single
// pass (the values are never NaN).
template <class Combine>
inline double min_over_splits(const double* a, const double* b, std::uint32_t set, Combine combine) {
    if (set == 0) return combine(a[0], b[0]);
    const std::uint32_t low = set & (~set + 1), rest = set ^ low;
    double with_low = inf, without_low = inf;
    for (std::uint32_t sub = rest;; sub = (sub - 1) & rest) {
        with_low = std::min(with_low, combine(a[sub | low], b[rest ^ sub]));
        without_low = std::min(without_low, combine(a[sub], b[(rest ^ sub) | low]));
        if (sub == 0) break;
    }
    return std::min(with_low, without_low);
}
// The two ways of combining a split: a segment then the rest (their
// durations add), and the two agents' paths in one segment (the longer counts).
struct Add {
    double operator()(double x, double y) const { return x + y; }
};
struct Longer {
    double operator()(double x, double y) const { return std::max(x, y); }
};

// Free singles and joints of a problem (forced single tasks are path starts).
HRC_INLINE std::array<int, 2> count_free_tasks(const AllocationProblem& problem, const Firsts& first) {
    std::array<int, 2> n{0, 0};
    for (int i = 0; i < problem.size(); ++i) {
        const ProblemIndex t{i};
        if (problem.task(t).joint)
            ++n[1];
        else if (t != first[0] && t != first[1])
            ++n[0];
    }
    return n;
}

HRC_INLINE ExactSearchSize exact_search_size(const AllocationProblem& problem, const Firsts& first) {
    const auto [s, j] = count_free_tasks(problem, first);
    ExactSearchSize size;
    size.singles = s;
    size.joints = j;
    // 3^s by products, exact up to 3^33 (below 2^53) and so equal to std::pow,
    // without its cost at every solve of a small problem.
    double splits = 1;
    if (s <= 33)
        for (int i = 0; i < s; ++i) splits *= 3;
    else
        splits = std::pow(3.0, s);
    const double subsets = std::ldexp(1.0, s), joint_sets = std::ldexp(1.0, j);
    const double doubles = subsets * (s + (j + 2.0) * (j + 1.0) + (j + 1.0) * (j + 1.0) + j * joint_sets);
    // Labels: a range per (start, set, last) and about two 24-byte labels each, at most.
    size.bytes = 8 * doubles + 4 * j * joint_sets * subsets + 60 * (j + 2.0) * s * subsets;
    // Held-Karp and the walks to the ends; the segments (half the splits from a
    // joint task, all from the starts); the states' choices.
    const double held_karp = (j + 2.0) * (s * (s - 1.0) * subsets / 4 + (j + 1.0) * s * subsets / 2);
    const double segments = (j * j / 2.0 + std::max(j, 1)) * splits;
    const double states = j * (j - 1.0) * joint_sets / 4 * splits;
    size.steps = held_karp + segments + states;
    return size;
}

HRC_INLINE const ExactSearch::Result& ExactSearch::solve(const AllocationProblem& problem, const Firsts& first,
                                                         std::chrono::steady_clock::time_point deadline) {
    problem_ = &problem;
    deadline_ = deadline;
    work_ = 0;
    single_.clear();
    joint_.clear();
    for (int i = 0; i < problem.size(); ++i) {
        const ProblemIndex t{i};
        if (problem.task(t).joint)
            joint_.push_back(t);
        else if (t != first[0] && t != first[1])
            single_.push_back(t);
    }
    s_ = static_cast<int>(single_.size());
    j_ = static_cast<int>(joint_.size());

    // Points: free singles, joints, the human's and the robot's path starts.
    n_points_ = s_ + j_ + 2;
    std::vector<Vec2>& point = point_;
    point.resize(static_cast<std::size_t>(n_points_));
    for (int s = 0; s < s_; ++s) point[s] = problem.task(single_[s]).pos;
    for (int j = 0; j < j_; ++j) point[joint_point(j)] = problem.task(joint_[j]).pos;
    forced_joint_ = -1;
    for (int a = 0; a < 2; ++a) {
        const AgentStart& agent = problem.agents[a];
        const auto ua = static_cast<std::size_t>(a);
        base_[ua] = Label{};
        empty_first_[ua] = false;
        Vec2 p = agent.pos;
        if (first[ua] && !problem.task(*first[ua]).joint) {
            // A forced single task starts this agent's path: it is done on arrival.
            const double d = (problem.task(*first[ua]).pos - agent.pos).norm() / problem.speed;
            base_[ua] = {d, d, -1, -1};
            p = problem.task(*first[ua]).pos;
        } else if (first[ua]) {
            forced_joint_ = static_cast<int>(std::find(joint_.begin(), joint_.end(), *first[ua]) - joint_.begin());
            empty_first_[ua] = true;
            if (agent.waiting) p = problem.task(*first[ua]).pos;
        }
        point[start_point(j_ + a)] = p;
    }
    // Travel times are symmetric to the bit (a difference and its negation
    // have the same norm), so each pair's square root is taken once: at small
    // sizes these are a noticeable part of the solve.
    time_.resize(static_cast<std::size_t>(n_points_ * n_points_));
    for (int a = 0; a < n_points_; ++a) {
        time_[static_cast<std::size_t>(a * n_points_ + a)] = 0;
        for (int b = a + 1; b < n_points_; ++b) {
            const double t = (point[a] - point[b]).norm() / problem.speed;
            time_[static_cast<std::size_t>(a * n_points_ + b)] = t;
            time_[static_cast<std::size_t>(b * n_points_ + a)] = t;
        }
    }

    // Phase 1.
    build_paths();
    build_segments();
    build_rest();
    const std::uint32_t all_singles = bit(s_) - 1, all_joints = bit(j_) - 1;
    double optimum = inf;  // the optimal makespan [s]
    if (j_ == 0) {
        optimum = seg_row(j_, j_)[all_singles];
    } else {
        for (int q = 0; q < j_; ++q) {
            if (forced_joint_ >= 0 && q != forced_joint_) continue;
            const double* seg = seg_row(j_, q);
            const double* rest = rest_row(q, all_joints ^ bit(q));
            optimum = std::min(optimum, min_over_splits(seg, rest, all_singles, Add{}));
        }
    }
    if (!std::isfinite(optimum)) throw LogicError("search allocator: internal error, no plan found");

    // Phase 2.
    len_cap_ = optimum + exact_tie;
    labels_.clear();
    label_range_.resize(static_cast<std::size_t>(j_ + 2));
    for (auto& table : label_range_) table.clear();  // filled on first use; keeps the capacity
    node_of_.assign((static_cast<std::size_t>(j_) << j_) << s_, -1);
    nodes_.clear();
    words_.clear();
    const int root = visit(j_, all_joints, all_singles, optimum);

    const Node& r = nodes_[static_cast<std::size_t>(root)];
    for (int a = 0; a < 2; ++a) {
        const auto ua = static_cast<std::size_t>(a);
        auto& seq = result_.sequence[ua];
        full_word(r, a, seq);
        if (first[ua] && !problem.task(*first[ua]).joint) seq.insert(seq.begin(), *first[ua]);
    }
    result_.makespan = r.makespan;
    result_.total = r.total;
    return result_;
}

HRC_INLINE void ExactSearch::build_paths() {
    const std::uint32_t full = bit(s_);
    const auto us = static_cast<std::size_t>(s_);
    path_.resize(full * us);
    end_.assign((static_cast<std::size_t>((j_ + 2) * (j_ + 1))) << s_, inf);
    for (int st = 0; st < j_ + 2; ++st) {
        const int from = start_point(st);
        const double base_len = base(st).len;
        // Held-Karp: the shortest path from the start through `mask` ending at `last`.
        for (std::uint32_t mask = 1; mask < full; ++mask) {
            tick();
            for (std::uint32_t lasts = mask; lasts; lasts &= lasts - 1) {
                const int last = lowest(lasts);
                const std::uint32_t prev = mask ^ bit(last);
                double best = inf;
                if (prev == 0) {
                    best = base_len + tt(from, last);
                } else {
                    for (std::uint32_t ps = prev; ps; ps &= ps - 1) {
                        const int p = lowest(ps);
                        best = std::min(best, path_[prev * us + static_cast<std::size_t>(p)] + tt(p, last));
                    }
                }
                path_[mask * us + static_cast<std::size_t>(last)] = best;
            }
        }
        // Then on to each end: a joint task, or none (e = J: the agent stops at its last task).
        for (int e = 0; e <= j_; ++e) {
            double* row = end_row(st, e);
            const int to = e < j_ ? joint_point(e) : -1;
            row[0] = base_len + (to >= 0 ? tt(from, to) : 0.0);
            for (std::uint32_t mask = 1; mask < full; ++mask) {
                double best = inf;
                for (std::uint32_t lasts = mask; lasts; lasts &= lasts - 1) {
                    const int last = lowest(lasts);
                    best = std::min(best,
                                    path_[mask * us + static_cast<std::size_t>(last)] + (to >= 0 ? tt(last, to) : 0.0));
                }
                row[mask] = best;
            }
        }
    }
}

HRC_INLINE void ExactSearch::build_segments() {
    const std::uint32_t full = bit(s_);
    seg_.assign((static_cast<std::size_t>((j_ + 1) * (j_ + 1))) << s_, inf);
    // From a joint task both agents start at the same point: a split and its
    // mirror image last the same, so only the splits whose human part holds
    // the set's lowest task are tried.
    for (int from = 0; from < j_; ++from)
        for (int e = 0; e <= j_; ++e) {
            if (e == from) continue;
            const double* ends = end_row(from, e);
            double* out = seg_row(from, e);
            out[0] = ends[0];
            for (std::uint32_t c = 1; c < full; ++c) {
                tick();
                // The human's part holds `low`: ends[low | sub] is (ends + low)[sub].
                const std::uint32_t low = c & (~c + 1), rest = c ^ low;
                out[c] = min_over_splits(ends + low, ends, rest, Longer{});
            }
        }
    // The first segment, from the agents' own starts, ends at a joint task (the
    // forced one if any) or, without joint tasks, nowhere.
    for (int e = 0; e <= j_; ++e) {
        if ((j_ > 0 && e == j_) || (forced_joint_ >= 0 && e != forced_joint_)) continue;
        const double* human = end_row(j_, e);
        const double* robot = end_row(j_ + 1, e);
        double* out = seg_row(j_, e);
        for (std::uint32_t c = 0; c < full; ++c) {
            tick();
            if (empty_first_[0] || empty_first_[1])
                out[c] = empty_first_[0] ? (empty_first_[1] ? (c == 0 ? std::max(human[0], robot[0]) : inf)
                                                            : std::max(human[0], robot[c]))
                                         : std::max(human[c], robot[0]);
            else
                out[c] = min_over_splits(human, robot, c, Longer{});
        }
    }
}

HRC_INLINE void ExactSearch::build_rest() {
    if (j_ == 0) return;
    const std::uint32_t full = bit(s_);
    rest_.assign((static_cast<std::size_t>(j_) << j_) << s_, inf);
    // Numeric order of the joint sets puts every set after its subsets.
    for (std::uint32_t joints = 0; joints < bit(j_); ++joints)
        for (int at = 0; at < j_; ++at) {
            if (joints & bit(at)) continue;
            double* out = rest_row(at, joints);
            if (joints == 0) {
                std::copy(seg_row(at, j_), seg_row(at, j_) + full, out);
                continue;
            }
            for (std::uint32_t qs = joints; qs; qs &= qs - 1) {
                const int q = lowest(qs);
                const double* seg = seg_row(at, q);
                const double* after = rest_row(q, joints ^ bit(q));
                for (std::uint32_t singles = 0; singles < full; ++singles) {
                    tick();
                    out[singles] = std::min(out[singles], min_over_splits(seg, after, singles, Add{}));
                }
            }
        }
}

HRC_INLINE ExactSearch::Range ExactSearch::labels(int st, std::uint32_t mask, int last) {
    auto& table = label_range_[static_cast<std::size_t>(st)];
    const auto us = static_cast<std::size_t>(s_);
    if (table.empty()) table.assign(static_cast<std::size_t>(bit(s_)) * us, Range{});
    const std::size_t index = mask * us + static_cast<std::size_t>(last);
    if (table[index].done) return table[index];
    tick();
    const std::uint32_t prev = mask ^ bit(last);
    for (std::uint32_t ps = prev; ps; ps &= ps - 1) labels(st, prev, lowest(ps));  // children first
    const std::size_t begin = labels_.size();
    if (prev == 0) {
        const Label b = base(st);
        const double len = b.len + tt(start_point(st), last);
        if (len <= len_cap_) labels_.push_back({len, b.sum + len, -1, -1});
    } else {
        for (std::uint32_t ps = prev; ps; ps &= ps - 1) {
            const int p = lowest(ps);
            const Range r = table[prev * us + static_cast<std::size_t>(p)];
            const double step = tt(p, last);
            for (std::uint32_t i = r.begin; i < r.end; ++i) {
                const Label l = labels_[i];
                const double len = l.len + step;
                if (len <= len_cap_) labels_.push_back({len, l.sum + len, p, static_cast<int>(i)});
            }
        }
    }
    prune(last, begin);
    table[index] = {static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(labels_.size()), true};
    return table[index];
}

// Drops the labels no canonical plan can use. A label B is dropped for a label
// A that is no longer and has no larger sum, unless their sums tie and B's path
// comes first in the key order: B may then still be a path's end (where only
// the sum and the segment's bound count), though no longer a prefix of one.
HRC_INLINE void ExactSearch::prune(int last, std::size_t begin) {
    const std::size_t n = labels_.size() - begin;
    if (n <= 1) return;
    keep_.assign(n, 1);
    for (std::size_t i = 0; i < n; ++i) {
        const Label b = labels_[begin + i];
        for (std::size_t k = 0; k < n && keep_[i]; ++k) {
            if (k == i) continue;
            const Label a = labels_[begin + k];
            if (a.len > b.len + exact_tie || a.sum > b.sum + exact_tie) continue;
            if (a.sum < b.sum - exact_tie ||
                path_less(last, static_cast<int>(begin + k), last, static_cast<int>(begin + i)))
                keep_[i] = 0;
        }
    }
    std::size_t out = begin;
    for (std::size_t i = 0; i < n; ++i)
        if (keep_[i]) labels_[out++] = labels_[begin + i];
    labels_.resize(out);
}

HRC_INLINE void ExactSearch::path_word(int last, int label, std::vector<ProblemIndex>& out) const {
    out.clear();
    while (last >= 0) {
        out.push_back(single_[static_cast<std::size_t>(last)]);
        const Label& l = labels_[static_cast<std::size_t>(label)];
        last = l.prev_last;
        label = l.prev_label;
    }
    std::reverse(out.begin(), out.end());
}

HRC_INLINE bool ExactSearch::path_less(int last_a, int label_a, int last_b, int label_b) {
    path_word(last_a, label_a, word_a_);
    path_word(last_b, label_b, word_b_);
    return word_a_ < word_b_;
}

// The path of least sum over `mask` from start `st` to end `e` whose arrival
// there is within `bound`; of tied sums the first in the key order.
HRC_INLINE ExactSearch::PathChoice ExactSearch::best_path(int st, int e, std::uint32_t mask, double bound) {
    PathChoice best;
    best.sum = inf;
    const int to = e < j_ ? joint_point(e) : -1;
    if (mask == 0) {
        const Label b = base(st);
        const double len = b.len + (to >= 0 ? tt(start_point(st), to) : 0.0);
        if (len <= bound + exact_tie) best = {len, b.sum, -1, -1, true};
        return best;
    }
    for (std::uint32_t lasts = mask; lasts; lasts &= lasts - 1) {
        const int last = lowest(lasts);
        const Range r = labels(st, mask, last);
        const double step = to >= 0 ? tt(last, to) : 0.0;
        for (std::uint32_t i = r.begin; i < r.end; ++i) {
            const Label& l = labels_[i];
            const double len = l.len + step;
            if (len > bound + exact_tie) continue;
            if (!best.found || l.sum < best.sum - exact_tie ||
                (l.sum <= best.sum + exact_tie && path_less(last, static_cast<int>(i), best.last, best.label)))
                best = {len, l.sum, last, static_cast<int>(i), true};
        }
    }
    return best;
}

// The best split of a segment whose duration is within `bound`: least sum,
// then the human's part first in the key order, then the robot's. Returned as
// a node without a child: makespan = the segment's duration, total = its sum
// (infinite makespan: no split fits); its words are appended to words_ (joint
// task `e` closing both).
HRC_INLINE ExactSearch::Node ExactSearch::best_split(int from, int e, std::uint32_t mask, double bound) {
    const bool first = from == j_;
    const int hs = first ? j_ : from, rs = first ? j_ + 1 : from;
    const double* human_end = end_row(hs, e);
    const double* robot_end = end_row(rs, e);
    PathChoice best_h, best_r;
    double best_sum = inf;
    for (std::uint32_t a = mask;; a = (a - 1) & mask) {
        const std::uint32_t b = mask ^ a;
        const bool allowed = !(first && ((empty_first_[0] && a != 0) || (empty_first_[1] && b != 0)));
        // The shortest paths bound the lengths from below: most splits stop here.
        if (allowed && human_end[a] <= bound + exact_tie && robot_end[b] <= bound + exact_tie) {
            const PathChoice h = best_path(hs, e, a, bound);
            const PathChoice r = h.found ? best_path(rs, e, b, bound) : PathChoice{};
            if (h.found && r.found) {
                const double sum = h.sum + r.sum;
                bool take = !best_h.found || sum < best_sum - exact_tie;
                if (!take && sum <= best_sum + exact_tie) {
                    // The parts as they go into the sequences, closed by the joint
                    // task: [e] comes after [x, e] when x < e.
                    auto part = [&](const PathChoice& p, std::vector<ProblemIndex>& out) {
                        path_word(p.last, p.label, out);
                        if (e < j_) out.push_back(joint_[static_cast<std::size_t>(e)]);
                    };
                    part(h, word_a_);
                    part(best_h, word_b_);
                    if (word_a_ != word_b_) {
                        take = word_a_ < word_b_;
                    } else {
                        part(r, word_a_);
                        part(best_r, word_b_);
                        take = word_a_ < word_b_;
                    }
                }
                if (take) best_h = h, best_r = r, best_sum = sum;
            }
        }
        if (a == 0) break;
    }
    Node node;
    if (!best_h.found) {
        node.makespan = inf;
        return node;
    }
    node.makespan = std::max(best_h.len, best_r.len);  // the segment's duration
    node.total = best_sum;
    const std::array<const PathChoice*, 2> choice = {&best_h, &best_r};
    for (int a = 0; a < 2; ++a) {
        path_word(choice[a]->last, choice[a]->label, word_a_);
        node.begin[a] = static_cast<std::uint32_t>(words_.size());
        words_.insert(words_.end(), word_a_.begin(), word_a_.end());
        if (e < j_) words_.push_back(joint_[static_cast<std::size_t>(e)]);
        node.end[a] = static_cast<std::uint32_t>(words_.size());
    }
    return node;
}

HRC_INLINE void ExactSearch::full_word(const Node& node, int agent, std::vector<ProblemIndex>& out) const {
    out.clear();
    const Node* n = &node;
    for (;;) {
        out.insert(out.end(), words_.begin() + n->begin[agent], words_.begin() + n->end[agent]);
        if (n->child < 0) break;
        n = &nodes_[static_cast<std::size_t>(n->child)];
    }
}

// The canonical rest of the plan from a state (at = J: the start), among the
// choices whose makespan is `target`, the state's optimum from phase 1.
HRC_INLINE int ExactSearch::visit(int at, std::uint32_t joints, std::uint32_t singles, double target) {
    const bool first = at == j_;
    const std::size_t state = first ? 0 : (((static_cast<std::size_t>(at) << j_) | joints) << s_) | singles;
    if (!first && node_of_[state] >= 0) return node_of_[state];
    tick();
    const int k = std::popcount(joints) + std::popcount(singles);
    Node best;
    bool have = false;
    if (joints == 0) {
        best = best_split(at, j_, singles, seg_row(at, j_)[singles]);
        have = std::isfinite(best.makespan);
    } else {
        std::vector<ProblemIndex> best_word, word;
        for (std::uint32_t qs = joints; qs; qs &= qs - 1) {
            const int q = lowest(qs);
            if (first && forced_joint_ >= 0 && q != forced_joint_) continue;
            const std::uint32_t left = joints ^ bit(q);
            const double* seg = seg_row(at, q);
            const double* after = rest_row(q, left);
            for (std::uint32_t c = singles;; c = (c - 1) & singles) {
                if (seg[c] + after[singles ^ c] <= target + exact_tie) {  // makespan-tight
                    const int child = visit(q, left, singles ^ c, after[singles ^ c]);
                    const std::size_t words_before = words_.size();
                    Node cand = best_split(at, q, c, seg[c]);
                    const Node& rest = nodes_[static_cast<std::size_t>(child)];
                    const int k_after = k - 1 - std::popcount(c);
                    const double duration = cand.makespan;
                    cand.makespan = duration + rest.makespan;
                    cand.total += (k_after + 1) * duration + rest.total;
                    cand.child = child;
                    bool take = !have || lex_better(cand.makespan, cand.total, best.makespan, best.total);
                    if (!take && !lex_better(best.makespan, best.total, cand.makespan, cand.total)) {
                        // Tied: the human's sequence first in the key order, then the robot's.
                        for (int a = 0; a < 2; ++a) {
                            full_word(cand, a, word);
                            full_word(best, a, best_word);
                            if (word != best_word) {
                                take = word < best_word;
                                break;
                            }
                        }
                    }
                    if (std::isfinite(duration) && take) {
                        best = cand;
                        have = true;
                    } else {
                        words_.resize(words_before);
                    }
                }
                if (c == 0) break;
            }
        }
    }
    if (!have) throw LogicError("search allocator: internal error, a state has no tight choice");
    nodes_.push_back(best);
    const int id = static_cast<int>(nodes_.size()) - 1;
    if (!first) node_of_[state] = id;
    return id;
}

}  // namespace hrc::detail
