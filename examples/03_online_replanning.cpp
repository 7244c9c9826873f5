// 03: a robot's online re-planning loop (docs/model.md §6.9).
//
// A robot's own control loop, fed here by a simulated person who walks to the
// nearest task and waits at joint ones. Every 0.05 s the loop tells the
// Replanner what the robot sees and sends the robot where it says.
//
//   c++ -std=c++20 -I include $(pkg-config --cflags eigen3) examples/03_online_replanning.cpp -o online

#include <hrc/hrc.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>

namespace {

hrc::Layout kitchen() {
    hrc::Layout layout;
    layout.name = "kitchen";
    layout.human = {0, 0};
    layout.robot = {8, 0};
    layout.tasks = {{"sink", hrc::TaskKind::single, {1, 3}},
                    {"table", hrc::TaskKind::joint, {4, 4}},
                    {"oven", hrc::TaskKind::single, {7, 3}},
                    {"shelf", hrc::TaskKind::single, {2, -2}}};
    return layout;
}

// Moves `from` toward `to` by at most `step`; true on arrival.
bool walk(hrc::Vec2& from, const hrc::Vec2& to, double step) {
    const hrc::Vec2 d = to - from;
    if (d.norm() <= step) {
        from = to;
        return true;
    }
    from += d * (step / d.norm());
    return false;
}

}  // namespace

int main() {
    try {
        const hrc::Layout layout = kitchen();
        hrc::Replanner replanner(layout, hrc::RobotKind::bayesian);
        const double dt = 0.05, speed = layout.speed;

        hrc::ReplanInput in;
        in.human = layout.human;
        in.robot = layout.robot;
        in.human_activity = hrc::HumanActivity::idle;
        hrc::ReplanOutput out;
        replanner.update(in, out);  // the initial plan

        auto is_done = [&](hrc::TaskIndex t) { return std::count(in.done.begin(), in.done.end(), t) > 0; };
        auto pos = [&](hrc::TaskIndex t) { return layout.tasks[static_cast<std::size_t>(t)].pos; };
        auto joint = [&](hrc::TaskIndex t) { return hrc::is_joint(layout.tasks[static_cast<std::size_t>(t)]); };
        // The person's first goal, by name: a typo would throw, not pick another task.
        hrc::TaskIndex human_goal = hrc::task_index(layout, "shelf");
        in.human_activity = hrc::HumanActivity::moving;

        for (int k = 1; in.done.size() < layout.tasks.size() && k < 10000; ++k) {
            in.time = k * dt;
            // The world moves: the person toward its goal, the robot toward its target.
            const bool human_there = human_goal >= 0 && walk(in.human, pos(human_goal), speed * dt);
            const bool robot_there = out.robot_target >= 0 && walk(in.robot, pos(out.robot_target), speed * dt);
            const hrc::TaskIndex target = out.robot_target;
            if (human_there && !joint(human_goal) && !is_done(human_goal)) in.done.push_back(human_goal);
            if (robot_there && !joint(target) && !is_done(target)) in.done.push_back(target);
            if (human_there && robot_there && human_goal == target && joint(target) && !is_done(target))
                in.done.push_back(target);  // a joint task needs both there
            in.robot_waiting = robot_there && joint(target) && !is_done(target);
            in.human_activity = human_there && joint(human_goal) && !is_done(human_goal) ? hrc::HumanActivity::waiting
                                                                                          : hrc::HumanActivity::moving;
            if (human_goal >= 0 && is_done(human_goal)) {  // the person picks the nearest task left
                human_goal = -1;
                double best = 1e300;
                for (std::size_t t = 0; t < layout.tasks.size(); ++t) {
                    const auto i = static_cast<hrc::TaskIndex>(t);
                    if (!is_done(i) && (pos(i) - in.human).norm() < best) best = (pos(i) - in.human).norm(), human_goal = i;
                }
                in.human_activity = human_goal >= 0 ? hrc::HumanActivity::moving : hrc::HumanActivity::idle;
            }

            if (replanner.update(in, out) == hrc::ReplanStatus::replanned) {
                std::printf("t = %5.2f s  re-plan (%s): robot", in.time, std::string(hrc::to_string(out.reason)).c_str());
                for (hrc::TaskIndex t : out.robot_sequence) std::printf(" %s", layout.tasks[static_cast<std::size_t>(t)].id.c_str());
                std::printf(", human");
                for (hrc::TaskIndex t : out.human_sequence) std::printf(" %s", layout.tasks[static_cast<std::size_t>(t)].id.c_str());
                std::printf("; the person most likely heads for %s\n",
                            out.map_goal >= 0 ? layout.tasks[static_cast<std::size_t>(out.map_goal)].id.c_str() : "-");
            }
        }
        std::printf("all %zu tasks done at t = %.2f s\n", in.done.size(), in.time);
        return in.done.size() == layout.tasks.size() ? 0 : 1;
    } catch (const hrc::Error& e) {
        std::cerr << "online: " << e.what() << "\n";
        return 1;
    }
}
