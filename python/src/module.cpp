// hrc's Python module (docs/python.md): the library's value types and entry
// points through pybind11, results as the CLI writes them (the same io
// functions, so the same bits), hrc::Error's family as Python exceptions, and
// the GIL released around long C++ work. The Python package (python/hrc/)
// wraps this module, _hrc, with the conveniences (DataFrames, the env). Each
// concept's bindings are in a file of their own (bindings.hpp lists them).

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

    // --- errors: hrc::Error's family, the base registered first so the derived are tried first
    auto error = py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
    py::register_exception<InputError>(m, "InputError", error.ptr());
    py::register_exception<ParameterError>(m, "ParameterError", error.ptr());
    py::register_exception<ProblemError>(m, "ProblemError", error.ptr());
    py::register_exception<SolverError>(m, "SolverError", error.ptr());
    py::register_exception<LogicError>(m, "LogicError", error.ptr());

    bind_layouts(m);
    bind_allocation(m);
    bind_inference(m);
    bind_replanner(m);
    bind_env(m);
    bind_fit(m);
    bind_simulation(m);
}
