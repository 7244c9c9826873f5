// hrc allocate: the team's optimal allocation from a state (docs/model.md §5).

#include "bindings.hpp"

#include "hrc/io/plan_json.hpp"
#include "hrc/problem_builder.hpp"

namespace hrc::python {

void bind_allocation(py::module_& m) {
    m.def(
        "allocate",
        [](py::object layout_arg, py::object allocator, py::object time_limit, py::object done, py::object human_first,
           py::object robot_first, py::object human_pos, py::object robot_pos) {
            const Layout& layout = layout_argument(layout_arg, "layout");
            LayoutState state;
            for (const auto& id : string_list_argument(done, "done"))
                state.done.push_back(require_task(layout, id, "done"));
            if (!human_first.is_none())
                state.first[0] = require_task(layout, string_argument(human_first, "human_first"), "human_first");
            if (!robot_first.is_none())
                state.first[1] = require_task(layout, string_argument(robot_first, "robot_first"), "robot_first");
            if (!human_pos.is_none()) state.position[0] = point_argument(human_pos, "human_pos");
            if (!robot_pos.is_none()) state.position[1] = point_argument(robot_pos, "robot_pos");
            auto solver =
                named_allocator(string_argument(allocator, "allocator"), number_argument(time_limit, "time_limit"));
            const AllocationProblem problem = make_problem(layout, state);
            Plan plan;
            {
                py::gil_scoped_release release;
                plan = solver->solve(problem);
            }
            return json_loads(plan_json(layout, plan, solver->name()));
        },
        py::arg("layout"), py::arg("allocator") = "search", py::arg("time_limit") = AllocatorOptions{}.time_limit,
        py::arg("done") = py::tuple(), py::arg("human_first") = py::none(), py::arg("robot_first") = py::none(),
        py::arg("human_pos") = py::none(), py::arg("robot_pos") = py::none(),
        "the team's optimal allocation from a state, as hrc allocate prints it (a dict)");
}

}  // namespace hrc::python
