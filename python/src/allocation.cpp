// hrc allocate: the team's optimal allocation from a state (docs/model.md §5).

#include "bindings.hpp"

#include "hrc/io/plan_json.hpp"
#include "hrc/problem_builder.hpp"

namespace hrc::python {

void bind_allocation(py::module_& m) {
    m.def(
        "allocate",
        [](const Layout& layout, const std::string& allocator, double time_limit, const std::vector<std::string>& done,
           std::optional<std::string> human_first, std::optional<std::string> robot_first,
           std::optional<py::sequence> human_pos, std::optional<py::sequence> robot_pos) {
            LayoutState state;
            for (const auto& id : done) state.done.push_back(require_task(layout, id, "done"));
            if (human_first) state.first[0] = require_task(layout, *human_first, "human_first");
            if (robot_first) state.first[1] = require_task(layout, *robot_first, "robot_first");
            if (human_pos) state.position[0] = vec2(*human_pos);
            if (robot_pos) state.position[1] = vec2(*robot_pos);
            auto solver = named_allocator(allocator, time_limit);
            const AllocationProblem problem = make_problem(layout, state);
            Plan plan;
            {
                py::gil_scoped_release release;
                plan = solver->solve(problem);
            }
            return json_loads(plan_json(layout, plan, solver->name()));
        },
        py::arg("layout"), py::arg("allocator") = "search", py::arg("time_limit") = AllocatorOptions{}.time_limit,
        py::arg("done") = std::vector<std::string>{}, py::arg("human_first") = py::none(),
        py::arg("robot_first") = py::none(), py::arg("human_pos") = py::none(), py::arg("robot_pos") = py::none(),
        "the team's optimal allocation from a state, as hrc allocate prints it (a dict)");
}

}  // namespace hrc::python
