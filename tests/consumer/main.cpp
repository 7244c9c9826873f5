// Loads a layout, plans it with the search allocator and, when hrc was built
// with GLPK, with the MILP allocator too; both must find the same optimum.
// Usage: consumer LAYOUT.json EXPECTED_MAKESPAN

#include <hrc/allocation.hpp>
#include <hrc/error.hpp>
#include <hrc/layout.hpp>
#include <hrc/io/layout_json.hpp>
#include <hrc/problem_builder.hpp>
#if HRC_HAS_GLPK
#include <hrc/milp_allocator.hpp>
#endif

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: consumer LAYOUT.json EXPECTED_MAKESPAN\n";
        return 2;
    }
    try {
        const hrc::Layout layout = hrc::load_layout(argv[1]);
        const double expected = std::strtod(argv[2], nullptr);
        const hrc::AllocationProblem problem = hrc::make_problem(layout, hrc::LayoutState{});
        std::vector<std::unique_ptr<hrc::Allocator>> allocators;
        allocators.push_back(hrc::make_search_allocator());
#if HRC_HAS_GLPK
        allocators.push_back(hrc::make_milp_allocator());
#endif
        int failures = 0;
        for (const auto& allocator : allocators) {
            const hrc::Plan plan = allocator->solve(problem);
            const bool ok = plan.status == hrc::SolveStatus::optimal && std::abs(plan.makespan - expected) < 1e-9;
            std::cout << allocator->name() << ": makespan " << plan.makespan << " (" << hrc::to_string(plan.status)
                      << ")" << (ok ? "" : "  WRONG") << "\n";
            failures += ok ? 0 : 1;
        }
        return failures == 0 ? 0 : 1;
    } catch (const hrc::Error& e) {
        std::cerr << "consumer: " << e.what() << "\n";
        return 1;
    }
}
