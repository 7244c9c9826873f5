// hrc fit: the choice model fitted to choices (docs/fitting.md).

#include "bindings.hpp"

#include "hrc/fit.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/io/fit_json.hpp"

#include <sstream>

namespace hrc::python {

void bind_fit(py::module_& m) {
    m.def(
        "_fit",
        [](const std::string& choices, bool is_text, const std::string& source, const std::string& layouts_dir,
           const std::string& model, bool by_participant, bool random_effects, int quadrature_nodes) {
            std::vector<ChoiceRecord> records;
            if (is_text) {
                std::istringstream in(choices);
                records = read_choices(in, source);
                if (records.empty()) throw InputError(source + ": no decisions after the header");
            } else {
                records = read_choices_file(choices);
            }
            const std::vector<Layout> layouts = load_choice_layouts(layouts_dir);
            const std::vector<ChoiceModel> models = parse_choice_models(model);
            if (random_effects && by_participant)
                throw ParameterError("fit: random effects fit the population, not each participant (by)");
            if (quadrature_nodes < 1 || quadrature_nodes > 200)
                throw ParameterError("fit: quadrature_nodes " + std::to_string(quadrature_nodes) +
                                     " is not in [1, 200]");
            py::gil_scoped_release release;
            if (random_effects) {
                RandomEffectsOptions options;
                options.quadrature_nodes = quadrature_nodes;
                return population_fit_json(fit_population(records, layouts, source, models, options), source);
            }
            if (!by_participant) return fit_json(fit_choices(records, layouts, source, models), source);
            std::string lines;
            for (const auto& [participant, f] : fit_choices_by_participant(records, layouts, source, models))
                lines += participant_fit_json(f, participant) + "\n";
            return lines;
        },
        py::arg("choices"), py::arg("is_text"), py::arg("source"), py::arg("layouts"), py::arg("model"),
        py::arg("by_participant"), py::arg("random_effects"), py::arg("quadrature_nodes"));
}

}  // namespace hrc::python
