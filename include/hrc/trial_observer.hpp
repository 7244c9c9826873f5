#pragma once
// What a running trial reports as it goes (docs/trace.md): events, step
// boundaries and plans. The engine knows no file format; hrc::io's
// TraceWriter (hrc/io/trace.hpp) turns these into the JSON Lines trace.

#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/replanner.hpp"

#include <span>
#include <string_view>

namespace hrc {

enum class TrialEventKind {
    human_target,  ///< the human picked `task`
    robot_target,  ///< the robot heads for `task`
    complete,      ///< `task` was completed `by` human, robot or both
    wait,          ///< `by` arrived at joint `task` and waits for the other
    vanished,      ///< the human's target `task` was completed by the robot
    deadlock,      ///< both wait on different joint tasks; `task` is the human's
};
std::string_view to_string(TrialEventKind kind);
TrialEventKind parse_trial_event_kind(std::string_view text);  // throws ParameterError

enum class Actor { none, human, robot, both };
std::string_view to_string(Actor actor);  // "" for none
Actor parse_actor(std::string_view text);  // "" is none; throws ParameterError

struct TrialEvent {
    double t = 0;  // [s], exact (not on the step grid)
    TrialEventKind kind = TrialEventKind::complete;
    TaskIndex task = -1;
    Actor by = Actor::none;
    Vec2 human = Vec2::Zero(), robot = Vec2::Zero();  // both positions at t [units]
};

/// The state at a step boundary t_k = k dt (docs/model.md §2.6).
struct TrialStep {
    double t = 0;                                     // [s]
    Vec2 human = Vec2::Zero(), robot = Vec2::Zero();  // [units]
    TaskIndex human_target = -1, robot_target = -1;   // -1: none
    bool human_waiting = false, robot_waiting = false;
    std::span<const double> belief;  // the robot's, over the layout's tasks (empty: none)
    std::span<const char> done;      // per layout task
};

class TrialObserver {
public:
    virtual ~TrialObserver() = default;
    virtual void on_event(const TrialEvent&) {}
    virtual void on_step(const TrialStep&) {}
    virtual void on_replan(const ReplanRecord&) {}
    /// What the engine tells its Replanner, just before each update: fed to a
    /// Replanner of one's own, these inputs reproduce the trial's every plan.
    virtual void on_replanner_input(const ReplanInput&) {}
};

}  // namespace hrc
