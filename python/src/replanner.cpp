// The online re-planner a robot's own code runs (docs/model.md §6.9).

#include "bindings.hpp"

#include "hrc/replanner.hpp"

namespace hrc::python {

void bind_replanner(py::module_& m) {
    py::class_<ReplanOutput>(m, "ReplanOutput", "what the robot should do next (Replanner.update)")
        .def_property_readonly("status", [](const ReplanOutput& o) { return std::string(to_string(o.status)); })
        .def_property_readonly("reason", [](const ReplanOutput& o) { return std::string(to_string(o.reason)); })
        .def_readonly("replans", &ReplanOutput::replans)
        .def_readonly("robot_target", &ReplanOutput::robot_target)
        .def_readonly("robot_sequence", &ReplanOutput::robot_sequence)
        .def_readonly("human_sequence", &ReplanOutput::human_sequence)
        .def_readonly("makespan", &ReplanOutput::makespan)
        .def_readonly("belief", &ReplanOutput::belief)
        .def_readonly("map_goal", &ReplanOutput::map_goal)
        .def_readonly("replan_ready_at", &ReplanOutput::replan_ready_at);
    py::class_<Replanner>(m, "Replanner", "the online re-planner a robot's own code runs (docs/model.md §6.9)")
        .def(py::init(
                 [](const Layout& layout, const std::string& robot, const py::dict& inference, double replan_latency) {
                     ReplannerOptions options;
                     options.inference = inference_params(inference);
                     options.replan_latency = replan_latency;
                     return Replanner(layout, parse_robot_kind(robot), options);
                 }),
             py::arg("layout"), py::arg("robot"), py::arg("inference") = py::dict(), py::arg("replan_latency") = 0.0)
        .def(
            "update",
            [](Replanner& r, double time, py::sequence human, py::sequence robot, const std::vector<TaskIndex>& done,
               const std::string& human_activity, bool robot_waiting, std::optional<TaskIndex> human_goal,
               bool observation) {
                ReplanInput in;
                in.time = time;
                in.human = vec2(human);
                in.robot = vec2(robot);
                in.done = done;
                in.human_activity = parse_human_activity(human_activity);
                in.robot_waiting = robot_waiting;
                in.human_goal = human_goal;
                in.observation = observation;
                ReplanOutput out;
                {
                    py::gil_scoped_release release;
                    r.update(in, out);
                }
                return out;
            },
            py::arg("time"), py::arg("human"), py::arg("robot"), py::arg("done") = std::vector<TaskIndex>{},
            py::arg("human_activity") = "moving", py::arg("robot_waiting") = false, py::arg("human_goal") = py::none(),
            py::arg("observation") = true, "what the robot knows now -> what it should do (ReplanOutput)");
}

}  // namespace hrc::python
