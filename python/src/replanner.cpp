// The online re-planner a robot's own code runs (docs/model.md §6.9).

#include "bindings.hpp"

#include "hrc/replanner.hpp"

#include <mutex>

namespace hrc::python {

namespace {

// A Replanner for Python: update runs without the GIL, so two Python threads
// could update one Replanner at once; they take turns instead.
struct PythonReplanner {
    Replanner replanner;
    std::mutex busy;
};

}  // namespace

void bind_replanner(py::module_& m) {
    py::class_<ReplanOutput>(m, "ReplanOutput", "What the robot should do next (Replanner.update).")
        .def(py::init([]() -> ReplanOutput* {
                 throw ArgumentTypeError("ReplanOutput: Replanner.update's result, not made by hand");
             }),
             "not made by hand: Replanner.update returns one")
        .def_property_readonly(
            "status", [](const ReplanOutput& o) { return std::string(to_string(o.status)); },
            "what the update did: replanned, kept, finished, ...")
        .def_property_readonly(
            "reason", [](const ReplanOutput& o) { return std::string(to_string(o.reason)); },
            "why the last plan was made")
        .def_readonly("replans", &ReplanOutput::replans, "re-plans so far")
        .def_readonly("robot_target", &ReplanOutput::robot_target, "the robot's task now, a layout index (-1: none)")
        .def_readonly("robot_sequence", &ReplanOutput::robot_sequence, "the robot's part of the plan (layout indices)")
        .def_readonly("human_sequence", &ReplanOutput::human_sequence, "the human's part of the plan (layout indices)")
        .def_readonly("makespan", &ReplanOutput::makespan, "the plan's makespan from now [s]")
        .def_readonly("belief", &ReplanOutput::belief, "the bayesian robot's belief over the tasks (empty: none)")
        .def_readonly("map_goal", &ReplanOutput::map_goal, "the belief's most probable goal (-1: none)")
        .def_readonly("replan_ready_at", &ReplanOutput::replan_ready_at,
                      "when the re-plan being computed takes effect [s] (docs/model.md §6.10)");
    py::class_<PythonReplanner>(m, "Replanner", "The online re-planner a robot's own code runs (docs/model.md §6.9).")
        .def(py::init([](py::object layout, py::object robot, py::object inference, py::object replan_latency) {
                 ReplannerOptions options;
                 options.inference = inference_params(dict_argument(inference, "inference"));
                 options.replan_latency = number_argument(replan_latency, "replan_latency");
                 const RobotKind kind = parse_kind(parse_robot_kind, string_argument(robot, "robot"));
                 return new PythonReplanner{Replanner(layout_argument(layout, "layout"), kind, options), {}};
             }),
             py::arg("layout"), py::arg("robot"), py::arg("inference") = py::dict(), py::arg("replan_latency") = 0.0,
             "a re-planner for the robot (fixed, reactive, oracle or bayesian) on the layout")
        .def(
            "update",
            [](PythonReplanner& r, py::object time, py::object human, py::object robot, py::object done,
               py::object human_activity, py::object robot_waiting, py::object human_goal, py::object observation) {
                const std::size_t tasks = r.replanner.layout().tasks.size();
                ReplanInput in;
                in.time = number_argument(time, "time");
                in.human = point_argument(human, "human");
                in.robot = point_argument(robot, "robot");
                in.done = index_list_argument(done, "done", tasks);
                in.human_activity = parse_kind(parse_human_activity, string_argument(human_activity, "human_activity"));
                in.robot_waiting = bool_argument(robot_waiting, "robot_waiting");
                if (!human_goal.is_none()) in.human_goal = task_index_argument(human_goal, "human_goal", tasks);
                in.observation = bool_argument(observation, "observation");
                ReplanOutput out;
                {
                    py::gil_scoped_release release;
                    std::lock_guard lock(r.busy);
                    r.replanner.update(in, out);
                }
                return out;
            },
            py::arg("time"), py::arg("human"), py::arg("robot"), py::arg("done") = py::tuple(),
            py::arg("human_activity") = "moving", py::arg("robot_waiting") = false, py::arg("human_goal") = py::none(),
            py::arg("observation") = true, "what the robot knows now -> what it should do (ReplanOutput)");
}

}  // namespace hrc::python
