#pragma once
// What the module's bindings share (docs/python.md): Python values to and
// from the library's (each argument checked: arguments.hpp), the trial
// parameters from keywords through the library's table (hrc/trial_setup.hpp),
// and the library's errors in Python's terms. One binder per concept (bind_X
// in X.cpp) registers its names on the module; module.cpp calls them in order.

#include "arguments.hpp"

#include "hrc/allocator_factory.hpp"
#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/text.hpp"
#include "hrc/trial_record.hpp"
#include "hrc/trial_setup.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hrc::python {

namespace py = pybind11;

inline py::tuple point(const Vec2& p) { return py::make_tuple(p.x(), p.y()); }
inline py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// A trial's record as a dict, hrc simulate's JSON object field for field
// (its names and order from for_each_field; enums by name, none as None).
inline py::dict record_dict(const TrialRecord& record) {
    py::dict out;
    for_each_field(record, [&out](const char* name, const auto& field) {
        using T = std::remove_cvref_t<decltype(field)>;
        if constexpr (std::is_same_v<T, HumanKind> || std::is_same_v<T, TrialStatus>)
            out[name] = std::string(to_string(field));
        else if constexpr (std::is_same_v<T, std::optional<double>>)
            out[name] = field ? py::object(py::float_(*field)) : py::object(py::none());
        else
            out[name] = field;
    });
    return out;
}

// The library's error in the module's terms: the parameter it names spelled as Python's keyword (a wrong
// type, which only the module raises, stays one).
[[noreturn]] inline void rethrow_spelled(const ParameterError& e) {
    if (dynamic_cast<const ArgumentTypeError*>(&e)) throw ArgumentTypeError(e.parameter(), e.what());
    throw ParameterError(e.parameter(), spelled_message(e, Spelling::python));
}

// The keywords of the table's parameters that `which` selects, comma-separated.
inline std::string keywords_where(bool (*which)(const TrialParameter&)) {
    std::string out;
    for (const TrialParameter& q : trial_parameters()) {
        if (!which(q)) continue;
        if (!out.empty()) out += ", ";
        out += q.keyword;
    }
    return out;
}

// A numeric parameter set from a Python value.
inline void set_number(const TrialParameter& p, TrialSettings& settings, const py::handle& value) {
    const double v = number_argument(value, p.keyword);
    if (p.integer && !(v == std::floor(v) && std::abs(v) < 1e9))
        throw ParameterError(std::string(p.name), std::string(p.keyword) + ": " + number(v) + " is not a whole number");
    p.set(settings, v);
}

// The trial parameters given as keywords (hrc.simulate's, hrc.experiment's and
// hrc.env's **options), set through the library's table: each keyword its
// parameter (an unknown one refused with the known ones), a scripted order's
// task ids on `layout` (null: an experiment, which check_parameters_apply
// refuses an order). Returns the parameters given, for check_parameters_apply.
inline std::vector<std::string_view> set_parameters(TrialSettings& settings, const py::dict& options,
                                                    const Layout* layout, bool experiment) {
    std::vector<std::string_view> given;
    for (const auto& [key, value] : options) {
        const std::string k = py::str(key);
        const TrialParameter* p = find_trial_parameter(k, Spelling::python);
        const bool keyword = p && (p->set || p->name == "order") && (experiment || !p->experiment);
        if (!keyword) {
            const std::string known =
                keywords_where([](const TrialParameter& q) { return (q.set && !q.bayesian) || q.name == "order"; });
            const std::string inference = keywords_where([](const TrialParameter& q) { return q.bayesian; });
            throw ParameterError(k, "unknown keyword \"" + k + "\" (the human's and the trial's: " + known +
                                        "; the inference's: " + inference + ")");
        }
        given.push_back(p->name);
        if (p->name == "order") {
            if (!layout || settings.human.kind != HumanKind::scripted) continue;  // refused by check_parameters_apply
            if (py::isinstance<py::str>(value) || !py::isinstance<py::sequence>(value))
                throw ParameterError("order", "order: a list of task ids, not " + py::repr(value).cast<std::string>());
            std::string ids;
            for (const auto& id : value.cast<py::sequence>()) {
                if (!py::isinstance<py::str>(id))
                    throw ParameterError("order",
                                         "order: task id " + py::repr(id).cast<std::string>() + " is not a string");
                ids += (ids.empty() ? "" : ",") + id.cast<std::string>();
            }
            settings.human.script = parse_task_order(*layout, ids, "order");
            continue;
        }
        set_number(*p, settings, value);
    }
    return given;
}

// The inference's parameters from keywords (GoalInference, infer, Replanner).
inline InferenceParams inference_params(const py::dict& options) {
    TrialSettings settings;
    for (const auto& [key, value] : options) {
        const std::string k = py::str(key);
        const TrialParameter* p = find_trial_parameter(k, Spelling::python);
        if (!p || !p->bayesian) {
            throw ParameterError(k, "inference option \"" + k + "\" is not one of " +
                                        keywords_where([](const TrialParameter& q) { return q.bayesian; }));
        }
        set_number(*p, settings, value);
    }
    validate(settings.inference);
    return settings.inference;
}

inline std::unique_ptr<Allocator> named_allocator(const std::string& name, double time_limit) {
    AllocatorOptions options;
    options.time_limit = time_limit;
    try {
        return make_allocator(parse_allocator_kind(name), options);
    } catch (const Error& e) {
        if (const auto* p = dynamic_cast<const ParameterError*>(&e)) rethrow_spelled(*p);
        throw InputError(e.parameter(), spelled_message(e, Spelling::python));
    }
}

// A keyword argument naming one of a kind's values ("fixed", "search", ...).
template <class F>
inline auto parse_kind(F&& parse, const std::string& text) {
    try {
        return parse(text);
    } catch (const ParameterError& e) {
        rethrow_spelled(e);
    }
}

// The binders, in the order module.cpp calls them.
void bind_layouts(py::module_& m);
void bind_allocation(py::module_& m);
void bind_inference(py::module_& m);
void bind_replanner(py::module_& m);
void bind_env(py::module_& m);
void bind_fit(py::module_& m);
void bind_simulation(py::module_& m);

}  // namespace hrc::python
