#pragma once
// Online re-planning (docs/model.md §6): the object a robot's own code links, and
// the one the trial engine drives. In ruckig's style: plain data in, plain
// data out. Each update() gets what the robot knows at an instant (time, both
// positions, the tasks done, who waits, optionally the human's announced
// goal) and answers what the robot should do next, re-planning the team's
// allocation when its policy says so. The deadlock rule (docs/model.md §6.6) and
// infeasible re-plans are handled inside.

#include "hrc/config.hpp"
#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/problem_builder.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace hrc {

/// What the robot sees the human doing.
enum class HumanActivity {
    moving,   ///< on its way to a task
    waiting,  ///< standing at a joint task, waiting for the robot
    idle,     ///< standing with nothing to do (no task chosen)
};
std::string_view to_string(HumanActivity activity);         // "moving", "waiting", "idle"
HumanActivity parse_human_activity(std::string_view text);  // throws ParameterError

/// What a robot knows at an instant.
struct ReplanInput {
    double time = 0;            // [s]; never less than at the previous update
    Vec2 human = Vec2::Zero();  // [units]
    Vec2 robot = Vec2::Zero();  // [units]
    /// Every task completed so far, in any order (layout indices; find_task
    /// turns ids into indices). A task once done stays done.
    std::vector<TaskIndex> done;
    HumanActivity human_activity = HumanActivity::moving;
    /// The robot stands at its target, a joint task, waiting for the human.
    bool robot_waiting = false;
    /// The human's goal when the human has announced it (only the oracle
    /// policy uses it: docs/model.md §6.4).
    std::optional<TaskIndex> human_goal;
    /// `human` is an observation for goal inference: the policy sees the
    /// movement from the previous observation to this one (docs/model.md §4, §6.5).
    bool observation = true;
};

/// Why a plan was made; the names are the trace's (docs/trace.md).
enum class ReplanReason { none, initial, start, tasks_completed, human_arrived, human_picked, step, deadlock };
std::string_view to_string(ReplanReason reason);
ReplanReason parse_replan_reason(std::string_view text);  // throws ParameterError

enum class ReplanStatus {
    unchanged,  ///< no re-plan was needed
    replanned,  ///< a new plan was made
    kept,       ///< a re-plan was infeasible: the previous plan is kept
    finished,   ///< every task is done
};
std::string_view to_string(ReplanStatus status);
ReplanStatus parse_replan_status(std::string_view text);  // throws ParameterError

/// What the robot should do next, and why.
struct ReplanOutput {
    ReplanStatus status = ReplanStatus::unchanged;
    ReplanReason reason = ReplanReason::none;  // of the last plan made in this update
    int replans = 0;                           // re-plans in this update (the initial plan is not counted)
    TaskIndex robot_target = -1;               // the robot's next target: where to go (-1: stay)
    /// Changes whenever the sequences below do (a plan, a completion): they are
    /// copied into this output only then.
    std::uint64_t plan_version = 0;
    std::vector<TaskIndex> robot_sequence;     // the plan's tasks still to do, in order
    std::vector<TaskIndex> human_sequence;     // ... the human's part of it
    double planned_at = 0;                     // when the current plan was made [s]
    double makespan = 0;                       // of the current plan, from planned_at [s]
    double total = 0;                          // sum of its completion times, from planned_at [s]
    SolveStatus plan_status = SolveStatus::infeasible;  // of the current plan
    std::vector<double> belief;                // over the layout's tasks; empty without inference
    TaskIndex map_goal = -1;                   // the policy's estimate of the human's goal (-1: none)
    double allocator_seconds = 0;              // wall time in the allocator in this update [s]
    /// When the re-plan being computed takes effect (ReplannerOptions::replan_latency):
    /// call update() again at that time. Infinity: none pending.
    double replan_ready_at = std::numeric_limits<double>::infinity();
};

/// A plan made: what a trace records of it, when it takes effect.
struct ReplanRecord {
    double t = 0;            // when the plan took effect [s]
    double computed_at = 0;  // the time of the state it was computed from: t less the re-plan latency [s]
    bool counted = true;  // false for the initial plan
    ReplanReason reason = ReplanReason::none;
    TaskIndex human_first = -1;  // the task forced as the human's first (-1: none)
    SolveStatus status = SolveStatus::infeasible;
    std::span<const TaskIndex> human, robot;  // the new sequences (empty when infeasible)
    double makespan = 0;                      // [s]
};

/// Told of what a Replanner does as it does it (the trial engine moves its
/// robot and writes its trace from these); every member has a no-op default.
class ReplanObserver {
public:
    virtual void on_replan(const ReplanRecord&) {}
    /// The robot's target changed (-1: stay where it is).
    virtual void on_robot_target(double /*t*/, TaskIndex /*target*/) {}
    /// Both wait on different joint tasks: the robot leaves its own for `human_task`.
    virtual void on_deadlock(double /*t*/, TaskIndex /*human_task*/) {}

protected:
    ~ReplanObserver() = default;
};

/// What a policy may see and do inside Replanner::update().
class ReplanContext {
public:
    virtual const Layout& layout() const = 0;
    virtual double time() const = 0;              // [s]
    virtual bool done(TaskIndex task) const = 0;  // completed already
    virtual int tasks_left() const = 0;
    virtual Vec2 human_position() const = 0;  // [units]
    virtual HumanActivity human_activity() const = 0;
    /// The first task still to do in the human's part of the plan (-1: none).
    virtual TaskIndex planned_human_first() const = 0;
    virtual const std::vector<TaskIndex>& robot_sequence() const = 0;
    /// Re-plans now with `human_first` forced as the human's first task (-1:
    /// none). A waiting human keeps its joint task whatever is passed. Returns
    /// false when the problem is infeasible and the current plan was kept.
    /// With a re-plan latency (docs/model.md §6.10) the plan takes effect later
    /// (true: it is feasible); asked while another is pending, the request waits
    /// for that one (false).
    virtual bool replan(TaskIndex human_first = -1) = 0;

protected:
    ~ReplanContext() = default;
};

/// A robot's policy (docs/model.md §6): when to re-plan and what to tell the
/// allocator about the human. Everything else is the Replanner's.
class ReplanPolicy {
public:
    virtual ~ReplanPolicy() = default;
    virtual std::string_view name() const = 0;
    /// A copy with the same state: a trial copied at a decision point copies its robot.
    virtual std::unique_ptr<ReplanPolicy> clone() const = 0;
    /// Whether it wants observations (on_observation); false spares the engine the calls.
    virtual bool observes() const { return false; }
    /// Whether goal_estimate() means anything; trials then report an error rate (docs/model.md §7.1).
    virtual bool estimates_goal() const { return false; }
    /// The belief over the layout's tasks (empty: it has none).
    virtual std::span<const double> belief() const { return {}; }
    virtual TaskIndex goal_estimate() const { return -1; }

    /// After the initial plan.
    virtual void on_start(ReplanContext&) {}
    /// Tasks completed since the last update, already removed from the plan.
    virtual void on_tasks_completed(ReplanContext&, const std::vector<TaskIndex>& /*tasks*/) {}
    /// The human arrived at a task: completing it, or starting to wait on it.
    virtual void on_human_arrived(ReplanContext&, TaskIndex /*task*/) {}
    /// The human announced a new goal.
    virtual void on_goal_announced(ReplanContext&, TaskIndex /*goal*/) {}
    /// The human moved from `previous` to `current` between two observations.
    virtual void on_observation(ReplanContext&, Vec2 /*previous*/, Vec2 /*current*/) {}
};

/// The paper's four robots (docs/model.md §6).
enum class RobotKind { fixed, reactive, oracle, bayesian };
inline constexpr std::array<RobotKind, 4> all_robot_kinds = {RobotKind::fixed, RobotKind::reactive,
                                                             RobotKind::oracle, RobotKind::bayesian};
std::string_view to_string(RobotKind kind);
RobotKind parse_robot_kind(std::string_view text);  // throws ParameterError

/// One of the four robots' policies, for this layout (the bayesian one infers over its tasks).
std::unique_ptr<ReplanPolicy> make_robot(RobotKind kind, const Layout& layout, const InferenceParams& inference = {});
/// A policy that never re-plans: a robot moved from outside (TrialOptions::external_robot)
/// that watches the human. With `belief`, it holds the bayesian robot's belief, updated
/// as that robot updates it (docs/model.md §4, §6.5); without, it holds none.
std::unique_ptr<ReplanPolicy> make_watching_robot(const Layout& layout, bool belief,
                                                  const InferenceParams& inference = {});

struct ReplannerOptions {
    InferenceParams inference;   // the bayesian robot's (RobotKind constructors only)
    AllocatorOptions allocator;  // the search allocator's, when the Replanner makes its own
    /// The human is at a task when this close to it [units]: how a completion
    /// is told to be the human's arrival (docs/model.md §6.9).
    double arrival_radius = 1e-6;
    /// docs/model.md §6.10: a re-plan's result takes effect this long after the
    /// state it was computed from; the robot follows its old plan meanwhile [s].
    /// 0: at once. The initial plan is always at once.
    double replan_latency = 0;
};

/// The online re-planner. Copies are deep (the policy's state included) and
/// share the layout and the allocator; one allocator must not be used by two
/// threads at once.
class Replanner final : private ReplanContext {
public:
    /// Owns a copy of the layout and a search allocator of its own (its copies share both).
    Replanner(Layout layout, RobotKind robot, const ReplannerOptions& options = {});
    Replanner(Layout layout, const ReplanPolicy& policy, const ReplannerOptions& options = {});
    /// Borrows the caller's layout and allocator (the trial engine's), which
    /// must outlive the Replanner and its copies.
    Replanner(const Layout& layout, const ReplanPolicy& policy, Allocator& allocator,
              const ReplannerOptions& options = {});
    Replanner(const Replanner& other);
    Replanner& operator=(const Replanner& other);
    Replanner(Replanner&&) noexcept = default;
    Replanner& operator=(Replanner&&) noexcept = default;
    ~Replanner() = default;

    /// Takes what the robot knows now; fills `out`. The first update makes the
    /// initial plan. Throws ParameterError on an input that contradicts the
    /// earlier ones (time going back, a done task undone, a task index out of range).
    ReplanStatus update(const ReplanInput& input, ReplanOutput& out);

    /// Told of every plan and target change as it happens (nullptr: none).
    void set_observer(ReplanObserver* observer) { observer_ = observer; }
    const Layout& layout() const override { return *layout_; }
    const ReplanPolicy& policy() const { return *policy_; }
    std::span<const double> belief() const { return policy_->belief(); }
    TaskIndex robot_target() const { return robot_target_; }

private:
    void init();  // checks the options, sizes the state to the layout

    // ReplanContext
    double time() const override { return input_time_; }
    bool done(TaskIndex task) const override { return done_[static_cast<std::size_t>(task)] != 0; }
    int tasks_left() const override { return left_; }
    Vec2 human_position() const override { return human_; }
    HumanActivity human_activity() const override { return activity_; }
    TaskIndex planned_human_first() const override { return human_plan_.empty() ? -1 : human_plan_.front(); }
    const std::vector<TaskIndex>& robot_sequence() const override { return robot_plan_; }
    bool replan(TaskIndex human_first) override { return plan(human_first, -1, true, reason_); }

    bool plan(TaskIndex human_first, TaskIndex robot_first, bool counted, ReplanReason reason);
    bool adopt(const Plan& result, double computed_at, bool counted, ReplanReason reason, TaskIndex human_first);
    void take_pending();
    void follow_plan();
    void set_target(TaskIndex target);
    TaskIndex waited_task() const;  // the joint task the human stands at (-1: none)
    void fill(ReplanOutput& out) const;
    void mark_done(const std::vector<TaskIndex>& done);

    // What the Replanner owns (null when it borrows), shared by its copies; and what it uses.
    std::shared_ptr<const Layout> owned_layout_;
    std::shared_ptr<Allocator> owned_allocator_;
    const Layout* layout_ = nullptr;
    Allocator* allocator_ = nullptr;
    std::unique_ptr<ReplanPolicy> policy_;
    ReplannerOptions options_;
    ReplanObserver* observer_ = nullptr;

    bool started_ = false;
    std::vector<char> done_;
    int left_ = 0;
    double input_time_ = 0;
    Vec2 human_ = Vec2::Zero(), robot_ = Vec2::Zero();
    HumanActivity activity_ = HumanActivity::idle;
    bool robot_waiting_ = false;
    TaskIndex human_waits_on_ = -1;  // at the previous update
    std::optional<TaskIndex> last_goal_;
    Vec2 observed_ = Vec2::Zero();   // the human at the last observation
    ReplanReason reason_ = ReplanReason::none;  // why the policy is being asked now

    TaskIndex robot_target_ = -1;
    std::vector<TaskIndex> robot_plan_, human_plan_;  // remaining tasks of the plan
    std::uint64_t plan_version_ = 1;                  // of robot_plan_ and human_plan_
    double planned_at_ = 0, makespan_ = 0, total_ = 0;
    SolveStatus plan_status_ = SolveStatus::infeasible;
    /// The state every plan is made from (make_problem): `done` is the previous
    /// input's, as given (the same tasks as done_); the rest is set by plan().
    LayoutState state_;
    AllocationProblem problem_;  // reused: re-plans happen thousands of times
    std::vector<TaskIndex> completed_;

    // docs/model.md §6.10: the re-plan being computed, and the latest one asked
    // for meanwhile (started when the pending one takes effect).
    struct PendingPlan {
        double ready_at = 0, computed_at = 0;
        Plan result;
        bool counted = true;
        ReplanReason reason = ReplanReason::none;
        TaskIndex human_first = -1;
    };
    struct ReplanRequest {
        TaskIndex human_first = -1, robot_first = -1;
        ReplanReason reason = ReplanReason::none;
    };
    std::optional<PendingPlan> pending_;
    std::optional<ReplanRequest> requested_;

    // Of the update in progress.
    int replans_ = 0;
    bool any_plan_ = false, any_kept_ = false;
    ReplanReason last_reason_ = ReplanReason::none;
    double allocator_seconds_ = 0;
};

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/replanner_inl.hpp"
#endif
