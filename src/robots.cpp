// The four robots of docs/model.md §6. Each decides only when to re-plan and what it
// tells the allocator about the human; the engine does the rest (motion,
// dropping completed tasks, the deadlock rule).

#include "hrc/error.hpp"
#include "hrc/simulation.hpp"

namespace hrc {
namespace {

// Plans once; re-plans only when its own sequence is empty while tasks remain
// (the engine already dropped tasks the human completed, so it "moves on").
class FixedRobot final : public RobotPolicy {
public:
    std::unique_ptr<RobotPolicy> clone() const override { return std::make_unique<FixedRobot>(*this); }
    std::string_view name() const override { return "fixed"; }
    void on_tasks_completed(TrialView& trial, const std::vector<TaskIndex>&) override {
        if (trial.robot_sequence().empty() && trial.tasks_left() > 0) trial.replan();
    }
};

// Re-plans whenever the human arrives at a task, with the human's state as it is then.
class ReactiveRobot final : public RobotPolicy {
public:
    std::unique_ptr<RobotPolicy> clone() const override { return std::make_unique<ReactiveRobot>(*this); }
    std::string_view name() const override { return "reactive"; }
    void on_human_arrived(TrialView& trial, TaskIndex) override { trial.replan(); }
};

// Knows each pick of the human the moment it is made.
class OracleRobot final : public RobotPolicy {
public:
    std::unique_ptr<RobotPolicy> clone() const override { return std::make_unique<OracleRobot>(*this); }
    std::string_view name() const override { return "oracle"; }
    void on_human_picked(TrialView& trial, TaskIndex target) override { trial.replan(target); }
};

// Infers the human's goal from its motion (docs/model.md §4, §6.5) and re-plans when the
// MAP goal is strictly more probable than the plan's first task for the human.
class BayesianRobot final : public RobotPolicy {
public:
    std::unique_ptr<RobotPolicy> clone() const override { return std::make_unique<BayesianRobot>(*this); }
    BayesianRobot(const Layout& layout, const InferenceParams& params) : inference_(goals(layout), params) {}
    std::string_view name() const override { return "bayesian"; }
    bool reports_error_rate() const override { return true; }
    std::span<const double> belief() const override { return inference_.posterior(); }

    void on_tasks_completed(TrialView&, const std::vector<TaskIndex>& tasks) override {
        for (TaskIndex t : tasks) inference_.remove(t);
    }
    void on_human_arrived(TrialView& trial, TaskIndex) override {
        inference_.restart();
        trial.replan();
    }
    void on_step(TrialView& trial, Vec2 previous, Vec2 current) override {
        inference_.observe(previous, current);
        if (trial.human_waiting() || trial.human_target() < 0) return;
        const int map = inference_.map_goal();
        trial.record_inference_step(map != trial.human_target());
        if (map < 0) return;
        const auto& p = inference_.posterior();
        const TaskIndex planned = trial.planned_human_first();
        const double p_planned = planned >= 0 ? p[static_cast<std::size_t>(planned)] : 0.0;
        if (p[static_cast<std::size_t>(map)] > p_planned) trial.replan(map);
    }

private:
    static std::vector<Vec2> goals(const Layout& layout) {
        std::vector<Vec2> g;
        for (const Task& t : layout.tasks) g.push_back(t.pos);
        return g;
    }
    GoalInference inference_;
};

}  // namespace

std::unique_ptr<RobotPolicy> make_robot(RobotKind kind, const Layout& layout, const InferenceParams& inference) {
    switch (kind) {
        case RobotKind::fixed: return std::make_unique<FixedRobot>();
        case RobotKind::reactive: return std::make_unique<ReactiveRobot>();
        case RobotKind::oracle: return std::make_unique<OracleRobot>();
        case RobotKind::bayesian: return std::make_unique<BayesianRobot>(layout, inference);
    }
    throw ParameterError("unknown robot kind");
}

}  // namespace hrc
