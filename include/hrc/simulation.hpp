#pragma once
// The trial engine (docs/model.md §2, §3, §6, §7): a layout, a robot policy, a human
// model and a seed in; a trial result out. Event-exact inside a time step; the
// human's position is observed at step boundaries only.

#include "hrc/allocation.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

// ---------------------------------------------------------------------------
// The simulated human (docs/model.md §3).

enum class HumanKind {
    boltzmann,   ///< blind: next target with probability proportional to exp(-beta_choice * distance)
    sees_robot,  ///< boltzmann, but the one-agent task the robot is visibly moving to is avoided
    optimal,     ///< the human's first task of the team-optimal plan from the current state
    epsilon,    ///< optimal with probability alpha, else a uniformly random remaining task
    scripted,   ///< the first task of `script` still to do
};
std::string_view to_string(HumanKind kind);          // "sees-robot" for sees_robot
HumanKind parse_human_kind(std::string_view text);  // throws ParameterError

struct HumanModel {
    HumanKind kind = HumanKind::sees_robot;
    double beta_choice = 1.05;      // [1/units] (the paper's fitted value)
    /// sees-robot human: added to the distance of the one-agent task the robot
    /// is visibly moving to [units]; infinity: never chosen while another task remains.
    double avoid_penalty = std::numeric_limits<double>::infinity();
    double alpha = 0.9;             // epsilon human: probability of the optimal choice
    std::vector<TaskIndex> script;  // scripted human: task order (layout indices)
    MotionParams motion;            // Bezier deviation; motion.b = 0 gives straight lines
};

// ---------------------------------------------------------------------------
// Robot policies (docs/model.md §6): small types with one job each. The engine owns
// the motion, the events, the deadlock rule and the bookkeeping; a policy only
// decides when to re-plan and what to tell the allocator about the human.

/// What a robot policy may see of a running trial and the one thing it may do.
class TrialView {
public:
    virtual ~TrialView() = default;
    virtual const Layout& layout() const = 0;
    virtual double time() const = 0;                // [s]
    virtual bool done(TaskIndex task) const = 0;    // completed already
    virtual int tasks_left() const = 0;
    virtual Vec2 human_position() const = 0;        // [units], exact now
    virtual bool human_waiting() const = 0;         // waits on a joint task
    /// The human's current target (-1 while it has none). Only the oracle may
    /// base decisions on it; the engine also uses it for the error rate.
    virtual TaskIndex human_target() const = 0;
    /// The first task still to do in the human's part of the robot's plan (-1: none).
    virtual TaskIndex planned_human_first() const = 0;
    virtual const std::vector<TaskIndex>& robot_sequence() const = 0;
    /// Re-plans now with `human_first` forced as the human's first task (-1:
    /// none). A waiting human keeps its joint task whatever is passed. Returns
    /// false when the problem is infeasible and the current plan was kept.
    virtual bool replan(TaskIndex human_first = -1) = 0;
    /// The bayesian robot reports each observed step while the human moves,
    /// and whether its MAP goal was wrong then (docs/model.md §6.5, §7.1 error rate).
    virtual void record_inference_step(bool wrong) = 0;
};

class RobotPolicy {
public:
    virtual ~RobotPolicy() = default;
    virtual std::string_view name() const = 0;
    /// A copy with the same state: a trial copied at a decision point copies its robot.
    virtual std::unique_ptr<RobotPolicy> clone() const = 0;
    /// Whether trials with this robot report an error rate (record_inference_step).
    virtual bool reports_error_rate() const { return false; }
    /// The robot's belief over the layout's tasks, for traces (empty: it has none).
    virtual std::span<const double> belief() const { return {}; }
    /// After the initial plan, before the human's first pick.
    virtual void on_start(TrialView&) {}
    /// The human arrived at a task: completing it, or starting to wait on it.
    virtual void on_human_arrived(TrialView&, TaskIndex /*task*/) {}
    /// The human picked a new target (only the oracle may act on this).
    virtual void on_human_picked(TrialView&, TaskIndex /*target*/) {}
    /// Tasks completed at one instant, already removed from the plan.
    virtual void on_tasks_completed(TrialView&, const std::vector<TaskIndex>& /*tasks*/) {}
    /// A step boundary: the human's position is observed.
    virtual void on_step(TrialView&, Vec2 /*previous*/, Vec2 /*current*/) {}
};

enum class RobotKind { fixed, reactive, oracle, bayesian };
inline constexpr std::array<RobotKind, 4> all_robot_kinds = {RobotKind::fixed, RobotKind::reactive,
                                                             RobotKind::oracle, RobotKind::bayesian};
std::string_view to_string(RobotKind kind);
RobotKind parse_robot_kind(std::string_view text);  // throws ParameterError

/// One of the four robots of docs/model.md §6, for this layout.
std::unique_ptr<RobotPolicy> make_robot(RobotKind kind, const Layout& layout,
                                        const InferenceParams& inference = {});

// ---------------------------------------------------------------------------
// Trials.

struct TrialOptions {
    double dt = 0.05;            // observation step [s]
    double time_limit = 1000.0;  // simulated time after which a trial fails [s]
    std::ostream* trace = nullptr;  // JSON Lines trace of steps, events and re-plans
    bool record_decisions = false;  // fill TrialResult::decisions
};

/// One pick of the human (docs/model.md §3.1): what it saw and what it chose.
/// The record `hrc fit` estimates the human model from.
struct HumanDecision {
    double t = 0;                        // [s]
    Vec2 human = Vec2::Zero();           // the human's position [units]
    std::vector<TaskIndex> remaining;    // the tasks not done, in layout order
    TaskIndex robot_target = -1;         // the robot's current target (-1: none)
    bool robot_target_visible = false;   // the robot has been moving toward it since before t
    TaskIndex chosen = -1;
};

enum class TrialStatus { ok, failed };
std::string_view to_string(TrialStatus status);

struct TrialResult {
    TrialStatus status = TrialStatus::ok;
    double completion_time = 0;  // time of the last completion [s]; the limit when failed
    int robot_single = 0;        // single tasks completed by the robot alone
    int human_single = 0;        // ... by the human alone
    int both_single = 0;         // ... by both at the same instant (counted for neither)
    int contested = 0;           // single tasks the other agent was heading for when completed
    int robot_contested = 0;     // ... of robot_single: the human was moving toward it
    int human_contested = 0;     // ... of human_single: the robot was moving toward it
    int single_tasks = 0;        // single tasks in the layout
    int replans = 0;             // allocator calls after the initial plan
    double allocator_seconds = 0;      // wall time in the allocator [s]; not deterministic
    int inference_steps = 0;           // observed steps while the human moved (bayesian)
    int inference_errors = 0;          // ... in which the MAP goal was not the human's target
    std::optional<double> error_rate;  // errors / steps, bayesian robot only
    std::vector<HumanDecision> decisions;  // every pick, when TrialOptions::record_decisions
};

/// The paper's counting (docs/model.md §7.1): a single task completed while the
/// other agent was moving toward it counts for neither agent.
inline int robot_uncontested(const TrialResult& r) { return r.robot_single - r.robot_contested; }
inline int human_uncontested(const TrialResult& r) { return r.human_single - r.human_contested; }

/// One trial, run from one human decision to the next. With external
/// decisions the caller makes every pick of the human (decide); otherwise the
/// human model does and advance() runs the trial to its end. A copy is a deep
/// copy (the robot policy's state included), so a caller can explore every
/// choice the human could make from a decision point, sharing the prefix
/// (the stimulus selection's decision tree, docs/model.md §9.2).
class Trial {
public:
    /// The trial keeps references to `layout`, `human` and `allocator`, and
    /// its own copy of `robot`. Throws ParameterError on invalid settings.
    Trial(const Layout& layout, const RobotPolicy& robot, const HumanModel& human, std::uint64_t seed,
          Allocator& allocator, const TrialOptions& options = {}, bool external_decisions = false);
    Trial(const Trial& other);
    Trial& operator=(const Trial& other);
    Trial(Trial&&) noexcept;
    Trial& operator=(Trial&&) noexcept;
    ~Trial();

    /// Runs until the human must pick a target (true, external decisions
    /// only) or the trial has ended (false; result() is final).
    bool advance();
    bool pending() const;
    /// The pending pick: the human heads for `target` (a remaining task), its
    /// path first veering to `side` (+1 left, -1 right, 0 straight).
    void decide(TaskIndex target, int side);
    Vec2 human_position() const;
    std::vector<TaskIndex> remaining() const;  // tasks not done, in layout order
    double time() const;                       // [s]
    const TrialResult& result() const;

    class Engine;

private:
    std::unique_ptr<Engine> engine_;
};

/// Runs one trial to its end. `seed` drives the human's choices and movement
/// sides. `allocator` is used for every plan (and by optimal/epsilon humans).
TrialResult run_trial(const Layout& layout, const RobotPolicy& robot, const HumanModel& human, std::uint64_t seed,
                      Allocator& allocator, const TrialOptions& options = {});

/// Throws ParameterError when the options or the human model are invalid for this layout.
void validate_trial(const Layout& layout, const HumanModel& human, const TrialOptions& options);

}  // namespace hrc
