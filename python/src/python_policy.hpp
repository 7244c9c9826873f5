#pragma once
// A robot policy written in Python (docs/python.md "A robot in Python"): any
// object with some of ReplanPolicy's hooks (on_start, on_tasks_completed,
// on_human_arrived, on_goal_announced, on_observation), run by hrc's
// Replanner like its own robots. The hooks get a ReplanContext to look at the
// state and re-plan. A copy (a trial copies its robot) is copy.deepcopy of the
// object. Every call into Python takes the GIL, so trials may run on worker
// threads (they then take turns in Python).

#include "arguments.hpp"

#include "hrc/replanner.hpp"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hrc {

/// The context a hook gets, as Python sees it. Python owns the object, and
/// a hook may keep it; the engine's context it points to lives only while
/// the hook runs, so the hook's end clears the pointer and every use after
/// it raises LogicError instead of reading freed memory. (Not ReplanContext
/// itself: its implementation, the Replanner, is a Python type of its own.)
struct PythonContext {
    ReplanContext* context = nullptr;

    ReplanContext& get() const {
        if (!context)
            throw LogicError(
                "ReplanContext: used after its hook returned (a context is valid only inside the hook "
                "it was given to: keep what you need from it, not the context)");
        return *context;
    }
    std::size_t task_count() const { return get().layout().tasks.size(); }
    /// A layout index given to `method`; ParameterError with the range when there is no such task.
    TaskIndex task(pybind11::handle value, std::string_view method, bool none = false) const {
        return python::task_index_argument(value, method, task_count(), none);
    }
};

/// The GIL for a call into Python from any thread. On a thread Python has not
/// met (a worker of run_trials), pybind11 makes a thread state at each
/// acquire and frees it at the release, about 15 us a call; this keeps the
/// first one for the thread's life, and free_kept_thread_states() frees those
/// of the threads that have ended (called with the GIL, after a run). Only
/// those: a hook may run an experiment of its own, whose end must not free
/// the thread states of the workers still running the outer one.
class PythonCall {
public:
    PythonCall() : fresh_(PyGILState_GetThisThreadState() == nullptr), gil_() {
        if (!fresh_) return;
        gil_.inc_ref();
        PyThreadState* state = PyThreadState_Get();
        std::lock_guard lock(mutex());
        kept().push_back({state, false});
        thread_end().state = state;
    }

    static void free_kept_thread_states() {
        std::lock_guard lock(mutex());
        std::erase_if(kept(), [](const Kept& k) {
            if (!k.ended) return false;
            PyThreadState_Clear(k.state);
            PyThreadState_Delete(k.state);
            return true;
        });
    }

private:
    struct Kept {
        PyThreadState* state;
        bool ended;  // its thread has ended: nobody uses the state any more
    };
    // Marks the thread's kept state ended when the thread ends (its thread_local's destructor).
    struct ThreadEnd {
        PyThreadState* state = nullptr;
        ~ThreadEnd() {
            if (!state) return;
            std::lock_guard lock(mutex());
            for (Kept& k : kept())
                if (k.state == state) k.ended = true;
        }
    };
    static ThreadEnd& thread_end() {
        thread_local ThreadEnd end;
        return end;
    }
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static std::vector<Kept>& kept() {
        static std::vector<Kept> states;
        return states;
    }
    bool fresh_;
    pybind11::gil_scoped_acquire gil_;
};

/// The hooks a Python policy may have, in ReplanPolicy's order.
inline constexpr std::array<const char*, 5> python_hooks = {"on_start", "on_tasks_completed", "on_human_arrived",
                                                            "on_goal_announced", "on_observation"};

inline std::string python_hook_list() {
    std::string out;
    for (const char* hook : python_hooks) out += std::string(out.empty() ? "" : ", ") + hook;
    return out;
}

/// Refuses what cannot be a robot policy (docs/python.md "A robot in Python"):
/// a class rather than an object of it, an attribute on_* that is not a hook
/// (a misspelt hook would never be called), a hook that is not callable, and
/// an object with none of the hooks. `keyword` starts the message; `subject`
/// is what it calls the value (default: its repr).
inline void check_python_policy(pybind11::handle policy, std::string_view keyword, std::string subject = {}) {
    namespace py = pybind11;
    using python::ArgumentTypeError;
    if (subject.empty()) subject = python::describe(policy);
    const std::string where = std::string(keyword) + ": ";
    if (PyType_Check(policy.ptr())) {
        const std::string name = py::str(policy.attr("__name__")).cast<std::string>();
        throw ArgumentTypeError(std::string(keyword), where + subject + " is a class: a policy is an object of it (" +
                                                          std::string(keyword) + "=" + name + "(), say)");
    }
    // The names dir() would list, without its sorting: the object's own, then its classes' (object's
    // has no hook), each once.
    std::vector<std::string> seen;
    bool any = false;
    const auto look_at = [&](py::handle dict) {
        PyObject *key = nullptr, *item = nullptr;
        for (Py_ssize_t pos = 0; PyDict_Next(dict.ptr(), &pos, &key, &item);) {
            if (!PyUnicode_Check(key)) continue;
            const char* name = PyUnicode_AsUTF8(key);
            if (!name || std::string_view(name).substr(0, 3) != "on_") {
                PyErr_Clear();
                continue;
            }
            const std::string n = name;
            if (std::find(seen.begin(), seen.end(), n) != seen.end()) continue;
            seen.push_back(n);
            bool known = false;
            for (const char* hook : python_hooks) known = known || n == hook;
            if (!known)
                throw ParameterError(
                    std::string(keyword),
                    where + subject + " has " + n + ", which is not a hook (the hooks: " + python_hook_list() + ")");
            if (!PyCallable_Check(policy.attr(key).ptr()))
                throw ArgumentTypeError(std::string(keyword), where + subject + "'s " + n + " is not callable");
            any = true;
        }
    };
    const py::object own = py::getattr(policy, "__dict__", py::none());
    if (PyDict_Check(own.ptr())) look_at(own);
    const py::handle mro = reinterpret_cast<PyObject*>(Py_TYPE(policy.ptr())->tp_mro);
    for (const py::handle type : py::reinterpret_borrow<py::tuple>(mro))
        if (type.ptr() != reinterpret_cast<PyObject*>(&PyBaseObject_Type))
            look_at(reinterpret_cast<PyTypeObject*>(type.ptr())->tp_dict);  // the dict behind its mappingproxy
    if (!any)
        throw ArgumentTypeError(std::string(keyword), where + subject +
                                                          " is not a robot policy (an object with one "
                                                          "or more of the hooks " +
                                                          python_hook_list() + ")");
}

class PythonPolicy final : public ReplanPolicy {
public:
    /// `impl` is checked (check_python_policy) unless `checked`.
    explicit PythonPolicy(pybind11::object impl, std::string_view keyword = "policy", bool checked = false)
        : impl_(std::move(impl)) {
        namespace py = pybind11;
        if (!checked) check_python_policy(impl_, keyword);
        name_ = py::hasattr(impl_, "name") ? py::str(impl_.attr("name")).cast<std::string>()
                                           : py::str(py::type::of(impl_).attr("__name__")).cast<std::string>();
        for (std::size_t h = 0; h < python_hooks.size(); ++h) {
            has_[h] = py::hasattr(impl_, python_hooks[h]);
            hook_names_[h] = py::str(python_hooks[h]);
        }
    }
    PythonPolicy(const PythonPolicy&) = delete;
    PythonPolicy& operator=(const PythonPolicy&) = delete;
    ~PythonPolicy() override {
        PythonCall gil;  // destroyed on a worker thread too
        impl_ = pybind11::object();
        for (auto& name : hook_names_) name = pybind11::object();
    }

    std::string_view name() const override { return name_; }
    std::unique_ptr<ReplanPolicy> clone() const override {
        namespace py = pybind11;
        PythonCall gil;
        py::object copy;
        try {
            copy = py::module_::import("copy").attr("deepcopy")(impl_);
        } catch (py::error_already_set& e) {
            py::raise_from(e, py::module_::import("hrc._hrc").attr("ParameterError").ptr(),
                           "policy: copy.deepcopy(policy) failed (each trial runs a copy of the policy)");
            throw py::error_already_set();
        }
        // A copy of the object's own type has its hooks; a __deepcopy__ may return anything else.
        const bool same_type = copy.get_type().is(impl_.get_type());
        if (!same_type) check_python_policy(copy, "policy", "copy.deepcopy(policy), " + python::describe(copy) + ",");
        return std::make_unique<PythonPolicy>(copy, "policy", true);
    }
    bool observes() const override { return has_[observation]; }

    void on_start(ReplanContext& c) override { call(start, c); }
    void on_tasks_completed(ReplanContext& c, const std::vector<TaskIndex>& tasks) override {
        call(tasks_completed, c, tasks);
    }
    void on_human_arrived(ReplanContext& c, TaskIndex task) override { call(human_arrived, c, task); }
    void on_goal_announced(ReplanContext& c, TaskIndex goal) override { call(goal_announced, c, goal); }
    void on_observation(ReplanContext& c, Vec2 previous, Vec2 current) override {
        if (!has_[observation]) return;
        PythonCall gil;
        call_with_context(observation, c, pybind11::make_tuple(previous.x(), previous.y()),
                          pybind11::make_tuple(current.x(), current.y()));
    }

private:
    enum Hook : std::size_t { start, tasks_completed, human_arrived, goal_announced, observation };

    template <class... Args>
    void call(Hook hook, ReplanContext& c, const Args&... args) {
        if (!has_[hook]) return;
        PythonCall gil;
        call_with_context(hook, c, args...);
    }
    // The hook with a context of its own, cleared when the hook returns or raises (with the GIL held).
    template <class... Args>
    void call_with_context(Hook hook, ReplanContext& c, const Args&... args) {
        namespace py = pybind11;
        auto* context = new PythonContext{&c};
        const py::object handle = py::cast(context, py::return_value_policy::take_ownership);
        struct Clear {
            PythonContext* context;
            ~Clear() { context->context = nullptr; }
        } clear{context};
        impl_.attr(hook_names_[hook])(handle, args...);
    }

    pybind11::object impl_;
    std::string name_;
    std::array<bool, python_hooks.size()> has_{};
    std::array<pybind11::object, python_hooks.size()> hook_names_;  // made once: looked up at every call
};

/// ReplanContext for Python (valid only inside a hook) and the policy's helpers.
inline void bind_python_policy(pybind11::module_& m) {
    namespace py = pybind11;
    using C = PythonContext;
    py::class_<PythonContext>(m, "ReplanContext",
                              "What a Python robot policy sees and does inside a hook, valid only there: kept and "
                              "used after the hook, it raises LogicError (docs/python.md \"A robot in Python\").")
        .def(py::init([]() -> PythonContext* {
                 throw python::ArgumentTypeError("ReplanContext: made by hrc for a policy's hook, not by hand");
             }),
             "not made by hand: a policy's hooks get one")
        .def_property_readonly(
            "time", [](const C& c) { return c.get().time(); }, "the trial's time now [s]")
        .def(
            "done", [](const C& c, py::object task) { return c.get().done(c.task(task, "done(task)")); },
            py::arg("task"), "whether the task (a layout index) is completed")
        .def_property_readonly(
            "tasks_left", [](const C& c) { return c.get().tasks_left(); }, "the number of tasks not completed")
        .def_property_readonly(
            "task_count", [](const C& c) { return c.task_count(); },
            "the number of the layout's tasks (their layout indices are 0 to task_count - 1)")
        .def(
            "task_position",
            [](const C& c, py::object task) {
                const Vec2 p =
                    c.get().layout().tasks[static_cast<std::size_t>(c.task(task, "task_position(task)"))].pos;
                return py::make_tuple(p.x(), p.y());
            },
            py::arg("task"), "the task's position (x, y) (a layout index)")
        .def(
            "task_joint",
            [](const C& c, py::object task) {
                return is_joint(c.get().layout().tasks[static_cast<std::size_t>(c.task(task, "task_joint(task)"))]);
            },
            py::arg("task"), "whether the task (a layout index) is joint")
        .def_property_readonly(
            "human_position",
            [](const C& c) {
                const Vec2 p = c.get().human_position();
                return py::make_tuple(p.x(), p.y());
            },
            "the human's position (x, y) now")
        .def_property_readonly(
            "human_activity", [](const C& c) { return std::string(to_string(c.get().human_activity())); },
            "what the human does: moving, waiting (at a joint task) or idle")
        .def_property_readonly(
            "planned_human_first", [](const C& c) { return c.get().planned_human_first(); },
            "the first task of the human's part of the plan (-1: none)")
        .def_property_readonly(
            "robot_sequence", [](const C& c) { return c.get().robot_sequence(); },
            "the robot's part of the plan, its tasks' layout indices in order")
        .def(
            "replan",
            [](const C& c, py::object human_first) {
                return c.get().replan(c.task(human_first, "replan(human_first)", true));
            },
            py::arg("human_first") = -1,
            "re-plan now, the task forced as the human's first (-1: none); False when infeasible (the plan is kept)");
}

}  // namespace hrc
