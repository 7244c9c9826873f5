#pragma once
// The simulated human (docs/model.md §3): how it picks its next task. Each model
// is a small type with one job; the trial engine owns the motion, the random
// stream and the bookkeeping and asks the model only "which task next?".

#include "hrc/config.hpp"
#include "hrc/error.hpp"
#include "hrc/given_motion.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/random.hpp"

#include <array>
#include <limits>
#include <memory>
#include <string_view>
#include <vector>

namespace hrc {

enum class HumanKind {
    boltzmann,   ///< blind: next target with probability proportional to exp(-beta_choice * distance)
    sees_robot,  ///< boltzmann, but the one-agent task the robot is visibly moving to is avoided
    optimal,     ///< the human's first task of the team-optimal plan from the current state
    epsilon,     ///< optimal with probability alpha, else a uniformly random remaining task
    scripted,    ///< the first task of `script` still to do
    steering,    ///< picks as sees_robot, moves by noisy Boltzmann steps toward its pick (docs/model.md §3.11)
    trajectory,  ///< given by its motion: a recorded or live trajectory (docs/model.md §3.10)
};
/// Every kind, the default first (the order the CLI's --help lists them).
inline constexpr std::array<HumanKind, 7> all_human_kinds = {
    HumanKind::sees_robot, HumanKind::boltzmann, HumanKind::optimal,   HumanKind::epsilon,
    HumanKind::scripted,   HumanKind::steering,  HumanKind::trajectory};
std::string_view to_string(HumanKind kind);          // "sees-robot" for sees_robot
HumanKind parse_human_kind(std::string_view text);  // throws ParameterError

/// The steering human's motion (docs/model.md §3.11): at every observation step
/// it takes one step of length speed * dt in one of `headings` directions
/// (the first straight at its target), drawn with probability proportional to
/// exp(beta * V(end of the step)), V the value of goal inference (§4.1, default
/// gamma, utility and cost).
struct SteeringParams {
    double beta = 80;        // how straight it walks (docs/model.md §3.11); 0: a random walk
    double change_rate = 0;  // [1/s]: a moving human picks anew with probability 1 - exp(-rate dt) per step
    int headings = 32;       // in [3, 65536]
};

/// The settings of a built-in human model: what the CLI, the batch runner and
/// a trace's header record.
struct HumanModel {
    HumanKind kind = HumanKind::sees_robot;
    double beta_choice = 1.05;  // [1/units] (the paper's fitted value)
    /// sees-robot human: added to the distance of the one-agent task the robot
    /// is visibly moving to [units]; infinity: never chosen while another task remains.
    double avoid_penalty = std::numeric_limits<double>::infinity();
    double alpha = 0.9;             // epsilon human: probability of the optimal choice
    std::vector<TaskIndex> script;  // scripted human: task order (layout indices)
    MotionParams motion;            // Bezier deviation; motion.b = 0 gives straight lines
    SteeringParams steering;        // steering human: its steps and changes of mind
    /// trajectory human: its samples, from (0, the layout's human start), as
    /// given_motion() takes them.
    Trajectory trajectory;
    /// trajectory human: more samples will come (Trial::add_human_samples), as
    /// from a live participant; the oracle robot cannot run against it.
    bool trajectory_open = false;
    /// steering and trajectory humans: a task is reached on entering this disc
    /// around it (docs/model.md §3.10) [units].
    double reach_radius = default_reach_radius;
};

/// Whether the human is given by its motion (docs/model.md §3.10): it reaches
/// tasks by entering their discs, and its target is known in hindsight.
inline bool moves_by_samples(HumanKind kind) { return kind == HumanKind::steering || kind == HumanKind::trajectory; }

/// Throws ParameterError when a setting is out of range (beta_choice,
/// avoid_penalty, alpha, the motion); the message starts with the setting's
/// name (ParameterError::parameter).
void validate(const HumanModel& human);
/// The same, and the script must name tasks of `layout`, none twice.
void validate(const HumanModel& human, const Layout& layout);
namespace detail {
/// validate(human, layout) but for a trajectory's samples, which a trial checks
/// as it builds their motion (given_motion), once.
void validate_but_samples(const HumanModel& human, const Layout& layout);
}  // namespace detail

/// The scripted human's order from its text: task ids separated by commas,
/// every task of `layout` exactly once (a human whose order runs out would
/// stand still until the trial's time limit). `source` names the layout in
/// the message. Throws ParameterError with parameter "order".
std::vector<TaskIndex> parse_task_order(const Layout& layout, std::string_view ids, std::string_view source);

/// What a human model may see when it picks, from the engine.
class HumanContext {
public:
    virtual const Layout& layout() const = 0;
    virtual double time() const = 0;              // [s]
    virtual Vec2 position() const = 0;            // the human's, exact [units]
    virtual bool done(TaskIndex task) const = 0;  // completed already
    virtual int tasks_left() const = 0;
    /// The task the robot has been moving toward since before now (docs/model.md
    /// §3.9), or -1: what a person sees of the robot's intent.
    virtual TaskIndex robot_visible_target() const = 0;
    /// The human's first task in the team-optimal plan from the current state
    /// (-1: the plan gives the human nothing); calls the trial's allocator.
    virtual TaskIndex team_optimal_first() = 0;

protected:
    ~HumanContext() = default;
};

/// A human model: picks the next task when the human has none.
class HumanPolicy {
public:
    virtual ~HumanPolicy() = default;
    virtual std::string_view name() const = 0;
    virtual std::unique_ptr<HumanPolicy> clone() const = 0;
    /// The next target, a task not done; -1: nothing to do now (the human
    /// stands and looks again when a task is completed). Random draws come
    /// from `rng` only, so that a trial is a function of its seed.
    virtual TaskIndex pick(HumanContext& context, SplitMix64& rng) = 0;
};

/// docs/model.md §3.2, §3.9: next task with probability proportional to
/// exp(-beta (d + penalty)); the penalty applies to the one-agent task the
/// robot is visibly moving to when `sees_robot`, unless it is the only task left.
class BoltzmannHuman final : public HumanPolicy {
public:
    BoltzmannHuman(double beta_choice, bool sees_robot, double avoid_penalty)
        : beta_(beta_choice), sees_robot_(sees_robot), penalty_(avoid_penalty) {}
    std::string_view name() const override { return sees_robot_ ? "sees-robot" : "boltzmann"; }
    std::unique_ptr<HumanPolicy> clone() const override { return std::make_unique<BoltzmannHuman>(*this); }
    TaskIndex pick(HumanContext& context, SplitMix64& rng) override;

private:
    double beta_;
    bool sees_robot_;
    double penalty_;
    std::vector<double> weights_;  // reused: a pick happens at every task
};

/// docs/model.md §3.3: the human's first task of the team-optimal plan.
class OptimalHuman final : public HumanPolicy {
public:
    std::string_view name() const override { return "optimal"; }
    std::unique_ptr<HumanPolicy> clone() const override { return std::make_unique<OptimalHuman>(*this); }
    TaskIndex pick(HumanContext& context, SplitMix64&) override { return context.team_optimal_first(); }
};

/// docs/model.md §3.4: optimal with probability alpha, else a uniformly random remaining task.
class EpsilonHuman final : public HumanPolicy {
public:
    explicit EpsilonHuman(double alpha) : alpha_(alpha) {}
    std::string_view name() const override { return "epsilon"; }
    std::unique_ptr<HumanPolicy> clone() const override { return std::make_unique<EpsilonHuman>(*this); }
    TaskIndex pick(HumanContext& context, SplitMix64& rng) override;

private:
    double alpha_;
    std::vector<double> weights_;
};

/// docs/model.md §3.5: the first task of a fixed order still to do.
class ScriptedHuman final : public HumanPolicy {
public:
    explicit ScriptedHuman(std::vector<TaskIndex> order) : order_(std::move(order)) {}
    std::string_view name() const override { return "scripted"; }
    std::unique_ptr<HumanPolicy> clone() const override { return std::make_unique<ScriptedHuman>(*this); }
    TaskIndex pick(HumanContext& context, SplitMix64&) override {
        for (TaskIndex t : order_)
            if (!context.done(t)) return t;
        return -1;
    }

private:
    std::vector<TaskIndex> order_;
};

/// The built-in model the settings describe (motion aside: that is the engine's).
std::unique_ptr<HumanPolicy> make_human(const HumanModel& model);

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/humans_inl.hpp"
#endif
