#pragma once
// The trial engine (docs/model.md §2, §3, §6, §7): a layout, a robot policy, a human
// model and a seed in; a trial result out. Event-exact inside a time step; the
// human's position is observed at step boundaries only. The robot is a
// Replanner (hrc/replanner.hpp), exactly what a robot's own code links.

#include "hrc/allocation.hpp"
#include "hrc/config.hpp"
#include "hrc/error.hpp"
#include "hrc/given_motion.hpp"
#include "hrc/humans.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/problem_builder.hpp"
#include "hrc/replanner.hpp"
#include "hrc/trial_observer.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

// ---------------------------------------------------------------------------
// Trials.

/// With an external robot (TrialOptions::external_robot), when the caller is
/// asked for the robot's next task, beyond when it has none or is deadlocked.
enum class RobotDecisions {
    when_idle,          ///< only then
    at_human_arrivals,  ///< also whenever the human arrives at a task (completing it or starting to wait)
    every_step,         ///< and at every observation step while the human moves (docs/model.md §2.6, §6.5)
};
std::string_view to_string(RobotDecisions decisions);          // "idle", "arrivals", "steps"
RobotDecisions parse_robot_decisions(std::string_view text);  // throws ParameterError (parameter "decisions")
/// Why the caller is asked now (the first that holds, in this order). `idle`:
/// the robot has no task (at the start, its task done, or it stood while the
/// human has nothing to do either).
enum class RobotAsked { none, deadlock, human_arrived, idle, step };
std::string_view to_string(RobotAsked asked);  // "deadlock", "human_arrived", "idle", "step"; "" for none
RobotAsked parse_robot_asked(std::string_view text);  // "" is none; throws ParameterError

struct TrialOptions {
    double dt = 0.05;            // observation step [s]
    double time_limit = 1000.0;  // simulated time after which a trial fails [s]
    double replan_latency = 0;   // docs/model.md §6.10: a re-plan takes effect this long after its state [s]
    TrialObserver* observer = nullptr;  // told of every event, step and plan (a trace: TraceWriter)
    bool record_decisions = false;  // fill TrialResult::decisions
    /// The caller decides the robot's every next task (Trial::decide_robot):
    /// the trial stops whenever the robot has none (and was not told to stand
    /// since the human's last arrival at a task, unless the human has nothing
    /// to do either), when both agents wait on different joint tasks, and as
    /// `robot_decisions` says. The robot policy
    /// still sees what the robot sees (a belief can be read from it), but its
    /// targets are ignored. For learning agents (hrc.env in Python, docs/python.md).
    bool external_robot = false;
    RobotDecisions robot_decisions = RobotDecisions::when_idle;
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
TrialStatus parse_trial_status(std::string_view text);  // throws ParameterError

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
    int inference_belief_errors = 0;   // ... in which the target's posterior probability was below 0.5
    std::optional<double> error_rate;         // errors / steps, bayesian robot only (docs/model.md §7.1)
    std::optional<double> error_rate_belief;  // belief errors / steps, bayesian robot only
    std::vector<HumanDecision> decisions;  // every pick, when TrialOptions::record_decisions
};

/// The paper's counting (docs/model.md §7.1): a single task completed while the
/// other agent was moving toward it counts for neither agent.
inline int robot_uncontested(const TrialResult& r) { return r.robot_single - r.robot_contested; }
inline int human_uncontested(const TrialResult& r) { return r.human_single - r.human_contested; }

/// One trial, run from one human decision to the next. With external
/// decisions the caller makes every pick of the human (decide); otherwise the
/// human model does and advance() runs the trial to its end. A copy is a deep
/// copy (the robot policy's and the human model's state included) that shares
/// the layout and the allocator, so a caller can explore every choice the
/// human could make from a decision point, sharing the prefix (the stimulus
/// selection's decision tree, docs/model.md §9.2). The robot policy and the
/// human model are copied; the layout, the allocator and the observer are the
/// caller's, and must outlive the trial and its copies.
class Trial {
public:
    /// `allocator` null: the trial makes a search allocator of its own, which
    /// its copies share. Throws ParameterError on invalid settings.
    Trial(const Layout& layout, const ReplanPolicy& robot, const HumanModel& human, std::uint64_t seed,
          Allocator* allocator = nullptr, const TrialOptions& options = {}, bool external_decisions = false);
    /// A human model of the caller's own, moving with `motion`.
    Trial(const Layout& layout, const ReplanPolicy& robot, const HumanPolicy& human, const MotionParams& motion,
          std::uint64_t seed, Allocator* allocator = nullptr, const TrialOptions& options = {},
          bool external_decisions = false);
    Trial(const Trial& other);
    Trial& operator=(const Trial& other);
    Trial(Trial&&) noexcept;
    Trial& operator=(Trial&&) noexcept;
    ~Trial();

    /// Runs until the human must pick a target (true, external decisions
    /// only) or the trial has ended (false; result() is final).
    bool advance();
    bool pending() const;
    /// The trial has ended: result() is final. advance() stops short of it only
    /// for a trajectory human whose samples are open (HumanModel::trajectory_open)
    /// and do not reach that far yet.
    bool finished() const;
    /// A trajectory human with open samples: appends these, all or none (throws
    /// ParameterError naming the first bad one; docs/model.md §3.10); advance()
    /// then runs the trial on as far as they reach.
    void add_human_samples(std::span<const TrajectoryPoint> samples);
    /// No more samples: the human stands at its last one from now on.
    void close_human_samples();
    /// A human given by its motion: its samples so far, from (0, its start); a
    /// steering human's reach one step past the present. Empty for the others.
    std::span<const TrajectoryPoint> human_samples() const;
    /// The pending pick: the human heads for `target` (a remaining task), its
    /// path first veering to `side` (docs/model.md §2.4).
    void decide(TaskIndex target, Side side);
    /// The same, the side drawn from the trial's stream as a model's pick
    /// draws it after its target (docs/model.md §2.4): a caller that picks as
    /// a deterministic model would (the optimal or scripted human) meets that
    /// model's trial exactly.
    void decide(TaskIndex target);
    /// With TrialOptions::external_robot: whether advance() stopped for the
    /// robot's next task, why, and that task: a remaining one (its own target
    /// keeps it going, or waiting, which answers a deadlock), or -1 to stand
    /// where it is until the human next arrives at a task.
    bool robot_pending() const;
    RobotAsked robot_asked() const;
    void decide_robot(TaskIndex target);
    /// At a pending robot decision, the choices that lead on to the trial's
    /// end (hrc.env's action mask, docs/python.md "The environment"): every
    /// remaining task, but in a deadlock only the human's joint task and the
    /// single ones (hrc's humans never leave the joint task they wait on,
    /// docs/model.md §6.6: staying, or another joint task, would only have the
    /// robot wait again); and -1 unless the human waits on a joint task or has
    /// nothing to do (standing waits for its next arrival). decide_robot takes
    /// the others too. Empty when no decision is pending.
    std::vector<TaskIndex> robot_choices() const;
    /// The observer this trial reports to from now on (a copy reports to its
    /// original's until told otherwise); null: none.
    void set_observer(TrialObserver* observer);
    Vec2 human_position() const;
    Vec2 robot_position() const;
    TaskIndex human_waits_on() const;  // the joint task it waits at for the other agent (-1: none)
    TaskIndex robot_waits_on() const;
    TaskIndex robot_target() const;            // -1: none
    std::span<const double> belief() const;    // the robot policy's, over the layout's tasks (empty: none)
    std::vector<TaskIndex> remaining() const;  // tasks not done, in layout order
    double time() const;                       // [s]
    const TrialResult& result() const;
    const Layout& layout() const;

    class Engine;

private:
    std::unique_ptr<Engine> engine_;
};

/// The state a running trial's team would plan from now (docs/model.md §5.1,
/// §5.5): the tasks done, both agents' positions, and the joint task the human
/// waits on forced as its first (hrc's humans never leave one); the robot's
/// waiting is not forced (a robot moved from outside may leave). For the
/// team-optimal plan from the present (hrc.env's bound).
LayoutState planning_state(const Trial& trial);

/// Runs one trial to its end. `seed` drives the human's choices and movement
/// sides. `allocator` is used for every plan (and by optimal/epsilon humans).
/// Synchronous: the references need only live for the call.
TrialResult run_trial(const Layout& layout, const ReplanPolicy& robot, const HumanModel& human, std::uint64_t seed,
                      Allocator& allocator, const TrialOptions& options = {});
TrialResult run_trial(const Layout& layout, const ReplanPolicy& robot, const HumanPolicy& human,
                      const MotionParams& motion, std::uint64_t seed, Allocator& allocator,
                      const TrialOptions& options = {});

/// Everything that decides one trial with a built-in robot and human model
/// (with the layout): what `hrc simulate` runs and a trace's header records.
struct TrialSettings {
    RobotKind robot = RobotKind::fixed;
    std::uint64_t seed = 1;
    AllocatorKind allocator = AllocatorKind::search;
    AllocatorOptions allocator_options;
    HumanModel human;
    InferenceParams inference;
    TrialOptions trial;  // dt, time limit, observer, decisions
};

/// Runs the trial the settings describe: make_robot(settings.robot, layout,
/// settings.inference) against settings.human, every plan from `allocator`
/// (the caller's: settings.allocator names which kind it should be, and the
/// core cannot make the MILP one).
TrialResult run_trial(const Layout& layout, const TrialSettings& settings, Allocator& allocator);

/// Throws ParameterError when dt, the time limit or the re-plan latency is out
/// of range (parameter "dt", "time limit" or "replan latency"; the latency is
/// 0 or at least the engine's instant, 1e-9 s: a smaller one would not move
/// a re-plan past the instant it was asked at, docs/model.md §6.10).
void validate(const TrialOptions& options);
/// Throws ParameterError naming the first setting out of range: the human
/// model (for this layout), the inference, the trial and the allocator options.
void validate(const TrialSettings& settings, const Layout& layout);
/// Throws ParameterError when the options or the human model are invalid for this layout.
void validate_trial(const Layout& layout, const HumanModel& human, const TrialOptions& options);
namespace detail {
/// validate(settings, layout) but for what the Trial constructor checks itself
/// (the trial options and the human model): TrialSetup's part, so that each
/// check runs once.
void validate_beyond_trial(const TrialSettings& settings);
}  // namespace detail

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/simulation_inl.hpp"
#endif
