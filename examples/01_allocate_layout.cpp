// 01: allocate a layout built in code (docs/model.md §5).
//
// Five tasks, one of them joint; the search allocator finds the team's plan
// with the shortest makespan (then the smallest total completion time).
//
//   c++ -std=c++20 -I include $(pkg-config --cflags eigen3) examples/01_allocate_layout.cpp -o allocate

#include <hrc/hrc.hpp>

#include <cstdio>
#include <iostream>

int main() {
    try {
        hrc::Layout layout;
        layout.name = "workshop";
        layout.human = {0, 0};
        layout.robot = {10, 0};
        layout.tasks = {{"drill", hrc::TaskKind::single, {2, 4}},   {"paint", hrc::TaskKind::single, {8, 5}},
                        {"lift", hrc::TaskKind::joint, {5, 8}},     {"sort", hrc::TaskKind::single, {1, -3}},
                        {"pack", hrc::TaskKind::single, {9, -2}}};
        hrc::validate_layout(layout);  // throws hrc::InputError naming what is wrong

        const auto allocator = hrc::make_search_allocator();
        const hrc::Plan plan = allocator->solve(hrc::make_problem(layout));
        std::printf("status %s, makespan %.4f s, total %.4f s\n", std::string(hrc::to_string(plan.status)).c_str(),
                    plan.makespan, plan.total);
        for (hrc::Agent agent : hrc::agents) {
            std::printf("%s:", std::string(hrc::to_string(agent)).c_str());
            for (hrc::TaskIndex t : plan.of(agent)) std::printf(" %s", layout.tasks[static_cast<std::size_t>(t)].id.c_str());
            std::printf("\n");
        }
        // The joint task is in both sequences.
        const hrc::TaskIndex lift = hrc::task_index(layout, "lift");  // throws on an unknown id
        for (const hrc::TaskCompletion& c : plan.completion)
            if (c.task == lift) std::printf("lift done together at %.4f s\n", c.time);
        return plan.status == hrc::SolveStatus::optimal ? 0 : 1;
    } catch (const hrc::Error& e) {
        std::cerr << "allocate: " << e.what() << "\n";
        return 1;
    }
}
