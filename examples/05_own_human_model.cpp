// 05: a human model of your own, run against the paper's robots (docs/model.md §3).
//
// This person always walks to the task farthest from the robot: a simple
// "stay out of its way" strategy. Each robot is tried on the same layout and
// seed; the trial engine, the robots and the metrics are hrc's.

#include <hrc/hrc.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

class KeepsAway final : public hrc::HumanPolicy {
public:
    std::string_view name() const override { return "keeps-away"; }
    std::unique_ptr<hrc::HumanPolicy> clone() const override { return std::make_unique<KeepsAway>(*this); }
    hrc::TaskIndex pick(hrc::HumanContext& c, hrc::SplitMix64&) override {
        const hrc::Layout& layout = c.layout();
        const hrc::TaskIndex near_robot = c.robot_visible_target();
        hrc::TaskIndex best = -1;
        double best_d = -1;
        for (std::size_t t = 0; t < layout.tasks.size(); ++t) {
            const auto i = static_cast<hrc::TaskIndex>(t);
            if (c.done(i)) continue;
            const hrc::Vec2 robot_goal = near_robot >= 0 ? layout.tasks[static_cast<std::size_t>(near_robot)].pos : layout.robot;
            const double d = (layout.tasks[t].pos - robot_goal).norm();
            if (d > best_d) best_d = d, best = i;
        }
        return best;
    }
};

}  // namespace

int main() {
    try {
        hrc::Layout layout;
        layout.human = {0, 0};
        layout.robot = {9, 9};
        layout.tasks = {{"a", hrc::TaskKind::single, {1, 8}}, {"b", hrc::TaskKind::single, {8, 1}},
                        {"c", hrc::TaskKind::joint, {5, 5}}, {"d", hrc::TaskKind::single, {2, 2}}};
        hrc::validate_layout(layout);
        auto allocator = hrc::make_search_allocator();
        hrc::MotionParams motion;  // the paper's Bezier deviation
        int failures = 0;
        for (hrc::RobotKind kind : hrc::all_robot_kinds) {
            const auto robot = hrc::make_robot(kind, layout);
            const hrc::TrialResult r = hrc::run_trial(layout, *robot, KeepsAway{}, motion, 1, *allocator);
            std::printf("%-8s  %6.2f s  robot did %d single tasks, human %d, %d re-plans\n",
                        std::string(hrc::to_string(kind)).c_str(), r.completion_time, r.robot_single, r.human_single,
                        r.replans);
            failures += r.status == hrc::TrialStatus::ok ? 0 : 1;
        }
        return failures;
    } catch (const hrc::Error& e) {
        std::cerr << "own_human: " << e.what() << "\n";
        return 1;
    }
}
