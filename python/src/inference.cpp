// Goal inference (docs/model.md §4): a belief updated by hand, and hrc infer.

#include "bindings.hpp"

#include "hrc/inference.hpp"

namespace hrc::python {

void bind_inference(py::module_& m) {
    py::class_<GoalInference>(m, "GoalInference", "Boltzmann goal inference over goals (docs/model.md §4).")
        .def(py::init([](py::object layout, py::object params) {
                 return GoalInference(task_positions(layout_argument(layout, "layout")),
                                      inference_params(dict_argument(params, "params")));
             }),
             py::arg("layout"), py::arg("params") = py::dict(), "every task of the layout a goal, uniform")
        .def(
            "observe",
            [](GoalInference& g, py::object from, py::object to) {
                g.observe(point_argument(from, "from_"), point_argument(to, "to"));
            },
            py::arg("from_"), py::arg("to"), "one observed step (docs/model.md §4.2, §4.3)")
        .def(
            "remove",
            [](GoalInference& g, py::object goal) {
                g.remove(task_index_argument(goal, "remove(goal)", g.posterior().size()));
            },
            py::arg("goal"), "a completed task leaves the belief (§4.4)")
        .def("restart", &GoalInference::restart, "uniform over the goals still active (§4.4)")
        .def_property_readonly(
            "posterior",
            [](const GoalInference& g) {
                const auto p = g.posterior();
                return py::array_t<double>(static_cast<py::ssize_t>(p.size()), p.data());
            },
            "P(goal | the steps observed), a numpy array over the layout's tasks (a copy)")
        .def_property_readonly("map_goal", &GoalInference::map_goal,
                               "the most probable goal's layout index (-1: no goal left)");
    m.def(
        "infer",
        [](py::object layout_arg, py::object trajectory, py::object params) {
            const Layout& layout = layout_argument(layout_arg, "layout");
            std::vector<Vec2> positions;
            for (const TrajectoryPoint& p : trajectory_argument(trajectory, "trajectory")) positions.push_back(p.pos);
            const std::vector<Vec2> goals = task_positions(layout);
            const InferenceParams p = inference_params(dict_argument(params, "params"));
            BeliefTrace trace;
            {
                py::gil_scoped_release release;
                trace = infer_trajectory(goals, positions, p);
            }
            py::array_t<double> out({static_cast<py::ssize_t>(trace.steps()), static_cast<py::ssize_t>(goals.size())});
            std::copy(trace.posterior.begin(), trace.posterior.end(), out.mutable_data());
            return out;
        },
        py::arg("layout"), py::arg("trajectory"), py::arg("params") = py::dict(),
        "the posterior after every point of a trajectory, as hrc infer (rows: points, columns: the layout's tasks)");
}

}  // namespace hrc::python
