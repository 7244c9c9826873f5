// hrc's Python module (docs/python.md): the library's value types and entry
// points through pybind11, results as the CLI writes them (the same io
// functions, so the same bits), hrc::Error's family as Python exceptions, the
// GIL released around long C++ work and Ctrl-C heeded in it (interrupt.hpp).
// The Python package (python/hrc/) wraps this module, _hrc, with the
// conveniences (DataFrames, the env). Each concept's bindings are in a file of
// their own (bindings.hpp lists them).

#include "bindings.hpp"

#include "hrc/io/trial_csv.hpp"

using namespace hrc;
using namespace hrc::python;

PYBIND11_MODULE(_hrc, m) {
    m.doc() = "hrc's C++ core (docs/python.md); import hrc, not this module";
    m.attr("__version__") = HRC_VERSION;
    m.attr("data_dir") = HRC_DATA_DIR;               // the source tree's data/ (a build tree's module)
    m.attr("_installed_data") = HRC_INSTALLED_DATA;  // share/hrc, relative to an installed module
    m.attr("_experiment_header") = csv_header(false);
    // The trial's parameters (hrc/trial_setup.hpp's table): (library name, CLI option, keyword), for the
    // tests that hold the module's refusals against the CLI's.
    {
        py::list parameters;
        for (const TrialParameter& p : trial_parameters())
            parameters.append(py::make_tuple(std::string(p.name), std::string(p.option), std::string(p.keyword)));
        m.attr("_trial_parameters") = parameters;
    }

    // --- errors: hrc::Error's family (docs/python.md "Errors"), each base registered before the classes
    // derived from it, whose translators pybind11 then tries first. A wrong value is also a ValueError, a
    // wrong type also a TypeError, so that Python's own `except ValueError` / `except TypeError` hold.
    const auto family = [&](auto exception, const char* doc) {
        exception.attr("__module__") = "hrc";
        exception.attr("__doc__") = doc;
        return exception;
    };
    const auto error = family(py::register_exception<Error>(m, "Error", PyExc_RuntimeError),
                              "Every error hrc raises: bad input or settings, with a message naming the culprit.");
    family(py::register_exception<InputError>(m, "InputError", error),
           "Malformed or invalid input data: a layout file, a choices table, a value in them.");
    const auto parameter =
        family(py::register_exception<ParameterError>(m, "ParameterError",
                                                      py::make_tuple(error, py::handle(PyExc_ValueError))),
               "An argument or setting out of its range, or not one of its names (also a ValueError).");
    family(py::register_exception<ArgumentTypeError>(m, "ArgumentTypeError",
                                                     py::make_tuple(parameter, py::handle(PyExc_TypeError))),
           "An argument of the wrong type, e.g. a string where a number goes (a ParameterError, also a TypeError).");
    family(py::register_exception<ProblemError>(m, "ProblemError", error),
           "An allocation problem that is malformed (a task index or a forced task that cannot be).");
    family(py::register_exception<SolverError>(m, "SolverError", error),
           "A solver failed in a way that is not an expected outcome.");
    family(py::register_exception<LogicError>(m, "LogicError", error),
           "A call hrc cannot make sense of: a ReplanContext used after its hook, or a bug in hrc.");
    // pybind11's own refusal of a value it cannot convert, should a binding still let one through.
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const py::cast_error& e) {
            const py::object type = py::module_::import("hrc._hrc").attr("ArgumentTypeError");
            PyErr_SetString(type.ptr(), (std::string("a value of the wrong type (") + e.what() + ")").c_str());
        }
    });

    bind_layouts(m);
    bind_allocation(m);
    bind_inference(m);
    bind_replanner(m);
    bind_env(m);
    bind_fit(m);
    bind_simulation(m);
}
