// The trial engine (docs/model.md §2, §3, §6, §7; the stepping is §2.6, the order of
// events within an instant §2.7).
//
// Continuous time, advanced from event to event: an agent arriving at its
// target is the only kind of event the motion produces, and its time is exact
// (path length / speed). The fixed observation grid t_k = k dt only matters for
// the bayesian robot, which sees the human's position at step boundaries.

#include "hrc/error.hpp"
#include "hrc/random.hpp"
#include "hrc/simulation.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <ostream>

namespace hrc {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double same_instant = 1e-9;  // docs/model.md §2.6: arrivals this close are one instant [s]

}  // namespace

// The engine behind hrc::Trial. A value type: copying it at a decision point
// copies the whole trial, the robot policy's state included.
class Trial::Engine final : public TrialView {
public:
    Engine(const Layout& layout, const RobotPolicy& robot, const HumanModel& human, std::uint64_t seed,
           Allocator& allocator, const TrialOptions& options, bool external)
        : layout_(layout), robot_(robot.clone()), human_model_(human), rng_(seed), allocator_(&allocator),
          options_(options), external_(external), done_(layout.tasks.size(), 0),
          left_(static_cast<int>(layout.tasks.size())) {
        for (const Task& t : layout.tasks) result_.single_tasks += is_joint(t) ? 0 : 1;
        human_pos_ = layout.human;
        robot_pos_ = layout.robot;
    }

    Engine(const Engine& o) : Engine(o, o.robot_->clone()) {}
    Engine& operator=(const Engine&) = delete;

    bool advance();
    bool pending() const { return pending_; }
    void decide(TaskIndex target, int side);
    const TrialResult& result() const { return result_; }

    // TrialView
    const Layout& layout() const override { return layout_; }
    std::vector<TaskIndex> remaining() const {
        std::vector<TaskIndex> r;
        for (std::size_t i = 0; i < done_.size(); ++i)
            if (!done_[i]) r.push_back(static_cast<TaskIndex>(i));
        return r;
    }
    double time() const override { return now_; }
    bool done(TaskIndex task) const override { return done_[static_cast<std::size_t>(task)] != 0; }
    int tasks_left() const override { return left_; }
    Vec2 human_position() const override { return human_at(now_); }
    bool human_waiting() const override { return human_waiting_; }
    TaskIndex human_target() const override { return human_target_; }
    TaskIndex planned_human_first() const override { return human_plan_.empty() ? -1 : human_plan_.front(); }
    const std::vector<TaskIndex>& robot_sequence() const override { return robot_plan_; }
    bool replan(TaskIndex human_first) override { return plan(human_first, -1, true); }
    void record_inference_step(bool wrong) override {
        ++result_.inference_steps;
        result_.inference_errors += wrong ? 1 : 0;
    }

private:
    // --- motion -----------------------------------------------------------
    Vec2 task_pos(TaskIndex t) const { return layout_.tasks[static_cast<std::size_t>(t)].pos; }
    bool human_moving() const { return human_target_ >= 0 && !human_waiting_; }
    bool robot_moving() const { return robot_target_ >= 0 && !robot_waiting_; }
    /// docs/model.md §3.9: the robot's target as the human sees it: a target the
    /// robot has been moving toward since before now (-1: none). One it took at
    /// this very instant cannot be seen yet.
    TaskIndex robot_visible_target() const { return robot_moving() && robot_t0_ < now_ ? robot_target_ : -1; }
    Vec2 human_at(double t) const {
        if (!human_moving()) return human_pos_;
        return position_at(human_path_, layout_.speed * (t - human_t0_));
    }
    Vec2 robot_at(double t) const {
        if (!robot_moving()) return robot_pos_;
        const Vec2 to = task_pos(robot_target_);
        const double len = (to - robot_from_).norm();
        const double d = std::min(layout_.speed * (t - robot_t0_), len);
        return len > 0 ? Vec2(robot_from_ + (to - robot_from_) * (d / len)) : to;
    }
    double human_arrival() const {
        return human_moving() ? human_t0_ + length(human_path_) / layout_.speed : inf;
    }
    double robot_arrival() const {
        return robot_moving() ? robot_t0_ + (task_pos(robot_target_) - robot_from_).norm() / layout_.speed : inf;
    }
    void set_human_target(TaskIndex t, int side) {
        human_pos_ = human_at(now_);
        human_waiting_ = false;
        human_target_ = t;
        if (t < 0) return;
        human_path_ = make_path(human_pos_, task_pos(t), side, human_model_.motion);
        human_t0_ = now_;
        trace_event("human_target", t);
    }
    void set_robot_target(TaskIndex t) {
        robot_pos_ = robot_at(now_);
        robot_waiting_ = false;
        robot_target_ = t;
        robot_from_ = robot_pos_;
        robot_t0_ = now_;
        if (t >= 0) trace_event("robot_target", t);
    }
    /// The robot heads for the first task of its sequence (docs/model.md §6.1: a
    /// re-plan that keeps the next target leaves its motion unchanged).
    void follow_plan() {
        if (robot_waiting_) return;
        const TaskIndex next = robot_plan_.empty() ? -1 : robot_plan_.front();
        if (next != robot_target_) set_robot_target(next);
    }

    // --- planning ---------------------------------------------------------
    bool plan(TaskIndex human_first, TaskIndex robot_first, bool counted);
    AllocationProblem problem_from_state(TaskIndex human_first, TaskIndex robot_first);

    // --- the human --------------------------------------------------------
    TaskIndex pick_target();
    // The human picks now, or (external decisions) leaves the pick to the caller.
    void human_picks() {
        if (external_ && left_ > 0) {
            human_pos_ = human_at(now_), human_target_ = -1, human_waiting_ = false;
            pending_ = true;
            return;
        }
        const TaskIndex t = left_ > 0 ? pick_target() : -1;
        // docs/model.md §2.4, §3.6: the side of each movement is drawn from the trial's stream, after the target.
        const int side = t >= 0 ? (uniform01(rng_) < 0.5 ? +1 : -1) : 0;
        apply_pick(t, side);
    }
    void apply_pick(TaskIndex t, int side) {
        if (t >= 0 && options_.record_decisions) {
            result_.decisions.push_back(
                {now_, human_at(now_), remaining(), robot_target_, robot_visible_target() >= 0, t});
        }
        set_human_target(t, side);
        if (t >= 0) cause_ = "human_picked", robot_->on_human_picked(*this, t);
    }

    // --- events -----------------------------------------------------------
    void complete(TaskIndex t, std::vector<TaskIndex>& completed) {
        done_[static_cast<std::size_t>(t)] = 1;
        --left_;
        last_completion_ = now_;
        completed.push_back(t);
        std::erase(robot_plan_, t);
        std::erase(human_plan_, t);
    }
    void process_instant(bool human_arrives, bool robot_arrives);
    void resolve_deadlock();

    // --- trace ------------------------------------------------------------
    void trace_line(nlohmann::ordered_json& line) {
        if (options_.trace) *options_.trace << line.dump() << '\n';
    }
    std::string id(TaskIndex t) const { return t >= 0 ? layout_.tasks[static_cast<std::size_t>(t)].id : ""; }
    void trace_event(const char* what, TaskIndex task, const char* by = nullptr) {
        if (!options_.trace) return;
        nlohmann::ordered_json line{{"type", "event"}, {"t", now_}, {"event", what}, {"task", id(task)}};
        if (by) line["by"] = by;
        // Both positions, exact at the event, so that a replay interpolates
        // between exact points only (docs/trace.md).
        const Vec2 h = human_at(now_), r = robot_at(now_);
        line["human"] = {h.x(), h.y()};
        line["robot"] = {r.x(), r.y()};
        trace_line(line);
    }
    void trace_step();

    Engine(const Engine& o, std::unique_ptr<RobotPolicy> robot)
        : layout_(o.layout_), robot_(std::move(robot)), human_model_(o.human_model_), rng_(o.rng_),
          allocator_(o.allocator_), options_(o.options_), external_(o.external_), pending_(o.pending_),
          started_(o.started_), step_(o.step_), observed_(o.observed_), done_(o.done_), left_(o.left_),
          now_(o.now_), last_completion_(o.last_completion_), human_pos_(o.human_pos_),
          human_target_(o.human_target_), human_waiting_(o.human_waiting_), human_path_(o.human_path_),
          human_t0_(o.human_t0_), robot_pos_(o.robot_pos_), robot_target_(o.robot_target_),
          robot_waiting_(o.robot_waiting_), robot_from_(o.robot_from_), robot_t0_(o.robot_t0_),
          robot_plan_(o.robot_plan_), human_plan_(o.human_plan_), problem_(o.problem_),
          weights_(o.weights_), cause_(o.cause_), result_(o.result_) {}

    const Layout& layout_;
    std::unique_ptr<RobotPolicy> robot_;
    const HumanModel& human_model_;
    SplitMix64 rng_;
    Allocator* allocator_;
    TrialOptions options_;
    bool external_ = false;  // the caller makes the human's picks (decide)
    bool pending_ = false;   // a pick is waiting for decide()
    bool started_ = false;
    long step_ = 0;          // index k of the current step (t_k, t_k+1]
    Vec2 observed_ = Vec2::Zero();  // the human's position at the last step boundary

    std::vector<char> done_;
    int left_ = 0;
    double now_ = 0;
    double last_completion_ = 0;

    Vec2 human_pos_;  // where the human was at human_t0_ (or is, when not moving)
    TaskIndex human_target_ = -1;
    bool human_waiting_ = false;
    Path human_path_;
    double human_t0_ = 0;

    Vec2 robot_pos_;
    TaskIndex robot_target_ = -1;
    bool robot_waiting_ = false;
    Vec2 robot_from_;
    double robot_t0_ = 0;

    std::vector<TaskIndex> robot_plan_;  // remaining tasks of the robot's sequence
    std::vector<TaskIndex> human_plan_;  // remaining tasks the plan gives the human
    AllocationProblem problem_;          // reused: re-plans happen thousands of times
    std::vector<double> weights_;
    const char* cause_ = "initial";  // why the next plan() is made: the trace's replan reason

    TrialResult result_;
};

AllocationProblem Trial::Engine::problem_from_state(TaskIndex human_first, TaskIndex robot_first) {
    AllocationProblem& p = problem_;
    p.tasks.clear();
    p.speed = layout_.speed;
    for (std::size_t i = 0; i < layout_.tasks.size(); ++i) {
        if (done_[i]) continue;
        p.tasks.push_back({layout_.tasks[i].pos, is_joint(layout_.tasks[i]), static_cast<TaskIndex>(i)});
    }
    AgentStart& h = p.agent(Agent::human);
    h = AgentStart{human_at(now_), std::nullopt, false};
    if (human_waiting_)
        h.first = human_target_, h.waiting = true;
    else if (human_first >= 0 && !done(human_first))
        h.first = human_first;
    AgentStart& r = p.agent(Agent::robot);
    r = AgentStart{robot_at(now_), std::nullopt, false};
    if (robot_first >= 0)
        r.first = robot_first;
    else if (robot_waiting_)
        r.first = robot_target_, r.waiting = true;
    return p;
}

bool Trial::Engine::plan(TaskIndex human_first, TaskIndex robot_first, bool counted) {
    const AllocationProblem& p = problem_from_state(human_first, robot_first);
    const auto started = std::chrono::steady_clock::now();
    const Plan result = allocator_->solve(p);
    result_.allocator_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (counted) ++result_.replans;
    const bool feasible = result.status != SolveStatus::infeasible;
    if (feasible) {
        robot_plan_.clear();
        human_plan_.clear();
        robot_plan_ = result.of(Agent::robot);
        human_plan_ = result.of(Agent::human);
    }
    if (options_.trace) {
        nlohmann::ordered_json line{{"type", "replan"}, {"t", now_}, {"counted", counted}, {"reason", cause_},
                                    {"human_first", id(human_first)}, {"status", to_string(result.status)}};
        if (feasible) {
            std::vector<std::string> h, r;
            for (TaskIndex t : human_plan_) h.push_back(id(t));
            for (TaskIndex t : robot_plan_) r.push_back(id(t));
            line["human"] = h;
            line["robot"] = r;
            line["makespan"] = result.makespan;
        }
        trace_line(line);
    }
    if (feasible) follow_plan();
    return feasible;
}

TaskIndex Trial::Engine::pick_target() {
    auto optimal_first = [&]() -> TaskIndex {
        const AllocationProblem& p = problem_from_state(-1, -1);
        const Plan plan = allocator_->solve(p);
        if (plan.status == SolveStatus::infeasible || plan.of(Agent::human).empty()) return -1;
        return plan.of(Agent::human).front();
    };
    const Vec2 h = human_at(now_);
    weights_.assign(layout_.tasks.size(), 0.0);
    switch (human_model_.kind) {
        case HumanKind::boltzmann:
        case HumanKind::sees_robot: {
            // docs/model.md §3.2, §3.9: exp(-beta (d + penalty)), relative to the
            // nearest task so that no weight underflows to all-zero. The one-agent
            // task the robot is visibly moving to gets the avoidance penalty,
            // unless it is the only task left.
            TaskIndex avoid = -1;
            if (human_model_.kind == HumanKind::sees_robot && left_ > 1) {
                const TaskIndex seen = robot_visible_target();
                if (seen >= 0 && !is_joint(layout_.tasks[static_cast<std::size_t>(seen)])) avoid = seen;
            }
            const double penalty = human_model_.avoid_penalty;
            auto cost = [&](std::size_t i) {
                const double d = (layout_.tasks[i].pos - h).norm();
                return static_cast<TaskIndex>(i) == avoid ? d + penalty : d;
            };
            double nearest = inf;
            for (std::size_t i = 0; i < layout_.tasks.size(); ++i)
                if (!done_[i]) nearest = std::min(nearest, cost(i));
            for (std::size_t i = 0; i < layout_.tasks.size(); ++i)
                if (!done_[i] && cost(i) < inf)  // an infinite penalty: never chosen (0 * inf is no weight)
                    weights_[i] = std::exp(-human_model_.beta_choice * (cost(i) - nearest));
            return categorical(rng_, weights_);
        }
        case HumanKind::optimal: return optimal_first();
        case HumanKind::epsilon: {
            if (uniform01(rng_) < human_model_.alpha) return optimal_first();
            for (std::size_t i = 0; i < layout_.tasks.size(); ++i) weights_[i] = done_[i] ? 0.0 : 1.0;
            return categorical(rng_, weights_);
        }
        case HumanKind::scripted:
            for (TaskIndex t : human_model_.script)
                if (!done(t)) return t;
            return -1;
    }
    return -1;
}

// docs/model.md §2.7: completions, targets gone, the robot's plan and hooks, the
// human's pick, the deadlock rule, in this order.
void Trial::Engine::process_instant(bool human_arrives, bool robot_arrives) {
    std::vector<TaskIndex> completed;
    const TaskIndex gh = human_arrives ? human_target_ : -1;
    const TaskIndex gr = robot_arrives ? robot_target_ : -1;
    if (human_arrives) {  // it stands on the task now, whatever it does next
        human_pos_ = task_pos(gh);
        human_path_ = straight_path(human_pos_, human_pos_);
        human_t0_ = now_;
    }
    if (robot_arrives) robot_pos_ = task_pos(gr), robot_from_ = robot_pos_, robot_t0_ = now_;
    auto single = [&](TaskIndex t) { return !is_joint(layout_.tasks[static_cast<std::size_t>(t)]); };

    if (gh >= 0 && gh == gr) {
        if (single(gh)) {
            // docs/model.md §7.1: both at the same instant, counted for neither; both
            // were heading for it, so it is contested too (docs/simulation.md).
            ++result_.both_single;
            ++result_.contested;
        }
        trace_event("complete", gh, "both");
        complete(gh, completed);
    } else {
        if (gh >= 0) {
            if (single(gh)) {
                ++result_.human_single;
                if (robot_moving() && robot_target_ == gh) ++result_.contested, ++result_.human_contested;
                trace_event("complete", gh, "human");
                complete(gh, completed);
            } else if (robot_waiting_ && robot_target_ == gh) {
                trace_event("complete", gh, "both");
                complete(gh, completed);
            } else {
                human_waiting_ = true;
                trace_event("wait", gh, "human");
            }
        }
        if (gr >= 0) {
            if (single(gr)) {
                ++result_.robot_single;
                if (human_moving() && human_target_ == gr) ++result_.contested, ++result_.robot_contested;
                trace_event("complete", gr, "robot");
                complete(gr, completed);
            } else if (human_waiting_ && human_target_ == gr) {
                trace_event("complete", gr, "both");
                complete(gr, completed);
            } else {
                robot_waiting_ = true;
                trace_event("wait", gr, "robot");
            }
        }
    }

    // Agents whose target is gone (done by themselves or by the other) stop
    // there; the human picks anew, the robot follows its plan.
    const bool human_target_gone = human_target_ >= 0 && done(human_target_);
    const bool human_idle_before = human_target_ < 0;
    if (human_target_gone) {
        if (!human_arrives && !human_waiting_) trace_event("vanished", human_target_, "human");
        human_pos_ = human_at(now_), human_target_ = -1, human_waiting_ = false;
    }
    if (robot_target_ >= 0 && done(robot_target_)) {
        robot_pos_ = robot_at(now_), robot_target_ = -1, robot_waiting_ = false;
        robot_from_ = robot_pos_, robot_t0_ = now_;
    }
    if (left_ == 0) return;
    follow_plan();

    if (!completed.empty()) cause_ = "tasks_completed", robot_->on_tasks_completed(*this, completed);
    if (gh >= 0) cause_ = "human_arrived", robot_->on_human_arrived(*this, gh);
    // docs/model.md §3.1: the human picks when it completed a task or its target
    // vanished; an idle human (an optimal or scripted one with nothing to do)
    // looks again whenever a task is completed.
    if (human_target_gone || (human_idle_before && !completed.empty())) human_picks();
    resolve_deadlock();  // a no-op while a pick is pending: a picking human does not wait
}

void Trial::Engine::resolve_deadlock() {
    // docs/model.md §6.6: both wait on different joint tasks: the robot leaves its task
    // and re-plans with the human's task first for both agents.
    if (!(human_waiting_ && robot_waiting_ && human_target_ != robot_target_)) return;
    trace_event("deadlock", human_target_);
    robot_waiting_ = false;
    robot_from_ = robot_pos_, robot_t0_ = now_;
    robot_target_ = -1;
    cause_ = "deadlock";
    plan(-1, human_target_, true);
}

void Trial::Engine::trace_step() {
    if (!options_.trace) return;
    const Vec2 h = human_at(now_), r = robot_at(now_);
    nlohmann::ordered_json line{{"type", "step"},
                                {"t", now_},
                                {"human", {h.x(), h.y()}},
                                {"robot", {r.x(), r.y()}},
                                {"human_target", id(human_target_)},
                                {"robot_target", id(robot_target_)},
                                {"human_waiting", human_waiting_},
                                {"robot_waiting", robot_waiting_}};
    const auto belief = robot_->belief();
    if (!belief.empty()) {
        nlohmann::ordered_json b;
        for (std::size_t i = 0; i < belief.size(); ++i)
            if (!done_[i]) b[layout_.tasks[i].id] = belief[i];
        line["belief"] = b;
    }
    trace_line(line);
}

bool Trial::Engine::advance() {
    if (pending_) throw Error("trial: advance() called while a human decision is pending (call decide)");
    if (!started_) {
        started_ = true;
        now_ = 0;
        cause_ = "initial";
        plan(-1, -1, false);  // the initial plan, with nothing known of the human's intent
        cause_ = "start";
        robot_->on_start(*this);
        observed_ = human_at(0);
        human_picks();
        if (pending_) return true;
        resolve_deadlock();
        trace_step();
    }
    while (left_ > 0) {
        const double boundary = static_cast<double>(step_ + 1) * options_.dt;
        // docs/model.md §2.6: events inside (t_k, t_k+1], in time order, simultaneous ones together.
        for (int events = 0; left_ > 0; ++events) {
            const double th = human_arrival(), tr = robot_arrival();
            const double te = std::min(th, tr);
            if (te > boundary || te > options_.time_limit) break;
            if (events > 100000) {  // a guard against an engine bug: report, never hang
                result_.status = TrialStatus::failed;
                result_.completion_time = now_;
                return false;
            }
            now_ = std::max(now_, te);
            process_instant(th <= te + same_instant, tr <= te + same_instant);
            if (pending_) return true;
        }
        if (left_ == 0) break;
        if (boundary > options_.time_limit) {
            result_.status = TrialStatus::failed;
            result_.completion_time = options_.time_limit;
            return false;
        }
        now_ = boundary;
        const Vec2 current = human_at(now_);
        cause_ = "step";
        robot_->on_step(*this, observed_, current);
        observed_ = current;
        trace_step();
        ++step_;
    }
    result_.completion_time = last_completion_;
    if (robot_->reports_error_rate())
        result_.error_rate = result_.inference_steps > 0
                                 ? static_cast<double>(result_.inference_errors) / result_.inference_steps
                                 : 0.0;
    return false;
}

void Trial::Engine::decide(TaskIndex target, int side) {
    if (!pending_) throw Error("trial: decide() called with no human decision pending");
    if (target < 0 || target >= static_cast<TaskIndex>(done_.size()) || done(target))
        throw ParameterError("trial: decide(): task " + std::to_string(target) + " is not a remaining task");
    pending_ = false;
    apply_pick(target, side);
    resolve_deadlock();
    if (step_ == 0 && now_ == 0) trace_step();
}

std::string_view to_string(HumanKind kind) {
    switch (kind) {
        case HumanKind::boltzmann: return "boltzmann";
        case HumanKind::sees_robot: return "sees-robot";
        case HumanKind::optimal: return "optimal";
        case HumanKind::epsilon: return "epsilon";
        case HumanKind::scripted: return "scripted";
    }
    return "unknown";
}

HumanKind parse_human_kind(std::string_view text) {
    for (HumanKind k : {HumanKind::boltzmann, HumanKind::sees_robot, HumanKind::optimal, HumanKind::epsilon,
                        HumanKind::scripted})
        if (to_string(k) == text) return k;
    throw ParameterError("human model \"" + std::string(text) +
                         "\" is not one of boltzmann, sees-robot, optimal, epsilon, scripted");
}

std::string_view to_string(RobotKind kind) {
    switch (kind) {
        case RobotKind::fixed: return "fixed";
        case RobotKind::reactive: return "reactive";
        case RobotKind::oracle: return "oracle";
        case RobotKind::bayesian: return "bayesian";
    }
    return "unknown";
}

RobotKind parse_robot_kind(std::string_view text) {
    for (RobotKind k : all_robot_kinds)
        if (to_string(k) == text) return k;
    throw ParameterError("robot \"" + std::string(text) + "\" is not one of fixed, reactive, oracle, bayesian");
}

std::string_view to_string(TrialStatus status) { return status == TrialStatus::ok ? "ok" : "failed"; }

void validate_trial(const Layout& layout, const HumanModel& human, const TrialOptions& options) {
    if (!(std::isfinite(options.dt) && options.dt > 0))
        throw ParameterError("dt " + std::to_string(options.dt) + " must be a finite number of seconds > 0");
    if (!(options.time_limit > 0))
        throw ParameterError("time limit " + std::to_string(options.time_limit) + " must be > 0 seconds");
    if (!(std::isfinite(human.beta_choice) && human.beta_choice >= 0))
        throw ParameterError("beta_choice " + std::to_string(human.beta_choice) + " must be finite and >= 0");
    if (!(human.avoid_penalty >= 0))  // +infinity allowed: never chosen
        throw ParameterError("avoidance penalty " + std::to_string(human.avoid_penalty) +
                             " must be >= 0 distance units (inf: never chosen)");
    if (!(human.alpha >= 0 && human.alpha <= 1))
        throw ParameterError("alpha " + std::to_string(human.alpha) + " must be in [0, 1]");
    validate(human.motion);
    std::vector<char> seen(layout.tasks.size(), 0);
    for (TaskIndex t : human.script) {
        if (t < 0 || t >= static_cast<TaskIndex>(layout.tasks.size()))
            throw ParameterError("scripted human: task index " + std::to_string(t) + " is not in the layout");
        if (seen[static_cast<std::size_t>(t)]++)
            throw ParameterError("scripted human: task \"" + layout.tasks[static_cast<std::size_t>(t)].id +
                                 "\" appears twice in the order");
    }
    if (human.kind == HumanKind::scripted && human.script.empty())
        throw ParameterError("scripted human: the task order is empty");
}

Trial::Trial(const Layout& layout, const RobotPolicy& robot, const HumanModel& human, std::uint64_t seed,
             Allocator& allocator, const TrialOptions& options, bool external_decisions) {
    validate_trial(layout, human, options);
    engine_ = std::make_unique<Engine>(layout, robot, human, seed, allocator, options, external_decisions);
}
Trial::Trial(const Trial& other) : engine_(std::make_unique<Engine>(*other.engine_)) {}
Trial& Trial::operator=(const Trial& other) {
    if (this != &other) engine_ = std::make_unique<Engine>(*other.engine_);
    return *this;
}
Trial::Trial(Trial&&) noexcept = default;
Trial& Trial::operator=(Trial&&) noexcept = default;
Trial::~Trial() = default;

bool Trial::advance() { return engine_->advance(); }
bool Trial::pending() const { return engine_->pending(); }
void Trial::decide(TaskIndex target, int side) { engine_->decide(target, side); }
Vec2 Trial::human_position() const { return engine_->human_position(); }
std::vector<TaskIndex> Trial::remaining() const { return engine_->remaining(); }
double Trial::time() const { return engine_->time(); }
const TrialResult& Trial::result() const { return engine_->result(); }

TrialResult run_trial(const Layout& layout, const RobotPolicy& robot, const HumanModel& human, std::uint64_t seed,
                      Allocator& allocator, const TrialOptions& options) {
    Trial trial(layout, robot, human, seed, allocator, options);
    while (trial.advance()) {
    }
    return trial.result();
}

}  // namespace hrc
