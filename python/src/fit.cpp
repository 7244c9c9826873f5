// hrc fit: the choice model fitted to choices (docs/fitting.md).

#include "bindings.hpp"
#include "interrupt.hpp"

#include "hrc/fit.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/io/fit_json.hpp"

#include <sstream>

namespace hrc::python {

void bind_fit(py::module_& m) {
    m.def(
        "_fit",
        [](py::object choices_arg, bool is_text, const std::string& source, py::object layouts_arg,
           py::object model_arg, bool by_participant, py::object random_effects_arg, py::object quadrature_nodes_arg) {
            // `choices` is the table's CSV text (is_text, from a DataFrame) or its path.
            const std::string choices =
                is_text ? string_argument(choices_arg, "choices") : path_argument(choices_arg, "choices");
            const std::string layouts_dir = path_argument(layouts_arg, "layouts");
            const std::string model = string_argument(model_arg, "model");
            const bool random_effects = bool_argument(random_effects_arg, "random_effects");
            const int quadrature_nodes =
                static_cast<int>(integer_argument(quadrature_nodes_arg, "quadrature_nodes", 1, 200));
            const std::vector<ChoiceModel> models = parse_choice_models(model);
            if (random_effects && by_participant)
                throw ParameterError("fit: random effects fit the population, not each participant (by)");
            // The reading and the fit on a thread of their own, so that Ctrl-C stops them.
            return run_interruptible([&](const std::atomic<bool>& stop) {
                std::vector<ChoiceRecord> records;
                if (is_text) {
                    std::istringstream in(choices);
                    records = read_choices(in, source);
                    if (records.empty()) throw InputError(source + ": no decisions after the header");
                } else {
                    records = read_choices_file(choices);
                }
                const std::vector<Layout> layouts = load_choice_layouts(layouts_dir);
                if (random_effects) {
                    RandomEffectsOptions options;
                    options.quadrature_nodes = quadrature_nodes;
                    options.stop = &stop;
                    return population_fit_json(fit_population(records, layouts, source, models, options), source);
                }
                FitOptions options;
                options.stop = &stop;
                if (!by_participant) return fit_json(fit_choices(records, layouts, source, models, options), source);
                std::string lines;
                for (const auto& [participant, f] :
                     fit_choices_by_participant(records, layouts, source, models, options))
                    lines += participant_fit_json(f, participant) + "\n";
                return lines;
            });
        },
        py::arg("choices"), py::arg("is_text"), py::arg("source"), py::arg("layouts"), py::arg("model"),
        py::arg("by_participant"), py::arg("random_effects"), py::arg("quadrature_nodes"));
}

}  // namespace hrc::python
