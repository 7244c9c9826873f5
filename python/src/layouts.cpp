// Layouts and their tasks, from a file or JSON text (docs/model.md §1).

#include "bindings.hpp"

#include "hrc/io/layout_json.hpp"

namespace hrc::python {

void bind_layouts(py::module_& m) {
    py::class_<Task>(m, "Task", "A task of a layout: its id, whether it is joint, its position.")
        .def(py::init([]() -> Task* { throw ArgumentTypeError("Task: a layout's, not made by hand (Layout.tasks)"); }),
             "not made by hand: a Layout's tasks are its")
        .def_readonly("id", &Task::id, "the task's id in its layout file")
        .def_property_readonly(
            "joint", [](const Task& t) { return is_joint(t); }, "whether both agents must be there to complete it")
        .def_property_readonly(
            "pos", [](const Task& t) { return point(t.pos); }, "its position (x, y) [units]")
        .def("__repr__", [](const Task& t) {
            return "Task(" + t.id + ", " + (is_joint(t) ? "joint" : "single") + ", (" + number(t.pos.x()) + ", " +
                   number(t.pos.y()) + "))";
        });
    py::class_<Layout>(m, "Layout", "A planar layout (docs/model.md §1): load_layout, parse_layout, stimulus.")
        .def(py::init([]() -> Layout* {
                 throw ArgumentTypeError(
                     "Layout: made by hrc.load_layout, hrc.parse_layout, hrc.layout_from_dict or "
                     "hrc.stimulus, not by hand");
             }),
             "not made by hand: load_layout, parse_layout, layout_from_dict and stimulus make one")
        .def_readonly("name", &Layout::name, "the layout's name (its file's, or the JSON's \"name\")")
        .def_readonly("speed", &Layout::speed, "both agents' speed [units/s]")
        .def_property_readonly(
            "human", [](const Layout& l) { return point(l.human); }, "the human's start (x, y)")
        .def_property_readonly(
            "robot", [](const Layout& l) { return point(l.robot); }, "the robot's start (x, y)")
        .def_readonly("tasks", &Layout::tasks, "its tasks, in layout index order (a copy)")
        .def(
            "task_index",
            [](const Layout& l, py::object id) { return task_index(l, string_argument(id, "task_index(id)")); },
            py::arg("id"), "the layout index of the task with this id (InputError when there is none)")
        .def(
            "to_json", [](const Layout& l) { return layout_to_json(l); }, "the layout in its file format")
        .def("__repr__",
             [](const Layout& l) { return "Layout(" + l.name + ", " + std::to_string(l.tasks.size()) + " tasks)"; })
        .def(py::pickle(
            [](const Layout& l) {  // the fields themselves: exact, no text in between
                py::list tasks;
                for (const Task& t : l.tasks)
                    tasks.append(py::make_tuple(t.id, std::string(to_string(t.kind)), t.pos.x(), t.pos.y()));
                return py::make_tuple(l.name, l.speed, point(l.human), point(l.robot), tasks);
            },
            [](const py::tuple& state) {
                const std::string source = "a pickled hrc.Layout";
                const auto point_of = [&](const py::handle& p) {
                    const auto xy = p.cast<py::sequence>();
                    if (py::len(xy) != 2) throw InputError(source + ": a position is not (x, y)");
                    return Vec2(xy[0].cast<double>(), xy[1].cast<double>());
                };
                Layout l;
                try {
                    if (py::len(state) != 5) throw InputError(source + ": not the 5 fields of a layout");
                    l.name = state[0].cast<std::string>();
                    l.speed = state[1].cast<double>();
                    l.human = point_of(state[2]);
                    l.robot = point_of(state[3]);
                    for (const auto& item : state[4].cast<py::list>()) {
                        const auto t = item.cast<py::tuple>();
                        if (py::len(t) != 4) throw InputError(source + ": a task is not (id, type, x, y)");
                        l.tasks.push_back({t[0].cast<std::string>(), parse_task_kind(t[1].cast<std::string>()),
                                           Vec2(t[2].cast<double>(), t[3].cast<double>())});
                    }
                } catch (const py::cast_error&) {
                    throw InputError(source + ": a field of the wrong type");
                } catch (const ParameterError& e) {  // a task type that is not one
                    throw InputError(source + ": " + e.what());
                }
                validate_layout(l, source);
                return l;
            }));
    m.def(
        "load_layout", [](py::object path) { return load_layout(path_argument(path, "path")); }, py::arg("path"),
        "a layout file (JSON, docs/model.md §1.2), validated; InputError names the file and what is wrong");
    m.def(
        "parse_layout",
        [](py::object text, py::object source) {
            return parse_layout(string_argument(text, "text"), string_argument(source, "source"));
        },
        py::arg("text"), py::arg("source") = "layout", "a layout from its JSON text, validated");
}

}  // namespace hrc::python
