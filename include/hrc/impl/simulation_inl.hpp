#pragma once
// The trial engine (docs/model.md §2, §3, §6, §7; the stepping is §2.6, the order of
// events within an instant §2.7).
//
// Continuous time, advanced from event to event: an agent arriving at its
// target is the only kind of event the motion produces, and its time is exact
// (path length / speed). The fixed observation grid t_k = k dt only matters for
// robots that observe the human (the bayesian one), which see its position at
// step boundaries. The robot is a Replanner driven exactly as a robot's own code
// would drive it: the engine tells it what happened and moves the robot where
// it says.

#include "hrc/error.hpp"
#include "hrc/impl/util.hpp"
#include "hrc/text.hpp"
#include "hrc/detail/clone_ptr.hpp"
#include "hrc/random.hpp"
#include "hrc/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace hrc {
namespace detail {

inline constexpr double engine_inf = std::numeric_limits<double>::infinity();
inline constexpr double same_instant = 1e-9;  // docs/model.md §2.6: arrivals this close are one instant [s]
inline constexpr int max_events_per_step = 100000;  // a guard against an engine bug: report, never hang

// What the trial's options say of its robot's re-planner (the rest is the policy's).
// A human given by its motion completes a task from anywhere in its reach disc
// (docs/model.md §3.10), so that is where the re-planner looks for its arrival.
inline ReplannerOptions replanner_options(const TrialOptions& trial, const HumanModel* sampled) {
    ReplannerOptions options;
    options.replan_latency = trial.replan_latency;
    if (sampled) options.arrival_radius = sampled->reach_radius * (1 + 1e-9) + 1e-12;
    return options;
}

// docs/model.md §3.10-§3.11: the state of a human given by its motion (a
// trajectory or the steering human), and what the measures need of the trial
// to judge it in hindsight when it ends.
struct SampledHuman {
    explicit SampledHuman(GivenMotion given) : motion(std::move(given)) {}
    GivenMotion motion;
    bool open = false;    // a live trajectory: more samples will come
    bool steers = false;  // the steering human: the engine makes its samples
    SteeringParams steering;
    TaskIndex pick = -1;                            // the steering human's current pick
    double change_probability = 0;                  // per step: 1 - exp(-change_rate dt)
    std::vector<double> rot_cos, rot_sin, weights;  // the steering headings, relative to the target
    std::size_t next_crossing = 0;                  // the first crossing not processed (nor passed over)

    // A moment to judge later: the crossings still ahead then, and how many tasks were done.
    struct Moment {
        std::size_t next_crossing = 0;
        int completed = 0;
    };
    struct Step {  // an observation while the human did not wait
        Moment at;
        TaskIndex map_goal = -1;
        std::vector<double> belief;  // empty: the policy keeps none
    };
    struct RobotSingle {  // a single task the robot completed while the human did not wait
        Moment at;
        TaskIndex task = -1;
    };
    std::vector<Step> steps;
    std::vector<RobotSingle> robot_singles;
    std::vector<int> completion_index;  // per task: its place in the order of completions (-1: not done)
    int completed = 0;
    /// A trajectory's choices, judged when the trial ends (docs/model.md §3.10):
    /// the state at the start and at each task it reached; the choice is the next task it reaches.
    std::vector<std::pair<Moment, HumanDecision>> reach_decisions;
};

}  // namespace detail

// The engine behind hrc::Trial. A value type: copying it at a decision point
// copies the whole trial, the robot's and the human's state included.
class Trial::Engine final : private HumanContext, private ReplanObserver {
public:
    /// `sampled`: a human given by its motion (steering or trajectory; `human`
    /// is then the steering human's picker, or null); null: one moving on paths.
    Engine(const Layout& layout, const ReplanPolicy& robot, std::unique_ptr<HumanPolicy> human,
           const MotionParams& motion, std::uint64_t seed, Allocator* allocator, const TrialOptions& options,
           bool external, const HumanModel* sampled = nullptr)
        : layout_(&layout),
          human_(std::move(human)),
          motion_(motion),
          rng_(seed),
          owned_allocator_(allocator ? nullptr : std::shared_ptr<Allocator>(make_search_allocator())),
          allocator_(allocator ? allocator : owned_allocator_.get()),
          replanner_(layout, robot, *allocator_, detail::replanner_options(options, sampled)),
          options_(options),
          external_(external),
          done_(layout_->tasks.size(), 0),
          left_(static_cast<int>(layout_->tasks.size())) {
        for (const Task& t : layout_->tasks) result_.single_tasks += is_joint(t) ? 0 : 1;
        human_pos_ = layout_->human;
        robot_pos_ = layout_->robot;
        robot_from_ = robot_pos_;
        if (sampled) init_sampled(*sampled);
    }

    // Every member is copied; the Replanner's observer is this Engine, told
    // again at each update (update_robot), so a copy's Replanner reports to the copy.
    Engine(const Engine&) = default;
    Engine& operator=(const Engine&) = delete;

    bool advance();
    bool pending() const { return pending_; }
    bool finished() const { return finished_; }
    bool robot_pending() const { return robot_pending_; }
    RobotAsked robot_asked() const { return robot_asked_; }
    std::vector<TaskIndex> robot_choices() const;
    void decide_robot(TaskIndex target);
    void set_observer(TrialObserver* observer) { options_.observer = observer; }
    Vec2 robot_position() const { return robot_at(now_); }
    TaskIndex human_waits_on() const { return human_waiting_ ? human_target_ : -1; }
    TaskIndex robot_waits_on() const { return robot_waiting_ ? robot_target_ : -1; }
    TaskIndex robot_target_now() const { return robot_target_; }
    std::span<const double> belief() const { return replanner_.belief(); }
    void add_human_samples(std::span<const TrajectoryPoint> samples);
    void close_human_samples();
    std::span<const TrajectoryPoint> human_samples() const {
        return sampled_ ? std::span<const TrajectoryPoint>(sampled_->motion.samples())
                        : std::span<const TrajectoryPoint>();
    }
    void decide(TaskIndex target, Side side);
    void decide(TaskIndex target);  // the side drawn
    void check_decision(TaskIndex target) const {
        if (!pending_) throw Error("trial: decide() called with no human decision pending");
        if (target < 0 || target >= static_cast<TaskIndex>(done_.size()) || done(target))
            throw ParameterError("trial: decide(): task " + std::to_string(target) + " is not a remaining task");
    }
    Side drawn_side() { return uniform01(rng_) < 0.5 ? Side::left : Side::right; }
    const TrialResult& result() const { return result_; }
    const Layout& layout() const override { return *layout_; }
    std::vector<TaskIndex> remaining() const {
        std::vector<TaskIndex> r;
        for (std::size_t i = 0; i < done_.size(); ++i)
            if (!done_[i]) r.push_back(static_cast<TaskIndex>(i));
        return r;
    }
    double time() const override { return now_; }
    Vec2 human_position() const { return human_at(now_); }

private:
    // --- HumanContext -----------------------------------------------------
    Vec2 position() const override { return human_at(now_); }
    bool done(TaskIndex task) const override { return done_[static_cast<std::size_t>(task)] != 0; }
    int tasks_left() const override { return left_; }
    /// docs/model.md §3.9: the robot's target as the human sees it: a target the
    /// robot has been moving toward since before now (-1: none). One it took at
    /// this very instant cannot be seen yet.
    TaskIndex robot_visible_target() const override {
        return robot_moving() && robot_t0_ < now_ ? robot_target_ : -1;
    }
    TaskIndex team_optimal_first() override;

    // --- ReplanObserver: the robot does what the Replanner says, at once ----
    void on_robot_target(double, TaskIndex target) override {
        if (options_.external_robot) return;  // the caller moves the robot (decide_robot)
        if (target != robot_target_) set_robot_target(target);
    }
    void on_deadlock(double, TaskIndex human_task) override {
        trace_event(TrialEventKind::deadlock, human_task);
        robot_waiting_ = false;
        robot_from_ = robot_pos_, robot_t0_ = now_;
        robot_target_ = -1;
    }
    void on_replan(const ReplanRecord& record) override {
        if (options_.observer) options_.observer->on_replan(record);
    }

    // --- motion -----------------------------------------------------------
    Vec2 task_pos(TaskIndex t) const { return layout_->tasks[static_cast<std::size_t>(t)].pos; }
    bool human_moving() const { return human_target_ >= 0 && !human_waiting_; }
    bool robot_moving() const { return robot_target_ >= 0 && !robot_waiting_; }
    Vec2 human_at(double t) const {
        if (sampled_) return sampled_->motion.position_at(t);
        if (!human_moving()) return human_pos_;
        return position_at(human_path_, layout_->speed * (t - human_t0_));
    }
    Vec2 robot_at(double t) const {
        if (!robot_moving()) return robot_pos_;
        const Vec2 to = task_pos(robot_target_);
        const double len = (to - robot_from_).norm();
        const double d = std::min(layout_->speed * (t - robot_t0_), len);
        return len > 0 ? Vec2(robot_from_ + (to - robot_from_) * (d / len)) : to;
    }
    double human_arrival() const {
        return human_moving() ? human_t0_ + length(human_path_) / layout_->speed : detail::engine_inf;
    }
    double robot_arrival() const {
        return robot_moving() ? robot_t0_ + (task_pos(robot_target_) - robot_from_).norm() / layout_->speed : detail::engine_inf;
    }
    void set_human_target(TaskIndex t, Side side) {
        human_pos_ = human_at(now_);
        human_waiting_ = false;
        human_target_ = t;
        if (t < 0) return;
        human_path_ = make_path(human_pos_, task_pos(t), side, motion_);
        human_t0_ = now_;
        trace_event(TrialEventKind::human_target, t);
    }
    void set_robot_target(TaskIndex t) {
        robot_pos_ = robot_at(now_);
        robot_waiting_ = false;
        robot_target_ = t;
        robot_from_ = robot_pos_;
        robot_t0_ = now_;
        if (t >= 0) trace_event(TrialEventKind::robot_target, t);
    }

    // --- the robot --------------------------------------------------------
    /// Tells the Replanner what the robot sees now; it moves the robot through
    /// on_robot_target as it decides (with an external robot it only watches).
    void update_robot(bool observation) {
        input_.time = now_;
        input_.human = human_at(now_);
        input_.robot = robot_at(now_);
        // A human given by its motion is never idle: it moves (maybe standing) or waits.
        input_.human_activity = human_waiting_                   ? HumanActivity::waiting
                                : human_target_ >= 0 || sampled_ ? HumanActivity::moving
                                                                 : HumanActivity::idle;
        input_.robot_waiting = robot_waiting_ && !options_.external_robot;  // a deadlock is the caller's
        const TaskIndex goal = sampled_ ? sampled_goal() : human_target_;
        input_.human_goal = goal >= 0 ? std::optional<TaskIndex>(goal) : std::nullopt;
        input_.observation = observation;
        if (options_.observer) options_.observer->on_replanner_input(input_);
        replanner_.set_observer(this);  // this Engine, also when it is a copy of the one that set it before
        replanner_.update(input_, output_);
        result_.replans += output_.replans;
        result_.allocator_seconds += output_.allocator_seconds;
    }

    // --- the human --------------------------------------------------------
    // The human picks now, or (external decisions) leaves the pick to the caller.
    void human_picks() {
        if (sampled_) {  // docs/model.md §3.10-§3.11: its picks are made at step boundaries, or by a person
            if (sampled_->steers) steer(1);
            note_reach_decision();
            return;
        }
        if (external_ && left_ > 0) {
            human_pos_ = human_at(now_), human_target_ = -1, human_waiting_ = false;
            pending_ = true;
            return;
        }
        const TaskIndex t = left_ > 0 ? human_->pick(*this, rng_) : -1;
        if (t >= 0 && (t >= static_cast<TaskIndex>(done_.size()) || done(t)))
            throw Error("human model \"" + std::string(human_->name()) + "\" picked task " + std::to_string(t) +
                        ", which is not a remaining task");
        // docs/model.md §2.4, §3.6: the side of each movement is drawn from the trial's stream, after the target.
        const Side side = t >= 0 ? drawn_side() : Side::none;
        apply_pick(t, side);
    }
    void apply_pick(TaskIndex t, Side side) {
        if (t >= 0 && options_.record_decisions) {
            result_.decisions.push_back(
                {now_, human_at(now_), remaining(), robot_target_, robot_visible_target() >= 0, t});
        }
        set_human_target(t, side);
        if (t >= 0) update_robot(false);  // the goal is announced: the oracle re-plans
    }

    // --- events -----------------------------------------------------------
    void complete(TaskIndex t) {
        if (sampled_) sampled_->completion_index[static_cast<std::size_t>(t)] = sampled_->completed++;
        done_[static_cast<std::size_t>(t)] = 1;
        --left_;
        last_completion_ = now_;
        input_.done.push_back(t);
    }
    void process_instant(bool human_arrives, bool robot_arrives);

    // --- a human given by its motion (docs/model.md §3.10, §3.11) ----------
    void init_sampled(const HumanModel& model);
    /// The time of the next crossing that matters now (entering a task not
    /// done, leaving the joint task waited on), passing over the others.
    double human_event_time() {
        if (!sampled_) return human_arrival();
        const auto& crossings = sampled_->motion.crossings();
        for (std::size_t& i = sampled_->next_crossing; i < crossings.size(); ++i) {
            const DiscCrossing& c = crossings[i];
            if (c.enters ? !done(c.task) : human_waiting_ && human_target_ == c.task) return c.t;
        }
        return detail::engine_inf;
    }
    /// The goal the oracle is told of: the steering human's pick; the next task
    /// a whole trajectory enters (the waited one while it waits); none while a
    /// live trajectory's samples are open.
    TaskIndex sampled_goal() const {
        const detail::SampledHuman& h = *sampled_;
        if (h.steers) return h.pick >= 0 && !done(h.pick) ? h.pick : -1;
        if (h.open) return -1;
        if (human_waiting_) return human_target_;
        const auto& crossings = h.motion.crossings();
        for (std::size_t i = h.next_crossing; i < crossings.size(); ++i)
            if (crossings[i].enters && !done(crossings[i].task)) return crossings[i].task;
        return -1;
    }
    /// A trajectory human with decisions recorded: the state now (the start, or
    /// the task it reached just done), its choice to be judged at the end.
    void note_reach_decision() {
        if (!options_.record_decisions || sampled_->steers) return;
        sampled_->reach_decisions.push_back(
            {{sampled_->next_crossing, sampled_->completed},
             {now_, human_at(now_), remaining(), robot_target_, robot_visible_target() >= 0, -1}});
    }
    void steer(long next_step);
    void steer_pick();
    void judge_in_hindsight();
    void finish() {
        finished_ = true;
        if (sampled_) judge_in_hindsight();
    }

    // --- trace ------------------------------------------------------------
    void trace_event(TrialEventKind kind, TaskIndex task, Actor by = Actor::none) {
        if (!options_.observer) return;
        // Both positions, exact at the event, so that a replay interpolates
        // between exact points only (docs/trace.md).
        options_.observer->on_event({now_, kind, task, by, human_at(now_), robot_at(now_)});
    }
    void trace_step() {
        if (!options_.observer) return;
        options_.observer->on_step({now_, human_at(now_), robot_at(now_), human_target_, robot_target_,
                                    human_waiting_, robot_waiting_, replanner_.belief(), done_});
    }

    const Layout* layout_;
    detail::ClonePtr<HumanPolicy> human_;  // copied by clone(): the copy's human has its own state
    MotionParams motion_;
    SplitMix64 rng_;
    std::shared_ptr<Allocator> owned_allocator_;  // the one the trial made (null: the caller's), shared by copies
    Allocator* allocator_;
    Replanner replanner_;
    TrialOptions options_;
    bool external_ = false;  // the caller makes the human's picks (decide)
    bool pending_ = false;   // a pick is waiting for decide()
    bool started_ = false;
    long step_ = 0;  // index k of the current step (t_k, t_k+1]

    std::vector<char> done_;
    int left_ = 0;
    double now_ = 0;
    double last_completion_ = 0;

    Vec2 human_pos_ = Vec2::Zero();  // where the human was at human_t0_ (or is, when not moving)
    TaskIndex human_target_ = -1;
    bool human_waiting_ = false;
    Path human_path_;
    double human_t0_ = 0;

    Vec2 robot_pos_ = Vec2::Zero();
    TaskIndex robot_target_ = -1;
    bool robot_waiting_ = false;
    Vec2 robot_from_ = Vec2::Zero();
    double robot_t0_ = 0;

    // TrialOptions::external_robot: the caller's decision is due; the deadlock it
    // answered last (the human's task, the robot's).
    bool robot_pending_ = false;
    std::pair<TaskIndex, TaskIndex> answered_deadlock_{-1, -1};
    bool robot_idle_answered_ = false;  // told to stand (decide_robot(-1)) since the human's last arrival
    RobotAsked robot_asked_ = RobotAsked::none;
    // What the human does at an instant once the robot has decided (finish_instant).
    struct HumanAfterRobot {
        bool picks = false, notes = false;  // human_picks(), note_reach_decision()
    } human_after_robot_;
    void finish_instant();
    bool ask_arrival_ = false, ask_step_ = false;  // RobotDecisions: the human arrived; a step boundary
    /// With an external robot: whether the caller must decide now (both wait
    /// on different joint tasks, not yet answered; the robot has no task; or
    /// as TrialOptions::robot_decisions asks).
    bool robot_decision_due() {
        if (!options_.external_robot || left_ == 0) return false;
        const bool deadlock = robot_waiting_ && human_waiting_ && human_target_ != robot_target_ &&
                              answered_deadlock_ != std::pair<TaskIndex, TaskIndex>{human_target_, robot_target_};
        // A robot told to stand waits for the human's next arrival, unless the human has nothing to
        // do either (an optimal or epsilon human whose plan left it none): then none would come.
        const bool idle = robot_target_ < 0 && (!robot_idle_answered_ || human_has_nothing_to_do());
        robot_asked_ = deadlock       ? RobotAsked::deadlock
                       : ask_arrival_ ? RobotAsked::human_arrived
                       : idle         ? RobotAsked::idle
                       : ask_step_    ? RobotAsked::step
                                      : RobotAsked::none;
        robot_pending_ = robot_asked_ != RobotAsked::none;
        return robot_pending_;
    }
    /// No target, not waiting and not about to pick at this instant: it looks
    /// again only when a task is completed (docs/model.md §3.1).
    bool human_has_nothing_to_do() const {
        return !sampled_ && human_target_ < 0 && !human_waiting_ && !human_after_robot_.picks && !pending_;
    }

    std::optional<detail::SampledHuman> sampled_;  // a human given by its motion (docs/model.md §3.10)
    bool finished_ = false;

    ReplanInput input_;    // kept between updates: `done` grows as tasks are completed
    ReplanOutput output_;  // reused: its vectors keep their capacity
    AllocationProblem problem_;  // for the optimal human's plans
    TrialResult result_;
};

HRC_INLINE TaskIndex Trial::Engine::team_optimal_first() {
    // docs/model.md §3.3: the team-optimal plan from the current state, nothing forced
    // but the tasks an agent waits on.
    const Layout& layout = *layout_;
    AllocationProblem& p = problem_;
    p.tasks.clear();
    p.speed = layout.speed;
    for (std::size_t i = 0; i < layout.tasks.size(); ++i) {
        if (done_[i]) continue;
        p.tasks.push_back({layout.tasks[i].pos, is_joint(layout.tasks[i]), static_cast<TaskIndex>(i)});
    }
    p.agent(Agent::human) = AgentStart{human_at(now_), std::nullopt, false};
    if (human_waiting_) p.agent(Agent::human) = AgentStart{human_at(now_), human_target_, true};
    p.agent(Agent::robot) = AgentStart{robot_at(now_), std::nullopt, false};
    if (robot_waiting_) p.agent(Agent::robot) = AgentStart{robot_at(now_), robot_target_, true};
    const Plan plan = allocator_->solve(p);
    if (plan.status == SolveStatus::infeasible || plan.of(Agent::human).empty()) return -1;
    return plan.of(Agent::human).front();
}

// docs/model.md §2.7: completions, targets gone, the robot's plan and hooks, the
// human's pick, the deadlock rule, in this order.
HRC_INLINE void Trial::Engine::process_instant(bool human_arrives, bool robot_arrives) {
    // docs/model.md §3.10: a human given by its motion arrives by entering a
    // task's disc, and may leave the disc of the joint task it waits on.
    const std::size_t crossing_now = sampled_ ? sampled_->next_crossing : 0;
    const int completed_before = sampled_ ? sampled_->completed : 0;
    const TaskIndex waited_before = human_waiting_ ? human_target_ : -1;
    TaskIndex gh = human_arrives ? human_target_ : -1;
    if (human_arrives) robot_idle_answered_ = false;  // an idle external robot is asked again
    if (sampled_ && human_arrives) {
        const DiscCrossing c = sampled_->motion.crossings()[sampled_->next_crossing++];
        gh = c.enters ? c.task : -1;
        if (!c.enters) {  // it left the joint task it waited on: it moves again
            human_waiting_ = false;
            human_target_ = sampled_->steers ? sampled_->pick : -1;
            human_arrives = false;
        }
    }
    if (gh >= 0 && options_.robot_decisions != RobotDecisions::when_idle) ask_arrival_ = true;
    const TaskIndex gr = robot_arrives ? robot_target_ : -1;
    bool any_completed = false;
    auto finish = [&](TaskIndex t, Actor by) {
        trace_event(TrialEventKind::complete, t, by);
        complete(t);
        any_completed = true;
    };
    if (human_arrives && !sampled_) {  // it stands on the task now, whatever it does next
        human_pos_ = task_pos(gh);
        human_path_ = straight_path(human_pos_, human_pos_);
        human_t0_ = now_;
    }
    if (robot_arrives) robot_pos_ = task_pos(gr), robot_from_ = robot_pos_, robot_t0_ = now_;
    auto single = [&](TaskIndex t) { return !is_joint(layout_->tasks[static_cast<std::size_t>(t)]); };

    if (gh >= 0 && gh == gr) {
        if (single(gh)) {
            // docs/model.md §7.1: both at the same instant, counted for neither; both
            // were heading for it, so it is contested too (docs/simulation.md).
            ++result_.both_single;
            ++result_.contested;
        }
        finish(gh, Actor::both);
    } else {
        if (gh >= 0) {
            if (single(gh)) {
                ++result_.human_single;
                if (robot_moving() && robot_target_ == gh) ++result_.contested, ++result_.human_contested;
                finish(gh, Actor::human);
            } else if (robot_waiting_ && robot_target_ == gh) {
                finish(gh, Actor::both);
            } else {
                human_waiting_ = true;
                human_target_ = gh;
                trace_event(TrialEventKind::wait, gh, Actor::human);
            }
        }
        if (gr >= 0) {
            if (single(gr)) {
                ++result_.robot_single;
                if (sampled_) {
                    // docs/model.md §3.10: contested if the next task the human
                    // reaches from now is this one, known when the trial ends.
                    if (!human_waiting_) sampled_->robot_singles.push_back({{crossing_now, completed_before}, gr});
                } else if (human_moving() && human_target_ == gr) {
                    ++result_.contested, ++result_.robot_contested;
                }
                finish(gr, Actor::robot);
            } else if (human_waiting_ && human_target_ == gr) {
                finish(gr, Actor::both);
            } else {
                robot_waiting_ = true;
                trace_event(TrialEventKind::wait, gr, Actor::robot);
            }
        }
    }

    // Agents whose target is gone (done by themselves or by the other) stop
    // there; the human picks anew, the robot follows its plan.
    const bool human_target_gone = human_target_ >= 0 && done(human_target_);
    const bool human_idle_before = human_target_ < 0;
    if (human_target_gone) {
        if (!human_arrives && !human_waiting_) trace_event(TrialEventKind::vanished, human_target_, Actor::human);
        human_pos_ = human_at(now_), human_target_ = -1, human_waiting_ = false;
    }
    if (robot_target_ >= 0 && done(robot_target_)) {
        robot_pos_ = robot_at(now_), robot_target_ = -1, robot_waiting_ = false;
        robot_from_ = robot_pos_, robot_t0_ = now_;
    }
    if (left_ == 0) return;
    update_robot(false);  // completions, the human's arrival, the deadlock rule
    // docs/model.md §3.1: the human picks when it completed a task or its target
    // vanished; an idle human (an optimal or scripted one with nothing to do)
    // looks again whenever a task is completed.
    human_after_robot_.picks = !sampled_ && (human_target_gone || (human_idle_before && any_completed));
    // A trajectory's next choice starts when the task it reached is done (a joint one: when the robot came).
    human_after_robot_.notes = sampled_ && ((gh >= 0 && done(gh)) || (waited_before >= 0 && done(waited_before)));
    // The robot decides first at an instant, the human then (§2.7): a robot of the
    // caller's decides in decide_robot, which finishes the instant.
    if (!robot_decision_due()) finish_instant();
}

HRC_INLINE void Trial::Engine::finish_instant() {
    const HumanAfterRobot h = std::exchange(human_after_robot_, {});
    if (h.picks) human_picks();
    if (h.notes) note_reach_decision();
}

HRC_INLINE bool Trial::Engine::advance() {
    if (pending_) throw Error("trial: advance() called while a human decision is pending (call decide)");
    if (robot_pending_)
        throw Error("trial: advance() called while the robot's decision is pending (call decide_robot)");
    if (finished_) return false;
    if (!started_) {
        started_ = true;
        now_ = 0;
        update_robot(false);  // the initial plan, with nothing known of the human's intent
        human_picks();
        if (pending_) return true;
        trace_step();
        if (robot_decision_due()) return true;
    } else if (robot_decision_due()) {
        return true;  // the caller's robot stood while the human has nothing to do: asked again at once
    }
    const bool observes = replanner_.policy().observes();
    const bool estimates = replanner_.policy().estimates_goal();
    const bool believes = estimates && !replanner_.belief().empty();  // a policy may estimate without a belief
    // A live trajectory runs only as far as its samples reach: an instant is
    // processed once every crossing that could join it (within 1e-9 s) is known.
    const double known = sampled_ && sampled_->open ? sampled_->motion.end_time() : detail::engine_inf;
    while (left_ > 0) {
        const double boundary = static_cast<double>(step_ + 1) * options_.dt;
        // docs/model.md §2.6: events inside (t_k, t_k+1], in time order, simultaneous ones
        // together; §6.10: a pending re-plan taking effect is an event of its own.
        for (int events = 0; left_ > 0; ++events) {
            const double th = human_event_time(), tr = robot_arrival(), tp = output_.replan_ready_at;
            const double te = std::min({th, tr, tp});
            if (te > boundary || te > options_.time_limit) break;
            if (te + detail::same_instant > known) return false;  // wait for more samples
            if (events > detail::max_events_per_step) {
                result_.status = TrialStatus::failed;
                result_.completion_time = now_;
                finish();
                return false;
            }
            now_ = std::max(now_, te);
            const bool human_arrives = th <= te + detail::same_instant, robot_arrives = tr <= te + detail::same_instant;
            if (human_arrives || robot_arrives)
                process_instant(human_arrives, robot_arrives);  // takes a plan due by now too
            else
                update_robot(false);  // only a plan taking effect
            if (pending_ || robot_decision_due()) return true;
        }
        if (left_ == 0) break;
        if (boundary > options_.time_limit) {
            result_.status = TrialStatus::failed;
            result_.completion_time = options_.time_limit;
            finish();
            return false;
        }
        if (boundary > known) return false;  // wait for more samples
        now_ = boundary;
        if (observes) update_robot(true);
        // docs/model.md §7.1: the two readings of the error rate, from the policy's
        // goal estimate and from its belief in the target, while the human moves;
        // §3.10: for a human given by its motion, judged when the trial ends.
        if (estimates && sampled_) {
            if (!human_waiting_)
                sampled_->steps.push_back({{sampled_->next_crossing, sampled_->completed},
                                           output_.map_goal,
                                           believes ? output_.belief : std::vector<double>{}});
        } else if (estimates && human_moving()) {
            ++result_.inference_steps;
            result_.inference_errors += output_.map_goal != human_target_ ? 1 : 0;
            if (believes)
                result_.inference_belief_errors += output_.belief[static_cast<std::size_t>(human_target_)] < 0.5 ? 1 : 0;
        }
        trace_step();
        if (sampled_ && sampled_->steers && left_ > 0) steer(step_ + 2);
        ++step_;
        // Only while the human moves (when a bayesian robot may re-plan, docs/model.md §6.5): a step
        // it waits through, or stands with nothing to do, shows nothing new to decide on.
        if (options_.robot_decisions == RobotDecisions::every_step && (sampled_ ? !human_waiting_ : human_moving())) {
            ask_step_ = true;
            if (robot_decision_due()) return true;
        }
    }
    result_.completion_time = last_completion_;
    finish();
    if (estimates) {
        const auto rate = [&](int errors) {
            return result_.inference_steps > 0 ? static_cast<double>(errors) / result_.inference_steps : 0.0;
        };
        result_.error_rate = rate(result_.inference_errors);
        if (believes) result_.error_rate_belief = rate(result_.inference_belief_errors);
    }
    return false;
}

HRC_INLINE void Trial::Engine::init_sampled(const HumanModel& model) {
    if (external_) throw ParameterError("trial: a human given by its motion makes no decisions for the caller");
    const bool steers = model.kind == HumanKind::steering;
    sampled_.emplace(steers ? GivenMotion(*layout_, model.reach_radius)
                            : given_motion(*layout_, model.trajectory, model.reach_radius));
    detail::SampledHuman& h = *sampled_;
    h.open = !steers && model.trajectory_open;
    h.steers = steers;
    h.steering = model.steering;
    h.change_probability = -std::expm1(-model.steering.change_rate * options_.dt);
    const int k = model.steering.headings;
    for (int i = 0; i < k; ++i) {  // docs/model.md §3.11: heading 0 is straight at the target, exactly
        const double angle = 2 * 3.141592653589793 * i / k;
        h.rot_cos.push_back(i == 0 ? 1.0 : std::cos(angle));
        h.rot_sin.push_back(i == 0 ? 0.0 : std::sin(angle));
    }
    h.completion_index.assign(layout_->tasks.size(), -1);
}

// docs/model.md §3.11: at the boundary now_, the steering human picks if it has
// nothing to do, may change its mind while it moves, then takes its step to
// the next boundary (standing while it waits on its own pick).
HRC_INLINE void Trial::Engine::steer(long next_step) {
    detail::SampledHuman& h = *sampled_;
    const double t_next = static_cast<double>(next_step) * options_.dt;
    const auto stands = [&] { return human_waiting_ && human_target_ == h.pick; };
    bool pick = h.pick < 0 || done(h.pick);
    if (!pick && !stands()) pick = uniform01(rng_) < h.change_probability;
    if (pick) steer_pick();
    const Vec2 from = h.motion.samples().back().pos;
    Vec2 to = from;
    if (h.pick >= 0 && !done(h.pick) && !stands()) {
        const Vec2 goal = task_pos(h.pick);
        const Vec2 d = goal - from;
        const double distance = d.norm(), r = layout_->speed * (t_next - now_);
        if (distance <= r) {
            to = goal;  // within one step: onto the task, no draw
        } else {
            // P(heading i) proportional to exp(beta V_g(from + r e_i)), V_g of §4.1 with
            // the inference's default gamma, utility and cost; relative to the largest.
            const InferenceParams value;
            const double scale = h.steering.beta * (value.utility + value.cost / (1 - value.gamma));
            const double log_gamma = std::log(value.gamma);
            const Vec2 e0 = d / distance;
            const auto step_to = [&](std::size_t i) {  // heading i: e0 turned by 2 pi i / K
                return Vec2(from + r * Vec2(e0.x() * h.rot_cos[i] - e0.y() * h.rot_sin[i],
                                            e0.x() * h.rot_sin[i] + e0.y() * h.rot_cos[i]));
            };
            h.weights.resize(h.rot_cos.size());
            double largest = -detail::engine_inf;
            for (std::size_t i = 0; i < h.weights.size(); ++i) {
                h.weights[i] = scale * std::exp((goal - step_to(i)).norm() * log_gamma);
                largest = std::max(largest, h.weights[i]);
            }
            for (double& w : h.weights) w = std::exp(w - largest);
            to = step_to(static_cast<std::size_t>(categorical(rng_, h.weights)));
        }
    }
    h.motion.append({t_next, to});
}

HRC_INLINE void Trial::Engine::steer_pick() {
    detail::SampledHuman& h = *sampled_;
    const TaskIndex t = human_->pick(*this, rng_);
    if (t >= 0 && (t >= static_cast<TaskIndex>(done_.size()) || done(t)))
        throw Error("human model \"steering\" picked task " + std::to_string(t) + ", which is not a remaining task");
    if (t >= 0 && options_.record_decisions)
        result_.decisions.push_back({now_, human_at(now_), remaining(), robot_target_, robot_visible_target() >= 0, t});
    h.pick = t;
    if (!human_waiting_) human_target_ = t;
    if (t < 0) return;
    trace_event(TrialEventKind::human_target, t);
    update_robot(false);  // the goal is announced: the oracle re-plans
}

// docs/model.md §3.10: the human's target at a moment is the first task, not
// done then, whose disc its path enters after that moment and by the trial's end.
HRC_INLINE void Trial::Engine::judge_in_hindsight() {
    const detail::SampledHuman& h = *sampled_;
    const auto& crossings = h.motion.crossings();
    const double end = result_.completion_time;
    const auto target = [&](const detail::SampledHuman::Moment& m) -> TaskIndex {
        for (std::size_t i = m.next_crossing; i < crossings.size() && crossings[i].t <= end; ++i) {
            const int done_at = h.completion_index[static_cast<std::size_t>(crossings[i].task)];
            if (crossings[i].enters && !(done_at >= 0 && done_at < m.completed)) return crossings[i].task;
        }
        return -1;
    };
    for (const auto& [moment, decision] : h.reach_decisions) {
        const TaskIndex g = target(moment);
        if (g < 0) continue;
        result_.decisions.push_back(decision);
        result_.decisions.back().chosen = g;
    }
    for (const auto& single : h.robot_singles)
        if (target(single.at) == single.task) ++result_.contested, ++result_.robot_contested;
    for (const auto& step : h.steps) {
        const TaskIndex g = target(step.at);
        if (g < 0) continue;  // it reached nothing more: no target to judge against
        ++result_.inference_steps;
        result_.inference_errors += step.map_goal != g ? 1 : 0;
        if (!step.belief.empty())
            result_.inference_belief_errors += step.belief[static_cast<std::size_t>(g)] < 0.5 ? 1 : 0;
    }
}

HRC_INLINE void Trial::Engine::add_human_samples(std::span<const TrajectoryPoint> samples) {
    if (!sampled_ || !sampled_->open)
        throw ParameterError(
            "trial: add_human_samples(): only a trajectory human whose samples are open takes samples");
    if (finished_) throw ParameterError("trial: add_human_samples(): the trial has ended");
    sampled_->motion.check(samples);  // all or none
    for (const TrajectoryPoint& p : samples) sampled_->motion.append(p);
}

HRC_INLINE void Trial::Engine::close_human_samples() {
    if (!sampled_ || sampled_->steers)
        throw ParameterError("trial: close_human_samples(): the human is not a trajectory human");
    sampled_->open = false;
}

HRC_INLINE void Trial::Engine::decide_robot(TaskIndex target) {
    if (!robot_pending_) throw Error("trial: decide_robot() called with no robot decision pending");
    if (target < -1 || target >= static_cast<TaskIndex>(done_.size()) || (target >= 0 && done(target)))
        throw ParameterError("trial: decide_robot(): task " + std::to_string(target) +
                             " is not a remaining task (nor -1, to stand)");
    robot_pending_ = false;
    const RobotAsked asked = std::exchange(robot_asked_, RobotAsked::none);
    ask_arrival_ = ask_step_ = false;
    robot_idle_answered_ = target < 0;  // a task ends a stand: once it is done, the robot is asked again
    if (target < 0) {                   // stands where it is until the human next arrives at a task
        if (robot_target_ >= 0) set_robot_target(-1);
    } else if (target == robot_target_) {  // it keeps going, or waiting where it is
        if (asked == RobotAsked::deadlock) answered_deadlock_ = {human_target_, robot_target_};
    } else {
        set_robot_target(target);
    }
    finish_instant();
}

HRC_INLINE std::vector<TaskIndex> Trial::Engine::robot_choices() const {
    std::vector<TaskIndex> choices;
    if (!robot_pending_) return choices;
    // In a deadlock, the human's joint task or a single one: hrc's humans never leave the joint
    // task they wait on (docs/model.md §6.6), so staying, or another joint task, would only have
    // the robot wait again.
    const bool deadlock = robot_waiting_ && human_waiting_ && human_target_ != robot_target_;
    for (std::size_t i = 0; i < done_.size(); ++i) {
        const auto t = static_cast<TaskIndex>(i);
        if (!done_[i] && !(deadlock && t != human_target_ && is_joint(layout_->tasks[i]))) choices.push_back(t);
    }
    // Standing waits for the human's next arrival, which comes only if it moves (or picks at this
    // instant: a pick of nothing has the robot asked again). A human given by its motion moves
    // unless it waits; waiting, the steering human may be on its way through a joint task's disc,
    // but standing is left out then too (it would only wait for it).
    const bool human_will_arrive =
        sampled_ ? !human_waiting_ : (human_target_ >= 0 && !human_waiting_) || human_after_robot_.picks || pending_;
    if (human_will_arrive) choices.push_back(-1);
    return choices;
}

HRC_INLINE void Trial::Engine::decide(TaskIndex target) {
    check_decision(target);
    decide(target, drawn_side());  // drawn after the target is known good, as a model's pick
}

HRC_INLINE void Trial::Engine::decide(TaskIndex target, Side side) {
    check_decision(target);
    pending_ = false;
    apply_pick(target, side);
    if (step_ == 0 && now_ == 0) trace_step();
}

namespace detail {
inline constexpr std::array<EnumName<TrialStatus>, 2> trial_status_names = {
    {{TrialStatus::ok, "ok"}, {TrialStatus::failed, "failed"}}};
inline constexpr std::array<EnumName<TrialEventKind>, 6> trial_event_kind_names = {
    {{TrialEventKind::human_target, "human_target"},
     {TrialEventKind::robot_target, "robot_target"},
     {TrialEventKind::complete, "complete"},
     {TrialEventKind::wait, "wait"},
     {TrialEventKind::vanished, "vanished"},
     {TrialEventKind::deadlock, "deadlock"}}};
inline constexpr std::array<EnumName<Actor>, 4> actor_names = {
    {{Actor::none, ""}, {Actor::human, "human"}, {Actor::robot, "robot"}, {Actor::both, "both"}}};
inline constexpr std::array<EnumName<RobotAsked>, 5> robot_asked_names = {{{RobotAsked::none, ""},
                                                                           {RobotAsked::deadlock, "deadlock"},
                                                                           {RobotAsked::human_arrived, "human_arrived"},
                                                                           {RobotAsked::idle, "idle"},
                                                                           {RobotAsked::step, "step"}}};
inline constexpr std::array<EnumName<RobotDecisions>, 3> robot_decisions_names = {
    {{RobotDecisions::when_idle, "idle"},
     {RobotDecisions::at_human_arrivals, "arrivals"},
     {RobotDecisions::every_step, "steps"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(RobotDecisions decisions) {
    return detail::enum_name(detail::robot_decisions_names, decisions);
}

HRC_INLINE RobotDecisions parse_robot_decisions(std::string_view text) {
    return detail::parse_enum(detail::robot_decisions_names, text, "decisions", "decisions");
}

HRC_INLINE std::string_view to_string(TrialStatus status) {
    return detail::enum_name(detail::trial_status_names, status);
}

HRC_INLINE TrialStatus parse_trial_status(std::string_view text) {
    return detail::parse_enum(detail::trial_status_names, text, "trial status");
}

HRC_INLINE std::string_view to_string(TrialEventKind kind) {
    return detail::enum_name(detail::trial_event_kind_names, kind);
}

HRC_INLINE TrialEventKind parse_trial_event_kind(std::string_view text) {
    return detail::parse_enum(detail::trial_event_kind_names, text, "event");
}

HRC_INLINE std::string_view to_string(Actor actor) { return detail::enum_name(detail::actor_names, actor, ""); }

HRC_INLINE Actor parse_actor(std::string_view text) {
    if (const auto actor = detail::enum_value(detail::actor_names, text)) return *actor;
    throw ParameterError("actor \"" + std::string(text) + "\" is not one of human, robot, both or empty (none)");
}

HRC_INLINE LayoutState planning_state(const Trial& trial) {
    LayoutState state;
    const auto left = trial.remaining();
    for (TaskIndex t = 0; t < static_cast<TaskIndex>(trial.layout().tasks.size()); ++t)
        if (std::find(left.begin(), left.end(), t) == left.end()) state.done.push_back(t);
    if (trial.human_waits_on() >= 0) state.first[index(Agent::human)] = trial.human_waits_on();
    state.position[index(Agent::human)] = trial.human_position();
    state.position[index(Agent::robot)] = trial.robot_position();
    return state;
}

HRC_INLINE void validate(const TrialOptions& options) {
    if (!(std::isfinite(options.dt) && options.dt > 0))
        throw ParameterError("dt", "dt " + number(options.dt) + " must be a finite number of seconds > 0");
    if (!(options.time_limit > 0))
        throw ParameterError("time limit", "time limit " + number(options.time_limit) + " must be > 0 seconds");
    if (!(std::isfinite(options.replan_latency) && options.replan_latency >= 0))
        throw ParameterError("replan latency", "replan latency " + number(options.replan_latency) +
                                                   " must be a finite number of seconds >= 0");
    // t + L == t for L below about 1e-13 s at the paper's times: such a re-plan
    // would be due at the instant it was asked at, and ask again (docs/model.md §6.10).
    if (options.replan_latency > 0 && options.replan_latency < detail::same_instant)
        throw ParameterError("replan latency", "replan latency " + number(options.replan_latency) +
                                                   " must be 0 or at least 1e-9 seconds (the engine's instant)");
}

HRC_INLINE void detail::validate_beyond_trial(const TrialSettings& settings) {
    if (settings.robot == RobotKind::oracle && settings.human.kind == HumanKind::trajectory &&
        settings.human.trajectory_open)
        throw ParameterError("robot",
                             "robot oracle: it knows each next task the human reaches, which a trajectory "
                             "still being recorded cannot tell (docs/model.md §3.10)");
    validate(settings.inference);
    validate(settings.allocator_options);
}

HRC_INLINE void validate(const TrialSettings& settings, const Layout& layout) {
    validate(settings.human, layout);
    validate(settings.trial);
    detail::validate_beyond_trial(settings);
}

HRC_INLINE void validate_trial(const Layout& layout, const HumanModel& human, const TrialOptions& options) {
    validate(options);
    validate(human, layout);
}

HRC_INLINE Trial::Trial(const Layout& layout, const ReplanPolicy& robot, const HumanModel& human, std::uint64_t seed,
                        Allocator* allocator, const TrialOptions& options, bool external_decisions) {
    validate(options);
    detail::validate_but_samples(human, layout);  // a trajectory's: as the engine builds its motion (init_sampled)
    if (moves_by_samples(human.kind)) {
        engine_ =
            std::make_unique<Engine>(layout, robot, human.kind == HumanKind::steering ? make_human(human) : nullptr,
                                     human.motion, seed, allocator, options, external_decisions, &human);
        return;
    }
    engine_ = std::make_unique<Engine>(layout, robot, make_human(human), human.motion, seed, allocator, options,
                                       external_decisions);
}
HRC_INLINE Trial::Trial(const Layout& layout, const ReplanPolicy& robot, const HumanPolicy& human,
                        const MotionParams& motion, std::uint64_t seed, Allocator* allocator,
                        const TrialOptions& options, bool external_decisions) {
    validate(options);
    validate(motion);
    engine_ = std::make_unique<Engine>(layout, robot, human.clone(), motion, seed, allocator, options,
                                       external_decisions);
}
HRC_INLINE Trial::Trial(const Trial& other) : engine_(std::make_unique<Engine>(*other.engine_)) {}
HRC_INLINE Trial& Trial::operator=(const Trial& other) {
    if (this != &other) engine_ = std::make_unique<Engine>(*other.engine_);
    return *this;
}
HRC_INLINE Trial::Trial(Trial&&) noexcept = default;
HRC_INLINE Trial& Trial::operator=(Trial&&) noexcept = default;
HRC_INLINE Trial::~Trial() = default;

HRC_INLINE std::string_view to_string(RobotAsked asked) {
    return detail::enum_name(detail::robot_asked_names, asked, "");
}

HRC_INLINE RobotAsked parse_robot_asked(std::string_view text) {
    if (const auto asked = detail::enum_value(detail::robot_asked_names, text)) return *asked;
    throw ParameterError("robot_asked \"" + std::string(text) + "\" is not one of " +
                         detail::enum_names(detail::robot_asked_names) + " (empty: none)");
}

HRC_INLINE bool Trial::advance() { return engine_->advance(); }
HRC_INLINE bool Trial::pending() const { return engine_->pending(); }
HRC_INLINE bool Trial::finished() const { return engine_->finished(); }
HRC_INLINE bool Trial::robot_pending() const { return engine_->robot_pending(); }
HRC_INLINE RobotAsked Trial::robot_asked() const { return engine_->robot_asked(); }
HRC_INLINE std::vector<TaskIndex> Trial::robot_choices() const { return engine_->robot_choices(); }
HRC_INLINE void Trial::decide_robot(TaskIndex target) { engine_->decide_robot(target); }
HRC_INLINE void Trial::set_observer(TrialObserver* observer) { engine_->set_observer(observer); }
HRC_INLINE Vec2 Trial::robot_position() const { return engine_->robot_position(); }
HRC_INLINE TaskIndex Trial::human_waits_on() const { return engine_->human_waits_on(); }
HRC_INLINE TaskIndex Trial::robot_waits_on() const { return engine_->robot_waits_on(); }
HRC_INLINE TaskIndex Trial::robot_target() const { return engine_->robot_target_now(); }
HRC_INLINE std::span<const double> Trial::belief() const { return engine_->belief(); }
HRC_INLINE void Trial::add_human_samples(std::span<const TrajectoryPoint> samples) {
    engine_->add_human_samples(samples);
}
HRC_INLINE void Trial::close_human_samples() { engine_->close_human_samples(); }
HRC_INLINE std::span<const TrajectoryPoint> Trial::human_samples() const { return engine_->human_samples(); }
HRC_INLINE void Trial::decide(TaskIndex target, Side side) { engine_->decide(target, side); }
HRC_INLINE void Trial::decide(TaskIndex target) { engine_->decide(target); }
HRC_INLINE Vec2 Trial::human_position() const { return engine_->human_position(); }
HRC_INLINE std::vector<TaskIndex> Trial::remaining() const { return engine_->remaining(); }
HRC_INLINE double Trial::time() const { return engine_->time(); }
HRC_INLINE const TrialResult& Trial::result() const { return engine_->result(); }
HRC_INLINE const Layout& Trial::layout() const { return engine_->layout(); }

HRC_INLINE TrialResult run_trial(const Layout& layout, const ReplanPolicy& robot, const HumanModel& human, std::uint64_t seed,
                      Allocator& allocator, const TrialOptions& options) {
    Trial trial(layout, robot, human, seed, &allocator, options);
    while (trial.advance()) {
    }
    return trial.result();
}

HRC_INLINE TrialResult run_trial(const Layout& layout, const TrialSettings& settings, Allocator& allocator) {
    const auto robot = make_robot(settings.robot, layout, settings.inference);
    return run_trial(layout, *robot, settings.human, settings.seed, allocator, settings.trial);
}

HRC_INLINE TrialResult run_trial(const Layout& layout, const ReplanPolicy& robot, const HumanPolicy& human,
                      const MotionParams& motion, std::uint64_t seed, Allocator& allocator,
                      const TrialOptions& options) {
    Trial trial(layout, robot, human, motion, seed, &allocator, options);
    while (trial.advance()) {
    }
    return trial.result();
}

}  // namespace hrc
