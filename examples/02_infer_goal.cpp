// 02: infer a person's goal from the points you observe (docs/model.md §4).
//
// Three tasks; a person walks from (0, 0) bending toward the one at (2, 6).
// After every observed step the belief over the three goals sharpens.
//
//   c++ -std=c++20 -I include $(pkg-config --cflags eigen3) examples/02_infer_goal.cpp -o infer_goal

#include <hrc/hrc.hpp>

#include <cstdio>
#include <vector>

int main() {
    const std::vector<hrc::Vec2> goals = {{-4, 4}, {2, 6}, {6, 1}};
    hrc::GoalInference inference(goals);  // uniform prior, the paper's parameters

    // Where the person was seen, every 0.05 s.
    const std::vector<hrc::Vec2> seen = {{0, 0}, {0.1, 0.3}, {0.2, 0.62}, {0.33, 0.95}, {0.45, 1.3}, {0.6, 1.62}};
    for (std::size_t k = 1; k < seen.size(); ++k) {
        inference.observe(seen[k - 1], seen[k]);
        const auto p = inference.posterior();
        std::printf("after step %zu: P = %.3f %.3f %.3f, most likely goal %d\n", k, p[0], p[1], p[2],
                    inference.map_goal());
    }
    return inference.map_goal() == 1 ? 0 : 1;
}
