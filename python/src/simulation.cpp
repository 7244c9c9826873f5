// Trials and experiments, as hrc simulate and hrc experiment (a Python robot policy in them).

#include "bindings.hpp"

#include "hrc/experiment.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/simulation.hpp"
#include "python_policy.hpp"

#include <optional>

namespace hrc::python {

void bind_simulation(py::module_& m) {
    bind_python_policy(m);
    m.def(
        "_simulate",
        [](const Layout& layout, const std::string& layout_id, const py::object& robot, const std::string& human,
           const py::dict& options, std::uint64_t seed, double dt, double time_limit, double replan_latency,
           const std::string& allocator, double allocator_time_limit,
           std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>> trajectory) {
            TrialSettings settings;
            settings.seed = seed;
            settings.human.kind = parse_kind(parse_human_kind, human);
            settings.allocator = parse_kind(parse_allocator_kind, allocator);
            std::optional<PythonPolicy> policy;
            if (py::isinstance<py::str>(robot))
                settings.robot = parse_kind(parse_robot_kind, robot.cast<std::string>());
            else
                policy.emplace(robot);
            const auto given = set_parameters(settings, options, &layout, false);
            if (trajectory) settings.human.trajectory = trajectory_of(*trajectory);
            settings.trial.dt = dt;
            settings.trial.time_limit = time_limit;
            settings.trial.replan_latency = replan_latency;
            settings.allocator_options.time_limit = allocator_time_limit;
            std::vector<std::string_view> all_given = given;
            if (trajectory) all_given.push_back("trajectory");
            std::optional<TrialSetup> setup;
            try {
                check_parameters_apply(settings, all_given, Spelling::python, {policy ? "a Python policy" : "", false});
                TrialParts parts;
                if (policy) parts.robot = &*policy;
                setup.emplace(layout, settings, parts);
            } catch (const ParameterError& e) {
                rethrow_spelled(e);
            } catch (const InputError& e) {
                throw InputError(e.parameter(), spelled_message(e, Spelling::python));
            }
            {
                py::gil_scoped_release release;  // a Python policy takes it back in its hooks
                setup->run();
            }
            TrialRecord record = trial_record(layout, setup->settings(), setup->trial().result(), layout_id);
            if (policy) record.robot = setup->robot_name();
            return record_dict(record);
        },
        py::arg("layout"), py::arg("layout_id"), py::arg("robot"), py::arg("human"), py::arg("options"),
        py::arg("seed"), py::arg("dt"), py::arg("time_limit"), py::arg("replan_latency"), py::arg("allocator"),
        py::arg("allocator_time_limit"), py::arg("trajectory") = py::none());
    m.def(
        "_experiment",
        [](const std::string& layouts_dir, int participants, std::uint64_t seed, const std::string& design,
           const std::string& human, const py::dict& options, std::optional<double> beta_choice_spread,
           std::optional<double> bezier_b_spread, std::optional<double> avoiders, bool common_random_numbers, double dt,
           double time_limit, double replan_latency, const std::string& allocator, double allocator_time_limit,
           int jobs, const py::object& policy_factory) {
            ExperimentSettings s;
            s.participants = participants;
            s.seed = seed;
            s.design = parse_kind(parse_design, design);
            s.allocator = parse_kind(parse_allocator_kind, allocator);
            // The trial's parameters through the table, onto the experiment's defaults (the population's human).
            TrialSettings t = trial_settings_of(s);
            t.human.kind = parse_kind(parse_human_kind, human);
            std::vector<std::string_view> given = set_parameters(t, options, nullptr, true);
            t.trial.dt = dt;
            t.trial.time_limit = time_limit;
            t.trial.replan_latency = replan_latency;
            t.allocator_options.time_limit = allocator_time_limit;
            set_trial_settings(s, t);
            // The spreads as hrc experiment's options: a default not given is not refused.
            const auto spread = [&](std::optional<double> value, double& field, std::string_view name) {
                if (!value) return;
                field = *value;
                given.push_back(name);
            };
            spread(beta_choice_spread, s.spread.beta_choice, "beta_choice spread");
            spread(bezier_b_spread, s.spread.bezier_b, "bezier_b spread");
            spread(avoiders, s.spread.avoiders, "avoiders");
            s.common_random_numbers = common_random_numbers;
            std::vector<NamedLayout> layouts;
            std::vector<TrialSpec> trials;
            try {
                check_parameters_apply(s, given, Spelling::python);
                validate(s);
                layouts = load_layout_dir(layouts_dir);
                trials = make_trials(s, layouts);
            } catch (const ParameterError& e) {
                rethrow_spelled(e);
            }
            (void)named_allocator(allocator, allocator_time_limit);  // checks the kind before any work
            const AllocatorFactory make_allocator = [&] { return named_allocator(allocator, allocator_time_limit); };
            // A Python factory: called with the slot's robot name; None keeps hrc's own robot there.
            PolicyFactory make_policy;
            if (!policy_factory.is_none()) {
                make_policy = [&policy_factory](const TrialSpec& spec, const Layout&) -> std::unique_ptr<ReplanPolicy> {
                    PythonCall acquire;
                    py::object made = policy_factory(std::string(to_string(spec.robot)));
                    if (made.is_none()) return nullptr;
                    return std::make_unique<PythonPolicy>(made);
                };
            }
            std::vector<std::string> rows(trials.size());
            RunCallbacks callbacks;
            callbacks.on_row = [&](std::size_t i, const TrialRow& row) { rows[i] = csv_row(row, false); };
            {
                // The workers' Python thread states, freed once they have ended (after an error too).
                struct FreeKept {
                    ~FreeKept() { PythonCall::free_kept_thread_states(); }
                } free_kept;
                py::gil_scoped_release release;
                run_trials(s, layouts, trials, jobs > 0 ? jobs : available_cpus(), make_allocator, callbacks,
                           make_policy ? make_policy : PolicyFactory{});
            }
            return py::make_tuple(csv_header(false), rows);
        },
        py::arg("layouts"), py::arg("participants"), py::arg("seed"), py::arg("design"), py::arg("human"),
        py::arg("options"), py::arg("beta_choice_spread"), py::arg("bezier_b_spread"), py::arg("avoiders"),
        py::arg("common_random_numbers"), py::arg("dt"), py::arg("time_limit"), py::arg("replan_latency"),
        py::arg("allocator"), py::arg("allocator_time_limit"), py::arg("jobs"), py::arg("policy_factory"));
}

}  // namespace hrc::python
