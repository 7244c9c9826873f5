#pragma once
// The online re-planner and the paper's four robot policies (docs/model.md §6).

#include "hrc/replanner.hpp"

#include "hrc/impl/util.hpp"

#include <chrono>
#include <cmath>
#include <string>

namespace hrc {
namespace detail {

// Plans once; re-plans only when its own sequence is empty while tasks remain
// (the Replanner already dropped tasks the human completed, so it "moves on").
class FixedRobot final : public ReplanPolicy {
public:
    std::unique_ptr<ReplanPolicy> clone() const override { return std::make_unique<detail::FixedRobot>(*this); }
    std::string_view name() const override { return "fixed"; }
    void on_tasks_completed(ReplanContext& c, const std::vector<TaskIndex>&) override {
        if (c.robot_sequence().empty() && c.tasks_left() > 0) c.replan();
    }
};

// Re-plans whenever the human arrives at a task, with the human's state as it is then.
class ReactiveRobot final : public ReplanPolicy {
public:
    std::unique_ptr<ReplanPolicy> clone() const override { return std::make_unique<detail::ReactiveRobot>(*this); }
    std::string_view name() const override { return "reactive"; }
    void on_human_arrived(ReplanContext& c, TaskIndex) override { c.replan(); }
};

// Knows each goal of the human the moment it is chosen.
class OracleRobot final : public ReplanPolicy {
public:
    std::unique_ptr<ReplanPolicy> clone() const override { return std::make_unique<detail::OracleRobot>(*this); }
    std::string_view name() const override { return "oracle"; }
    void on_goal_announced(ReplanContext& c, TaskIndex goal) override { c.replan(goal); }
};

// The bayesian robot's belief over the human's goal (docs/model.md §4, §6.5): a
// completed task leaves it, the human's arrival at a task restarts it, and every
// observation step updates it.
class GoalBelief {
public:
    GoalBelief(const Layout& layout, const InferenceParams& params) : inference_(task_positions(layout), params) {}
    const GoalInference& inference() const { return inference_; }
    void tasks_completed(const std::vector<TaskIndex>& tasks) {
        for (TaskIndex t : tasks) inference_.remove(t);
    }
    void human_arrived() { inference_.restart(); }
    void observe(Vec2 previous, Vec2 current) { inference_.observe(previous, current); }

private:
    GoalInference inference_;
};

// Infers the human's goal from its motion (docs/model.md §4, §6.5) and re-plans when the
// MAP goal is strictly more probable than the plan's first task for the human.
class BayesianRobot final : public ReplanPolicy {
public:
    BayesianRobot(const Layout& layout, const InferenceParams& params) : belief_(layout, params) {}
    std::unique_ptr<ReplanPolicy> clone() const override { return std::make_unique<detail::BayesianRobot>(*this); }
    std::string_view name() const override { return "bayesian"; }
    bool observes() const override { return true; }
    bool estimates_goal() const override { return true; }
    std::span<const double> belief() const override { return belief_.inference().posterior(); }
    TaskIndex goal_estimate() const override { return belief_.inference().map_goal(); }

    void on_tasks_completed(ReplanContext&, const std::vector<TaskIndex>& tasks) override {
        belief_.tasks_completed(tasks);
    }
    void on_human_arrived(ReplanContext& c, TaskIndex) override {
        belief_.human_arrived();
        c.replan();
    }
    void on_observation(ReplanContext& c, Vec2 previous, Vec2 current) override {
        belief_.observe(previous, current);
        if (c.human_activity() != HumanActivity::moving) return;
        const int map = belief_.inference().map_goal();
        if (map < 0) return;
        const auto& p = belief_.inference().posterior();
        const TaskIndex planned = c.planned_human_first();
        const double p_planned = planned >= 0 ? p[static_cast<std::size_t>(planned)] : 0.0;
        if (p[static_cast<std::size_t>(map)] > p_planned) c.replan(map);
    }

private:
    GoalBelief belief_;
};

// Never re-plans; with a belief, keeps the bayesian robot's (make_watching_robot).
class WatchingRobot final : public ReplanPolicy {
public:
    WatchingRobot(const Layout& layout, bool belief, const InferenceParams& params) {
        if (belief) belief_.emplace(layout, params);
    }
    std::unique_ptr<ReplanPolicy> clone() const override { return std::make_unique<detail::WatchingRobot>(*this); }
    std::string_view name() const override { return "watching"; }
    bool observes() const override { return belief_.has_value(); }
    std::span<const double> belief() const override {
        return belief_ ? belief_->inference().posterior() : std::span<const double>{};
    }
    void on_tasks_completed(ReplanContext&, const std::vector<TaskIndex>& tasks) override {
        if (belief_) belief_->tasks_completed(tasks);
    }
    void on_human_arrived(ReplanContext&, TaskIndex) override {
        if (belief_) belief_->human_arrived();
    }
    void on_observation(ReplanContext&, Vec2 previous, Vec2 current) override {
        if (belief_) belief_->observe(previous, current);
    }

private:
    std::optional<GoalBelief> belief_;
};

}  // namespace detail

HRC_INLINE std::unique_ptr<ReplanPolicy> make_robot(RobotKind kind, const Layout& layout, const InferenceParams& inference) {
    switch (kind) {
        case RobotKind::fixed: return std::make_unique<detail::FixedRobot>();
        case RobotKind::reactive: return std::make_unique<detail::ReactiveRobot>();
        case RobotKind::oracle: return std::make_unique<detail::OracleRobot>();
        case RobotKind::bayesian: return std::make_unique<detail::BayesianRobot>(layout, inference);
    }
    throw LogicError("make_robot: unknown robot kind");
}

HRC_INLINE std::unique_ptr<ReplanPolicy> make_watching_robot(const Layout& layout, bool belief,
                                                             const InferenceParams& inference) {
    return std::make_unique<detail::WatchingRobot>(layout, belief, inference);
}

namespace detail {
inline constexpr std::array<EnumName<RobotKind>, 4> robot_kind_names = {{{RobotKind::fixed, "fixed"},
                                                                         {RobotKind::reactive, "reactive"},
                                                                         {RobotKind::oracle, "oracle"},
                                                                         {RobotKind::bayesian, "bayesian"}}};
static_assert(robot_kind_names.size() == all_robot_kinds.size());
}  // namespace detail

HRC_INLINE std::string_view to_string(RobotKind kind) { return detail::enum_name(detail::robot_kind_names, kind); }

HRC_INLINE RobotKind parse_robot_kind(std::string_view text) {
    return detail::parse_enum(detail::robot_kind_names, text, "robot");
}

namespace detail {
inline constexpr std::array<EnumName<ReplanReason>, 8> replan_reason_names = {
    {{ReplanReason::none, "none"},
     {ReplanReason::initial, "initial"},
     {ReplanReason::start, "start"},
     {ReplanReason::tasks_completed, "tasks_completed"},
     {ReplanReason::human_arrived, "human_arrived"},
     {ReplanReason::human_picked, "human_picked"},
     {ReplanReason::step, "step"},
     {ReplanReason::deadlock, "deadlock"}}};
inline constexpr std::array<EnumName<ReplanStatus>, 4> replan_status_names = {{{ReplanStatus::unchanged, "unchanged"},
                                                                               {ReplanStatus::replanned, "replanned"},
                                                                               {ReplanStatus::kept, "kept"},
                                                                               {ReplanStatus::finished, "finished"}}};
inline constexpr std::array<EnumName<HumanActivity>, 3> human_activity_names = {
    {{HumanActivity::moving, "moving"}, {HumanActivity::waiting, "waiting"}, {HumanActivity::idle, "idle"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(ReplanReason reason) {
    return detail::enum_name(detail::replan_reason_names, reason);
}

HRC_INLINE ReplanReason parse_replan_reason(std::string_view text) {
    return detail::parse_enum(detail::replan_reason_names, text, "re-plan reason");
}

HRC_INLINE std::string_view to_string(ReplanStatus status) {
    return detail::enum_name(detail::replan_status_names, status);
}

HRC_INLINE ReplanStatus parse_replan_status(std::string_view text) {
    return detail::parse_enum(detail::replan_status_names, text, "re-plan status");
}

HRC_INLINE std::string_view to_string(HumanActivity activity) {
    return detail::enum_name(detail::human_activity_names, activity);
}

HRC_INLINE HumanActivity parse_human_activity(std::string_view text) {
    return detail::parse_enum(detail::human_activity_names, text, "human_activity");
}

// ---------------------------------------------------------------------------

HRC_INLINE Replanner::Replanner(Layout layout, RobotKind robot, const ReplannerOptions& options)
    : owned_layout_(std::make_shared<const Layout>(std::move(layout))),
      owned_allocator_(make_search_allocator(options.allocator)), layout_(owned_layout_.get()),
      allocator_(owned_allocator_.get()), policy_(make_robot(robot, *layout_, options.inference)), options_(options) {
    init();
}

HRC_INLINE Replanner::Replanner(Layout layout, const ReplanPolicy& policy, const ReplannerOptions& options)
    : owned_layout_(std::make_shared<const Layout>(std::move(layout))),
      owned_allocator_(make_search_allocator(options.allocator)), layout_(owned_layout_.get()),
      allocator_(owned_allocator_.get()), policy_(policy.clone()), options_(options) {
    init();
}

HRC_INLINE Replanner::Replanner(const Layout& layout, const ReplanPolicy& policy, Allocator& allocator,
                                const ReplannerOptions& options)
    : layout_(&layout), allocator_(&allocator), policy_(policy.clone()), options_(options) {
    init();
}

HRC_INLINE void Replanner::init() {
    if (!(options_.arrival_radius >= 0 && std::isfinite(options_.arrival_radius)))
        throw ParameterError("Replanner: arrival_radius " + number(options_.arrival_radius) +
                             " must be a finite distance >= 0");
    if (!(options_.replan_latency >= 0 && std::isfinite(options_.replan_latency)))
        throw ParameterError("Replanner: replan_latency " + number(options_.replan_latency) +
                             " s must be a finite time >= 0");
    const std::size_t n = layout_->tasks.size();
    done_.assign(n, 0);
    left_ = static_cast<int>(n);
}

HRC_INLINE Replanner::Replanner(const Replanner& o)
    : owned_layout_(o.owned_layout_), owned_allocator_(o.owned_allocator_), layout_(o.layout_),
      allocator_(o.allocator_), policy_(o.policy_->clone()), options_(o.options_),
      observer_(o.observer_), started_(o.started_), done_(o.done_), left_(o.left_), input_time_(o.input_time_),
      human_(o.human_), robot_(o.robot_), activity_(o.activity_), robot_waiting_(o.robot_waiting_),
      human_waits_on_(o.human_waits_on_), last_goal_(o.last_goal_), observed_(o.observed_), reason_(o.reason_),
      robot_target_(o.robot_target_), robot_plan_(o.robot_plan_), human_plan_(o.human_plan_), plan_version_(o.plan_version_),
      planned_at_(o.planned_at_), makespan_(o.makespan_), total_(o.total_), plan_status_(o.plan_status_),
      state_(o.state_), problem_(o.problem_), pending_(o.pending_), requested_(o.requested_) {}

HRC_INLINE Replanner& Replanner::operator=(const Replanner& other) {
    if (this != &other) {
        Replanner copy(other);
        *this = std::move(copy);
    }
    return *this;
}

HRC_INLINE TaskIndex Replanner::waited_task() const {
    // A waiting human stands at its joint task: the nearest joint task not done.
    TaskIndex best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < layout_->tasks.size(); ++i) {
        if (done_[i] || !is_joint(layout_->tasks[i])) continue;
        const double d = (layout_->tasks[i].pos - human_).norm();
        if (d < best_d) best_d = d, best = static_cast<TaskIndex>(i);
    }
    return best;
}

HRC_INLINE void Replanner::set_target(TaskIndex target) {
    if (target == robot_target_) return;
    robot_target_ = target;
    if (observer_) observer_->on_robot_target(input_time_, target);
}

// docs/model.md §6.1: the robot heads for the first task of its sequence; a re-plan
// that keeps the next target leaves its motion unchanged. A waiting robot stays.
HRC_INLINE void Replanner::follow_plan() {
    if (robot_waiting_) return;
    set_target(robot_plan_.empty() ? -1 : robot_plan_.front());
}

HRC_INLINE bool Replanner::plan(TaskIndex human_first, TaskIndex robot_first, bool counted, ReplanReason reason) {
    // docs/model.md §6.10: with a latency a re-plan takes effect later, and one
    // asked for while another is being computed waits for it.
    const bool delayed = counted && options_.replan_latency > 0;
    if (delayed && pending_) {
        requested_ = ReplanRequest{human_first, robot_first, reason};
        return false;
    }
    // The state now: the tasks not done, both agents where they are, a waiting
    // agent's task forced as its first.
    LayoutState& s = state_;
    constexpr auto human = static_cast<std::size_t>(index(Agent::human));
    constexpr auto robot = static_cast<std::size_t>(index(Agent::robot));
    s.position[human] = human_, s.position[robot] = robot_;
    s.first = {}, s.waiting = {};
    const TaskIndex waits_on = activity_ == HumanActivity::waiting ? waited_task() : -1;
    if (waits_on >= 0)
        s.first[human] = waits_on, s.waiting[human] = true;
    else if (human_first >= 0 && !done(human_first))
        s.first[human] = human_first;
    if (robot_first >= 0)
        s.first[robot] = robot_first;
    else if (robot_waiting_ && robot_target_ >= 0 && !done(robot_target_))
        s.first[robot] = robot_target_, s.waiting[robot] = true;
    make_problem(*layout_, s, problem_);

    const auto started = std::chrono::steady_clock::now();
    Plan result = allocator_->solve(problem_);
    allocator_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (counted) ++replans_;
    if (delayed) {
        const bool feasible = result.status != SolveStatus::infeasible;
        pending_ = PendingPlan{input_time_ + options_.replan_latency, input_time_, std::move(result), counted, reason,
                               human_first};
        return feasible;
    }
    return adopt(result, input_time_, counted, reason, human_first);
}

// A plan computed from the state at `computed_at` takes effect now: less the
// tasks completed since (docs/model.md §6.10), followed as any plan (§6.1).
HRC_INLINE bool Replanner::adopt(const Plan& result, double computed_at, bool counted, ReplanReason reason,
                                 TaskIndex human_first) {
    last_reason_ = reason;
    const bool feasible = result.status != SolveStatus::infeasible;
    if (feasible) {
        robot_plan_ = result.of(Agent::robot);
        human_plan_ = result.of(Agent::human);
        if (computed_at < input_time_) {
            const auto is_done = [&](TaskIndex t) { return done(t); };
            std::erase_if(robot_plan_, is_done);
            std::erase_if(human_plan_, is_done);
        }
        ++plan_version_;
        planned_at_ = computed_at, makespan_ = result.makespan, total_ = result.total;
        plan_status_ = result.status;
        any_plan_ = true;
    } else {
        any_kept_ = true;
    }
    if (observer_) {
        ReplanRecord record{input_time_, computed_at, counted,  reason, human_first,
                            result.status, {},        {},       result.makespan};
        if (feasible) record.human = human_plan_, record.robot = robot_plan_;
        observer_->on_replan(record);
    }
    if (feasible) follow_plan();
    return feasible;
}

// docs/model.md §6.10: the pending re-plan takes effect at its time; the latest
// request made meanwhile starts then, from the state then.
HRC_INLINE void Replanner::take_pending() {
    if (!pending_ || input_time_ < pending_->ready_at) return;
    const PendingPlan ready = std::move(*pending_);
    pending_.reset();
    adopt(ready.result, ready.computed_at, ready.counted, ready.reason, ready.human_first);
    if (!requested_) return;
    ReplanRequest next = *requested_;
    requested_.reset();
    if (next.robot_first >= 0 && done(next.robot_first)) next.robot_first = -1;  // that deadlock is over
    plan(next.human_first, next.robot_first, true, next.reason);
}

// Any other `done`, checked in full: every task known done must be in it again.
HRC_INLINE void Replanner::mark_done(const std::vector<TaskIndex>& done) {
    int known = 0;
    for (TaskIndex t : done) {
        if (done_[static_cast<std::size_t>(t)] == 1) {
            ++known, done_[static_cast<std::size_t>(t)] = 2;  // seen in this input
        } else if (done_[static_cast<std::size_t>(t)] == 0) {
            completed_.push_back(t), done_[static_cast<std::size_t>(t)] = 3;  // new in this input
        }
        // 2 or 3: listed twice, harmless.
    }
    const int known_before = static_cast<int>(layout_->tasks.size()) - left_;
    for (char& d : done_) d = d != 0 ? 1 : 0;
    if (known < known_before) {
        for (TaskIndex t : completed_) done_[static_cast<std::size_t>(t)] = 0;
        completed_.clear();
        throw ParameterError("Replanner: a task reported done earlier is missing from `done` (tasks stay done)");
    }
}

HRC_INLINE ReplanStatus Replanner::update(const ReplanInput& in, ReplanOutput& out) {
    const Layout& layout = *layout_;
    const auto n = static_cast<TaskIndex>(layout.tasks.size());
    if (!std::isfinite(in.time) || (started_ && in.time < input_time_))
        throw ParameterError("Replanner: time " + number(in.time) + " s is not finite or before the previous update's " +
                             number(input_time_) + " s");
    if (!(in.human.allFinite() && in.robot.allFinite()))
        throw ParameterError("Replanner: a position is not finite");

    // The tasks done since the last update, in the order given.
    completed_.clear();
    // The usual input (the trial engine's) repeats the last `done` and appends
    // to it: then only the appended entries can be new.
    const std::vector<TaskIndex>& last_done = state_.done;
    const std::size_t known_length = last_done.size();
    const bool appended =
        in.done.size() >= known_length && std::equal(last_done.begin(), last_done.end(), in.done.begin());
    for (std::size_t i = appended ? known_length : 0; i < in.done.size(); ++i)
        if (in.done[i] < 0 || in.done[i] >= n)
            throw ParameterError("Replanner: done task index " + std::to_string(in.done[i]) + " is not in the layout");
    if (appended) {
        for (std::size_t i = known_length; i < in.done.size(); ++i) {
            const TaskIndex t = in.done[i];
            if (!done_[static_cast<std::size_t>(t)]) completed_.push_back(t), done_[static_cast<std::size_t>(t)] = 1;
        }
    } else {
        mark_done(in.done);
    }
    if (in.done.size() != known_length || !appended) state_.done = in.done;

    const HumanActivity activity_before = activity_;
    const TaskIndex waits_on_before = human_waits_on_;
    input_time_ = in.time;
    human_ = in.human;
    robot_ = in.robot;
    activity_ = in.human_activity;
    robot_waiting_ = in.robot_waiting && robot_target_ >= 0;
    replans_ = 0;
    any_plan_ = any_kept_ = false;
    allocator_seconds_ = 0;
    left_ -= static_cast<int>(completed_.size());
    for (TaskIndex t : completed_) {
        std::erase(robot_plan_, t);
        std::erase(human_plan_, t);
    }
    if (!completed_.empty()) ++plan_version_;
    if (left_ == 0) pending_.reset(), requested_.reset();  // nothing left to plan

    if (!started_) {
        started_ = true;
        observed_ = in.human;  // the first observation: nothing to compare it with yet
        if (left_ > 0) {
            plan(-1, -1, false, ReplanReason::initial);  // nothing known of the human's intent yet
            reason_ = ReplanReason::start;
            policy_->on_start(*this);
        }
    } else if (left_ > 0) {
        take_pending();
        follow_plan();
        // docs/model.md §6: completions first, then the human's arrival, then its
        // announced goal, then the observation (the trial engine's order, §2.7).
        if (!completed_.empty()) reason_ = ReplanReason::tasks_completed, policy_->on_tasks_completed(*this, completed_);
        TaskIndex arrived = -1;
        if (activity_ == HumanActivity::waiting && activity_before != HumanActivity::waiting) {
            arrived = waited_task();
        } else {
            for (TaskIndex t : completed_) {
                const bool was_waiting_here = activity_before == HumanActivity::waiting && waits_on_before == t;
                if (!was_waiting_here &&
                    (layout.tasks[static_cast<std::size_t>(t)].pos - human_).norm() <= options_.arrival_radius)
                    arrived = t;
            }
        }
        if (arrived >= 0) reason_ = ReplanReason::human_arrived, policy_->on_human_arrived(*this, arrived);
    }
    if (left_ > 0 && in.human_goal != last_goal_) {
        if (in.human_goal && (*in.human_goal < 0 || *in.human_goal >= n))
            throw ParameterError("Replanner: human goal " + std::to_string(*in.human_goal) + " is not in the layout");
        if (in.human_goal && !done(*in.human_goal))
            reason_ = ReplanReason::human_picked, policy_->on_goal_announced(*this, *in.human_goal);
    }
    last_goal_ = in.human_goal;
    if (in.observation) {
        if (policy_->observes() && left_ > 0) reason_ = ReplanReason::step, policy_->on_observation(*this, observed_, human_);
        observed_ = human_;
    }
    human_waits_on_ = activity_ == HumanActivity::waiting ? waited_task() : -1;

    // docs/model.md §6.6: both wait on different joint tasks: the robot leaves its
    // task and re-plans with the human's task first for both agents.
    if (left_ > 0 && human_waits_on_ >= 0 && robot_waiting_ && robot_target_ != human_waits_on_) {
        if (observer_) observer_->on_deadlock(input_time_, human_waits_on_);
        robot_waiting_ = false;
        set_target(-1);
        if (options_.replan_latency > 0) {
            // §6.10: the rule acts at once, the re-plan later: the robot heads for
            // the human's task first, then follows the rest of its plan.
            std::erase(robot_plan_, human_waits_on_);
            robot_plan_.insert(robot_plan_.begin(), human_waits_on_);
            ++plan_version_;
            follow_plan();
        }
        plan(-1, human_waits_on_, true, ReplanReason::deadlock);
    }

    fill(out);
    if (left_ == 0) out.status = ReplanStatus::finished;
    else if (any_plan_) out.status = ReplanStatus::replanned;
    else if (any_kept_) out.status = ReplanStatus::kept;
    else out.status = ReplanStatus::unchanged;
    return out.status;
}

HRC_INLINE void Replanner::fill(ReplanOutput& out) const {
    out.reason = any_plan_ || any_kept_ ? last_reason_ : ReplanReason::none;
    out.replans = replans_;
    out.robot_target = robot_target_;
    if (out.plan_version != plan_version_) {
        out.robot_sequence = robot_plan_;
        out.human_sequence = human_plan_;
        out.plan_version = plan_version_;
    }
    out.planned_at = planned_at_;
    out.makespan = makespan_;
    out.total = total_;
    out.plan_status = plan_status_;
    const auto b = policy_->belief();
    out.belief.assign(b.begin(), b.end());
    out.map_goal = policy_->goal_estimate();
    out.allocator_seconds = allocator_seconds_;
    out.replan_ready_at = pending_ ? pending_->ready_at : std::numeric_limits<double>::infinity();
}

}  // namespace hrc
