#pragma once
// A robot policy written in Python (docs/python.md "A robot in Python"): any
// object with some of ReplanPolicy's hooks (on_start, on_tasks_completed,
// on_human_arrived, on_goal_announced, on_observation), run by hrc's
// Replanner like its own robots. The hooks get a ReplanContext to look at the
// state and re-plan. A copy (a trial copies its robot) is copy.deepcopy of the
// object. Every call into Python takes the GIL, so trials may run on worker
// threads (they then take turns in Python).

#include "hrc/replanner.hpp"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace hrc {

/// The context a hook gets, as Python sees it: a reference valid only inside
/// the hook. (Not ReplanContext itself: its implementation, the Replanner, is
/// a Python type of its own.)
struct PythonContext {
    ReplanContext* context;
    /// The layout's task (a layout index); ParameterError when there is none.
    const Task& task(TaskIndex index) const {
        const auto& tasks = context->layout().tasks;
        if (index < 0 || index >= static_cast<TaskIndex>(tasks.size()))
            throw ParameterError("task " + std::to_string(index) + " is not in the layout");
        return tasks[static_cast<std::size_t>(index)];
    }
};

/// The GIL for a call into Python from any thread. On a thread Python has not
/// met (a worker of run_trials), pybind11 makes a thread state at each
/// acquire and frees it at the release, about 15 us a call; this keeps the
/// first one for the thread's life, and free_kept_thread_states() frees those
/// of the threads that have ended (called with the GIL, after a run).
class PythonCall {
public:
    PythonCall() : fresh_(PyGILState_GetThisThreadState() == nullptr), gil_() {
        if (!fresh_) return;
        gil_.inc_ref();
        std::lock_guard lock(mutex());
        kept().push_back(PyThreadState_Get());
    }

    static void free_kept_thread_states() {
        std::lock_guard lock(mutex());
        for (PyThreadState* state : kept()) {
            PyThreadState_Clear(state);
            PyThreadState_Delete(state);
        }
        kept().clear();
    }

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static std::vector<PyThreadState*>& kept() {
        static std::vector<PyThreadState*> states;
        return states;
    }
    bool fresh_;
    pybind11::gil_scoped_acquire gil_;
};

class PythonPolicy final : public ReplanPolicy {
public:
    explicit PythonPolicy(pybind11::object impl) : impl_(std::move(impl)) {
        namespace py = pybind11;
        name_ = py::hasattr(impl_, "name") ? py::str(impl_.attr("name")).cast<std::string>()
                                           : py::str(py::type::of(impl_).attr("__name__")).cast<std::string>();
        observes_ = py::hasattr(impl_, "on_observation");
        for (const char* hook : {"on_start", "on_tasks_completed", "on_human_arrived", "on_goal_announced"})
            has_[hook_index(hook)] = py::hasattr(impl_, hook);
    }
    PythonPolicy(const PythonPolicy&) = delete;
    PythonPolicy& operator=(const PythonPolicy&) = delete;
    ~PythonPolicy() override {
        PythonCall gil;  // destroyed on a worker thread too
        impl_ = pybind11::object();
    }

    std::string_view name() const override { return name_; }
    std::unique_ptr<ReplanPolicy> clone() const override {
        PythonCall gil;
        return std::make_unique<PythonPolicy>(pybind11::module_::import("copy").attr("deepcopy")(impl_));
    }
    bool observes() const override { return observes_; }

    void on_start(ReplanContext& c) override { call("on_start", c); }
    void on_tasks_completed(ReplanContext& c, const std::vector<TaskIndex>& tasks) override {
        call("on_tasks_completed", c, tasks);
    }
    void on_human_arrived(ReplanContext& c, TaskIndex task) override { call("on_human_arrived", c, task); }
    void on_goal_announced(ReplanContext& c, TaskIndex goal) override { call("on_goal_announced", c, goal); }
    void on_observation(ReplanContext& c, Vec2 previous, Vec2 current) override {
        if (!observes_) return;
        PythonCall gil;
        impl_.attr("on_observation")(PythonContext{&c},
                                     pybind11::make_tuple(previous.x(), previous.y()),
                                     pybind11::make_tuple(current.x(), current.y()));
    }

private:
    static int hook_index(std::string_view hook) {
        return hook == "on_start" ? 0 : hook == "on_tasks_completed" ? 1 : hook == "on_human_arrived" ? 2 : 3;
    }
    template <class... Args>
    void call(const char* hook, ReplanContext& c, const Args&... args) {
        if (!has_[hook_index(hook)]) return;
        PythonCall gil;
        impl_.attr(hook)(PythonContext{&c}, args...);
    }

    pybind11::object impl_;
    std::string name_;
    bool observes_ = false;
    bool has_[4] = {false, false, false, false};
};

/// ReplanContext for Python (valid only inside a hook) and the policy's helpers.
inline void bind_python_policy(pybind11::module_& m) {
    namespace py = pybind11;
    py::class_<PythonContext>(m, "ReplanContext",
                              "what a Python robot policy sees and does inside a hook (valid only there)")
        .def_property_readonly("time", [](const PythonContext& c) { return c.context->time(); })
        .def("done", [](const PythonContext& c, TaskIndex task) { return c.context->done(task); }, py::arg("task"),
             "whether the task (a layout index) is completed")
        .def_property_readonly("tasks_left", [](const PythonContext& c) { return c.context->tasks_left(); })
        .def_property_readonly("task_count",
                               [](const PythonContext& c) { return c.context->layout().tasks.size(); })
        .def(
            "task_position",
            [](const PythonContext& c, TaskIndex task) {
                const Vec2 p = c.task(task).pos;
                return py::make_tuple(p.x(), p.y());
            },
            py::arg("task"), "the task's position (a layout index)")
        .def(
            "task_joint",
            [](const PythonContext& c, TaskIndex task) { return is_joint(c.task(task)); },
            py::arg("task"), "whether the task (a layout index) is joint")
        .def_property_readonly("human_position",
                               [](const PythonContext& c) {
                                   const Vec2 p = c.context->human_position();
                                   return py::make_tuple(p.x(), p.y());
                               })
        .def_property_readonly("human_activity",
                               [](const PythonContext& c) {
                                   return std::string(to_string(c.context->human_activity()));
                               })
        .def_property_readonly("planned_human_first",
                               [](const PythonContext& c) { return c.context->planned_human_first(); })
        .def_property_readonly("robot_sequence", [](const PythonContext& c) { return c.context->robot_sequence(); })
        .def(
            "replan", [](const PythonContext& c, TaskIndex human_first) { return c.context->replan(human_first); },
            py::arg("human_first") = -1,
            "re-plan now, the task forced as the human's first (-1: none); False when infeasible (the plan is kept)");
}

}  // namespace hrc
