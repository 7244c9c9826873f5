// 04: a robot policy of your own, run through hrc's batch runner (docs/model.md §6, §8).
//
// "Patient" re-plans like the reactive robot, but only at the human's
// arrivals at joint tasks. It takes the bayesian robot's place in the paper's
// design (same participants, layouts and seeds), so its mean completion time
// sits beside the paper's robots'. Usage: own_policy LAYOUT_DIR

#include <hrc/hrc.hpp>
#include <hrc/io/layout_json.hpp>  // hrc::io: reading layout files

#include <cstdio>
#include <iostream>
#include <map>
#include <string>

namespace {

class Patient final : public hrc::ReplanPolicy {
public:
    std::string_view name() const override { return "patient"; }
    std::unique_ptr<hrc::ReplanPolicy> clone() const override { return std::make_unique<Patient>(*this); }
    void on_human_arrived(hrc::ReplanContext& c, hrc::TaskIndex task) override {
        if (hrc::is_joint(c.layout().tasks[static_cast<std::size_t>(task)])) c.replan();
    }
};

// A small hand-made set when no folder is given, so the example runs anywhere.
std::vector<hrc::NamedLayout> small_set() {
    hrc::Layout a;
    a.human = {0, 0};
    a.robot = {10, 0};
    a.tasks = {{"t1", hrc::TaskKind::single, {2, 3}}, {"t2", hrc::TaskKind::joint, {5, 5}},
               {"t3", hrc::TaskKind::single, {8, 2}}, {"t4", hrc::TaskKind::single, {5, -3}}};
    hrc::Layout b = a;
    b.tasks[1].pos = {5, 1};
    b.tasks[3].kind = hrc::TaskKind::joint;
    return {{"a", a}, {"b", b}};
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::vector<hrc::NamedLayout> layouts = argc > 1 ? hrc::load_layout_dir(argv[1]) : small_set();
        hrc::ExperimentSettings settings;  // the paper's design, hrc's default human
        settings.participants = 8;
        const std::vector<hrc::TrialSpec> trials = hrc::make_trials(settings, layouts);

        // Ours in the bayesian robot's slot; the paper's robots elsewhere.
        const hrc::PolicyFactory policies = [&](const hrc::TrialSpec& spec, const hrc::Layout& layout) {
            return spec.robot == hrc::RobotKind::bayesian ? std::unique_ptr<hrc::ReplanPolicy>(new Patient)
                                                          : hrc::make_robot(spec.robot, layout, settings.inference);
        };
        std::map<std::string, std::pair<double, int>> by_robot;  // sum of times, trials
        hrc::RunCallbacks callbacks;
        callbacks.on_row = [&](std::size_t, const hrc::TrialRow& row) {
            auto& [sum, n] = by_robot[row.robot];
            sum += row.result.completion_time;
            ++n;
        };
        const std::size_t done = hrc::run_trials(
            settings, layouts, trials, hrc::available_cpus(), [] { return hrc::make_search_allocator(); }, callbacks,
            policies);
        for (const auto& [robot, s] : by_robot)
            std::printf("%-8s %4d trials, mean completion time %.3f s\n", robot.c_str(), s.second, s.first / s.second);
        return done == trials.size() && by_robot.count("patient") ? 0 : 1;
    } catch (const hrc::Error& e) {
        std::cerr << "own_policy: " << e.what() << "\n";
        return 1;
    }
}
