// The MILP allocator: the paper's formulation (docs/model.md §5), solved with GLPK
// through glpk_mip.hpp. docs/allocation.md writes the model out in full.
//
// Nodes are the tasks plus one start node per agent. Binary x^v_ij says agent
// v goes from node i straight to task j; continuous C_j is task j's
// completion time and T the makespan. Visits: a single task has exactly one
// incoming arc over both agents, a joint task one per agent. Continuity: an
// agent leaves a node at most once and only a node it visited. Precedence:
// x^v_ij = 1 forces C_j >= C_i + d_ij (big-M rows); as every d_ij > 0 they
// also rule out subtours, and because both agents share a joint task's C_j
// and times grow along each route, two joint tasks cannot be in different
// orders for the two agents. A joint task's C_j is at least both agents'
// arrivals, so it completes at the later one (the earlier waits). The forced
// first task is the only start arc of its agent, fixed to 1.
//
// The objective is lexicographic: one solve minimises T; a second, with
// T <= T* + eps, minimises the sum of the C_j. Both models are tightened by a
// valid incumbent plan: time windows [earliest arrival, makespan bound] on
// every C_j, a big-M per arc from those windows, arcs that cannot fit left
// out, and rows T >= each agent's route length. Every plan GLPK returns is
// re-simulated with schedule_plan, which also gives the reported times. Of the
// plans tied with the proven optimum the canonical one is returned (the tie
// rule of docs/model.md §5), found by the exact search.

#include "hrc/milp_allocator.hpp"

#include "glpk_mip.hpp"
#include "hrc/detail/plans.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace hrc {
namespace {

using Clock = std::chrono::steady_clock;
using detail::Firsts;
using detail::Sequences;
using glpk::inf;

// Slack on the makespan bound of the first solve, so that the incumbent stays
// strictly inside the model despite rounding [s].
constexpr double bound_slack = 1e-6;
// The second solve's T <= T* + lex_slack: the lexicographic tie of docs/model.md §5.4.
constexpr double lex_slack = makespan_tie;
// A binary column above this is 1: GLPK's integral values lie within its
// integrality tolerance (1e-5) of 0 or 1.
constexpr double arc_taken = 0.5;

// The problem's geometry as the model needs it. Travel times [s]. The model
// numbers tasks as the problem does: task j here is ProblemIndex{j}.
struct Instance {
    int n = 0;
    std::vector<char> joint;
    std::vector<double> d;                  // task i to task j, [i * n + j]
    std::array<std::vector<double>, 2> ds;  // agent start to task j (0 to the task it waits on)
    std::array<int, 2> first = {-1, -1};    // forced first task, -1 = none
    std::array<std::vector<char>, 2> may_visit;  // a single forced on the other agent is not
    std::array<std::vector<double>, 2> arrive;   // lower bound of the agent's arrival at task j
    std::vector<double> earliest;                // lower bound of C_j

    double dist(int i, int j) const { return d[static_cast<std::size_t>(i * n + j)]; }
    // Lower bound of C_i when agent v visits task i.
    double done(int v, int i) const { return joint[i] ? earliest[i] : arrive[v][i]; }
};

Instance make_instance(const AllocationProblem& problem, const Firsts& first) {
    Instance in;
    in.n = static_cast<int>(problem.tasks.size());
    const int n = in.n;
    const auto un = static_cast<std::size_t>(n);
    in.joint.resize(un);
    for (int j = 0; j < n; ++j) in.joint[j] = problem.tasks[j].joint ? 1 : 0;
    in.d.resize(un * un);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            in.d[static_cast<std::size_t>(i * n + j)] =
                (problem.tasks[i].pos - problem.tasks[j].pos).norm() / problem.speed;
    for (int v = 0; v < 2; ++v) {
        const AgentStart& s = problem.agents[v];
        in.first[v] = first[v] ? first[v]->value : -1;
        in.ds[v].resize(un);
        for (int j = 0; j < n; ++j) in.ds[v][j] = (problem.tasks[j].pos - s.pos).norm() / problem.speed;
        if (s.waiting) in.ds[v][first[v]->slot()] = 0.0;
    }
    for (double x : in.d)
        if (!std::isfinite(x)) throw ProblemError("milp allocator: a travel time between tasks is not finite");
    for (int v = 0; v < 2; ++v)
        for (double x : in.ds[v])
            if (!std::isfinite(x)) throw ProblemError("milp allocator: a travel time from an agent is not finite");
    for (int v = 0; v < 2; ++v) {
        in.may_visit[v].assign(un, 1);
        const int f = in.first[1 - v];
        if (f >= 0 && !in.joint[f]) in.may_visit[v][f] = 0;
    }
    // Arrival bounds: straight from the start, or via the forced first task; a
    // forced joint task completes no earlier than both agents can get there.
    for (int v = 0; v < 2; ++v) {
        in.arrive[v].resize(un);
        const int f = in.first[v];
        for (int j = 0; j < n; ++j) in.arrive[v][j] = f < 0 || j == f ? in.ds[v][j] : in.ds[v][f] + in.dist(f, j);
    }
    for (int v = 0; v < 2; ++v) {
        const int f = in.first[v];
        if (f < 0 || !in.joint[f]) continue;
        const double done = std::max(in.arrive[0][f], in.arrive[1][f]);
        for (int j = 0; j < n; ++j)
            if (j != f) in.arrive[v][j] = done + in.dist(f, j);
    }
    in.earliest.resize(un);
    for (int j = 0; j < n; ++j) {
        if (in.joint[j]) {
            in.earliest[j] = std::max(in.arrive[0][j], in.arrive[1][j]);
        } else {
            double e = inf;
            for (int v = 0; v < 2; ++v)
                if (in.may_visit[v][j]) e = std::min(e, in.arrive[v][j]);
            in.earliest[j] = e;
        }
    }
    return in;
}

enum class Objective { makespan, total };

// The model of docs/model.md §5.7 (docs/allocation.md) with every completion time bounded by `bound` [s].
struct Model {
    glpk::LinearModel lp;
    // Column of x^v_ij, or -1 where the arc is left out; i = -1 is the start.
    std::vector<int> arc;
    int n = 0;
    int c0 = 0;  // column of C_0; C_j is c0 + j
    int t = 0;   // column of T
    int& arc_col(int v, int i, int j) { return arc[arc_index(v, i, j)]; }
    int arc_col(int v, int i, int j) const { return arc[arc_index(v, i, j)]; }
    std::size_t arc_index(int v, int i, int j) const {
        return (static_cast<std::size_t>(v) * static_cast<std::size_t>(n + 1) + static_cast<std::size_t>(i + 1)) *
                   static_cast<std::size_t>(n) +
               static_cast<std::size_t>(j);
    }
};

Model build_model(const Instance& in, double bound, Objective objective, double total_bound) {
    Model m;
    const int n = in.n;
    m.n = n;
    m.arc.assign(static_cast<std::size_t>(2 * (n + 1) * n), -1);
    auto& lp = m.lp;
    const bool any_joint = std::find(in.joint.begin(), in.joint.end(), 1) != in.joint.end();
    // Rows over arcs: an arc that touches a single task can be used by one
    // agent only, so one row serves both agents; joint-to-joint arcs get one
    // row per agent. `first_agent..last_agent` is the group a row sums over.
    struct Group {
        int first_agent, last_agent;
    };
    auto groups = [](bool per_agent) {
        return per_agent ? std::vector<Group>{{0, 0}, {1, 1}} : std::vector<Group>{{0, 1}};
    };

    // Arcs, per agent: start arcs, then task arcs by tail (this order suits
    // GLPK's last-fractional-variable branching best). A forced first task is
    // its agent's only start arc, fixed to 1, and no other arc enters it; an
    // arc that cannot end by the bound is left out.
    for (int v = 0; v < 2; ++v) {
        const int f = in.first[v];
        for (int j = 0; j < n; ++j) {
            if (!in.may_visit[v][j]) continue;
            if (f >= 0 ? j == f : in.ds[v][j] <= bound) m.arc_col(v, -1, j) = lp.add_col(f >= 0 ? 1 : 0, 1, 0, true);
        }
        for (int i = 0; i < n; ++i) {
            if (!in.may_visit[v][i]) continue;
            for (int j = 0; j < n; ++j) {
                if (j == i || j == f || !in.may_visit[v][j]) continue;
                if (in.done(v, i) + in.dist(i, j) > bound) continue;
                m.arc_col(v, i, j) = lp.add_col(0, 1, 0, true);
            }
        }
    }
    // Completion times in their windows, and the makespan.
    m.c0 = lp.n_cols();
    for (int j = 0; j < n; ++j)
        lp.add_col(in.earliest[j], std::max(bound, in.earliest[j]), objective == Objective::total ? 1 : 0, false);
    const double t_low = n > 0 ? *std::max_element(in.earliest.begin(), in.earliest.end()) : 0.0;
    m.t = lp.add_col(t_low, std::max(bound, t_low), objective == Objective::makespan ? 1 : 0, false);

    // Visits: a single task once over both agents, a joint task once per agent.
    for (int j = 0; j < n; ++j)
        for (const Group g : groups(in.joint[j])) {
            for (int v = g.first_agent; v <= g.last_agent; ++v)
                for (int i = -1; i < n; ++i)
                    if (const int c = m.arc_col(v, i, j); c >= 0) lp.add_entry(c, 1);
            lp.end_row(1, 1);
        }
    // Continuity: out(v, i) <= in(v, i); the start is left at most once, and
    // exactly once when there is a joint task (both agents have work).
    for (int v = 0; v < 2; ++v) {
        bool any = false;
        for (int j = 0; j < n; ++j)
            if (const int c = m.arc_col(v, -1, j); c >= 0) lp.add_entry(c, 1), any = true;
        if (any)
            lp.end_row(any_joint ? 1 : -inf, 1);
        else
            lp.discard_row();
        for (int i = 0; i < n; ++i) {
            bool out = false;
            for (int j = 0; j < n; ++j)
                if (const int c = m.arc_col(v, i, j); c >= 0) lp.add_entry(c, 1), out = true;
            if (!out) {
                lp.discard_row();
                continue;
            }
            for (int k = -1; k < n; ++k)
                if (const int c = m.arc_col(v, k, i); c >= 0) lp.add_entry(c, -1);
            lp.end_row(-inf, 0);
        }
    }
    // No 2-cycles: x_ij + x_ji <= 1 (implied by the times, but not in the LP relaxation).
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
            for (const Group g : groups(in.joint[i] && in.joint[j])) {
                bool any = false;
                for (int v = g.first_agent; v <= g.last_agent; ++v) {
                    const int a = m.arc_col(v, i, j), b = m.arc_col(v, j, i);
                    if (a < 0 || b < 0) continue;
                    lp.add_entry(a, 1);
                    lp.add_entry(b, 1);
                    any = true;
                }
                if (any)
                    lp.end_row(-inf, 1);
                else
                    lp.discard_row();
            }
    // Precedence: C_j - C_i - M sum_v x^v_ij >= d_ij - M, with the big-M
    // M = d_ij + bound - earliest_j, the least that leaves the row void at x = 0.
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            if (i == j) continue;
            const double big_m = in.dist(i, j) + bound - in.earliest[j];
            for (const Group g : groups(in.joint[i] && in.joint[j])) {
                bool any = false;
                for (int v = g.first_agent; v <= g.last_agent; ++v)
                    if (const int c = m.arc_col(v, i, j); c >= 0) lp.add_entry(c, -big_m), any = true;
                if (!any) {
                    lp.discard_row();
                    continue;
                }
                lp.add_entry(m.c0 + j, 1);
                lp.add_entry(m.c0 + i, -1);
                lp.end_row(in.dist(i, j) - big_m, inf);
            }
        }
    // Arrival: C_j >= sum over the arcs into j of (earliest completion of the
    // tail + travel) x, which also times the start arcs (C_j >= ds_vj x^v_sj).
    for (int j = 0; j < n; ++j)
        for (const Group g : groups(in.joint[j])) {
            for (int v = g.first_agent; v <= g.last_agent; ++v)
                for (int i = -1; i < n; ++i)
                    if (const int c = m.arc_col(v, i, j); c >= 0)
                        lp.add_entry(c, -(i < 0 ? in.ds[v][j] : in.done(v, i) + in.dist(i, j)));
            lp.add_entry(m.c0 + j, 1);
            lp.end_row(0, inf);
        }
    // The makespan: T >= C_j, and T >= each agent's route length.
    for (int j = 0; j < n; ++j) {
        lp.add_entry(m.t, 1);
        lp.add_entry(m.c0 + j, -1);
        lp.end_row(0, inf);
    }
    for (int v = 0; v < 2; ++v) {
        lp.add_entry(m.t, 1);
        for (int i = -1; i < n; ++i)
            for (int j = 0; j < n; ++j)
                if (const int c = m.arc_col(v, i, j); c >= 0) lp.add_entry(c, -(i < 0 ? in.ds[v][j] : in.dist(i, j)));
        lp.end_row(0, inf);
    }
    // The second solve: no plan worse than the best known total.
    if (std::isfinite(total_bound)) {
        for (int j = 0; j < n; ++j) lp.add_entry(m.c0 + j, 1);
        lp.end_row(-inf, total_bound);
    }
    return m;
}

// The agents' sequences in a GLPK solution: follow each agent's arcs from its start.
Sequences read_sequences(const Model& m, const std::vector<double>& x) {
    Sequences seq;
    for (int v = 0; v < 2; ++v) {
        int at = -1;
        for (int step = 0; step < m.n; ++step) {
            int next = -1;
            for (int j = 0; j < m.n && next < 0; ++j)
                if (const int c = m.arc_col(v, at, j); c >= 0 && x[static_cast<std::size_t>(c)] > arc_taken) next = j;
            if (next < 0) break;
            seq[v].push_back(ProblemIndex{next});
            at = next;
        }
    }
    return seq;
}

// A valid plan as a point of the model (arcs, completion times, T), for the
// warm start; empty when one of its arcs was left out of the model.
std::vector<double> model_point(const Model& m, const AllocationProblem& problem, const Plan& plan) {
    const std::optional<Sequences> seq = detail::problem_sequences(problem, plan.sequence[0], plan.sequence[1]);
    if (!seq) throw LogicError("milp allocator: internal error, a plan with tasks that are not the problem's");
    std::vector<double> x(static_cast<std::size_t>(m.lp.n_cols()), 0.0);
    for (int v = 0; v < 2; ++v) {
        int at = -1;
        for (ProblemIndex t : (*seq)[static_cast<std::size_t>(v)]) {
            const int c = m.arc_col(v, at, t.value);
            if (c < 0) return {};
            x[static_cast<std::size_t>(c)] = 1.0;
            at = t.value;
        }
    }
    for (int j = 0; j < m.n; ++j)
        x[static_cast<std::size_t>(m.c0 + j)] = plan.completion[static_cast<std::size_t>(j)].time;
    x[static_cast<std::size_t>(m.t)] = plan.makespan;
    return x;
}

// Earliest-completion greedy (docs/model.md §5.3 timing): forced tasks first, then
// repeatedly the (task, agent) that completes soonest. Always valid: joint
// tasks are appended to both sequences at once.
Sequences greedy_sequences(const AllocationProblem& problem, const Firsts& first) {
    const int n = problem.size();
    Sequences seq;
    detail::Timeline line(problem, first);
    std::vector<char> done(static_cast<std::size_t>(n), 0);
    auto append = [&](int v, ProblemIndex t) {
        line.arrive(v, t);
        seq[static_cast<std::size_t>(v)].push_back(t);
        done[t.slot()] = 1;
    };
    auto append_joint = [&](ProblemIndex t) {
        append(0, t);
        append(1, t);
        line.meet();
    };
    std::optional<ProblemIndex> forced_joint;
    for (int v = 0; v < 2; ++v) {
        const std::optional<ProblemIndex>& f = first[static_cast<std::size_t>(v)];
        if (!f) continue;
        if (problem.task(*f).joint)
            forced_joint = f;
        else if (!done[f->slot()])
            append(v, *f);
    }
    if (forced_joint) append_joint(*forced_joint);
    for (;;) {
        std::optional<ProblemIndex> best_task;
        int best_agent = -1;
        double best_time = inf;
        for (int i = 0; i < n; ++i) {
            const ProblemIndex t{i};
            if (done[t.slot()]) continue;
            if (problem.task(t).joint) {
                const double c = std::max(line.time(0) + line.travel(0, t), line.time(1) + line.travel(1, t));
                if (c < best_time) best_time = c, best_task = t, best_agent = -1;
            } else {
                for (int v = 0; v < 2; ++v) {
                    const double c = line.time(v) + line.travel(v, t);
                    if (c < best_time) best_time = c, best_task = t, best_agent = v;
                }
            }
        }
        if (!best_task) break;
        if (best_agent < 0)
            append_joint(*best_task);
        else
            append(best_agent, *best_task);
    }
    return seq;
}

class MilpAllocator final : public Allocator {
public:
    MilpAllocator(AllocatorOptions options, MilpOptions milp) : options_(options), milp_(milp) {
        if (milp_.incumbent == MilpIncumbent::search)
            search_ = make_search_allocator({.time_limit = options_.time_limit * milp_.incumbent_share});
    }
    std::string_view name() const override { return "milp"; }
    Plan solve(const AllocationProblem& problem) override;

private:
    template <class Finish>
    Plan canonical(const AllocationProblem& problem, Plan best, const Plan* incumbent, double seconds, Finish& finish);

    AllocatorOptions options_;
    MilpOptions milp_;
    std::unique_ptr<Allocator> search_;
};

Plan MilpAllocator::solve(const AllocationProblem& problem) {
    const auto started = Clock::now();
    validate_problem(problem);
    const auto deadline =
        started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.time_limit));
    auto remaining = [&] { return std::chrono::duration<double>(deadline - Clock::now()).count(); };
    auto finish = [&](Plan plan, SolveStatus status) {
        plan.status = status;
        plan.solve_seconds = std::chrono::duration<double>(Clock::now() - started).count();
        return plan;
    };
    const Firsts first = detail::forced_firsts(problem);

    // Forced first tasks that no plan satisfies: the model would be infeasible
    // too; this saves building it.
    if (detail::firsts_conflict(problem, first)) return finish(Plan{}, SolveStatus::infeasible);
    if (problem.tasks.empty()) return finish(Plan{}, SolveStatus::optimal);

    // The incumbent: bounds the model and is the answer of last resort.
    std::optional<Plan> incumbent;
    bool incumbent_canonical = false;  // the search's proven optimum: the canonical plan of its cost
    if (search_) {
        Plan p = search_->solve(problem);
        incumbent_canonical = p.status == SolveStatus::optimal;
        if (p.status != SolveStatus::infeasible) incumbent = std::move(p);
    }
    if (!incumbent) incumbent = detail::valid_plan(problem, first, greedy_sequences(problem, first), "milp allocator");
    Plan best = *incumbent;
    auto consider = [&](const glpk::MipResult& r, const Model& m) -> bool {
        if (r.outcome != glpk::MipOutcome::optimal && r.outcome != glpk::MipOutcome::feasible) return false;
        auto plan = detail::make_plan(problem, first, read_sequences(m, r.x));
        if (!plan) return false;  // a GLPK answer that is not a plan: keep the incumbent
        if (lex_better(plan->makespan, plan->total, best.makespan, best.total)) best = std::move(*plan);
        return true;
    };

    const Instance in = make_instance(problem, first);
    glpk::MipSettings settings;
    settings.branch_last_fractional = true;

    // First solve: the makespan.
    if (remaining() <= 0) return finish(best, SolveStatus::time_limit);
    const Model makespan_model = build_model(in, best.makespan + bound_slack, Objective::makespan, inf);
    settings.time_limit = remaining();
    settings.start = model_point(makespan_model, problem, best);
    const glpk::MipResult r1 = glpk::solve_mip(makespan_model.lp, settings);
    const bool valid1 = consider(r1, makespan_model);
    if (r1.outcome != glpk::MipOutcome::optimal || !valid1) return finish(best, SolveStatus::time_limit);

    // Second solve: the sum of completion times among plans of that makespan
    // (docs/model.md §5.4 tie); the best plan so far is its warm start and bounds it.
    if (remaining() <= 0) return finish(best, SolveStatus::time_limit);
    const Model total_model = build_model(in, best.makespan + lex_slack, Objective::total, best.total + lex_slack);
    settings.time_limit = remaining();
    settings.start = model_point(total_model, problem, best);
    const glpk::MipResult r2 = glpk::solve_mip(total_model.lp, settings);
    const bool valid2 = consider(r2, total_model);
    if (r2.outcome != glpk::MipOutcome::optimal || !valid2) return finish(best, SolveStatus::time_limit);
    return canonical(problem, std::move(best), incumbent_canonical ? &*incumbent : nullptr, remaining(), finish);
}

// The tie rule (docs/model.md §5): of the plans tied with the proven optimum,
// the canonical one. The exact search finds it; it replaces GLPK's plan only
// when the two tie, so the objective values stay the MILP's own (a
// disagreement, which the tests would catch, keeps GLPK's plan). Without the
// time to finish, the plan is not known to be canonical: status time_limit.
template <class Finish>
Plan MilpAllocator::canonical(const AllocationProblem& problem, Plan best, const Plan* incumbent, double seconds,
                              Finish& finish) {
    auto tied = [&](const Plan& p) {
        return !lex_better(p.makespan, p.total, best.makespan, best.total) &&
               !lex_better(best.makespan, best.total, p.makespan, p.total);
    };
    if (incumbent && tied(*incumbent)) return finish(*incumbent, SolveStatus::optimal);
    if (seconds <= 0) return finish(best, SolveStatus::time_limit);
    const Plan p = make_search_allocator({.time_limit = seconds})->solve(problem);
    if (p.status != SolveStatus::optimal) return finish(best, SolveStatus::time_limit);
    if (tied(p)) best = p;
    return finish(best, SolveStatus::optimal);
}

}  // namespace

std::unique_ptr<Allocator> make_milp_allocator(AllocatorOptions options, MilpOptions milp) {
    if (!(options.time_limit > 0)) throw ParameterError("milp allocator: time_limit must be > 0 seconds");
    if (!(milp.incumbent_share > 0 && milp.incumbent_share <= 1))
        throw ParameterError("milp allocator: incumbent_share must be in (0, 1]");
    return std::make_unique<MilpAllocator>(options, milp);
}

namespace detail {
void provoke_glpk_error() { glpk::provoke_error(); }
}  // namespace detail

}  // namespace hrc
