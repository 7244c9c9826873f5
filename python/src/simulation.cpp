// Trials and experiments, as hrc simulate and hrc experiment (a Python robot policy in them).

#include "bindings.hpp"
#include "interrupt.hpp"

#include "hrc/experiment.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/random.hpp"
#include "hrc/simulation.hpp"
#include "python_policy.hpp"

#include <fstream>
#include <limits>
#include <optional>

namespace hrc::python {

namespace {

// The trial's timing and allocator keywords, common to simulate and experiment.
void set_trial_keywords(TrialSettings& t, py::object dt, py::object time_limit, py::object replan_latency,
                        py::object allocator_time_limit) {
    t.trial.dt = number_argument(dt, "dt");
    t.trial.time_limit = number_argument(time_limit, "time_limit");
    t.trial.replan_latency = number_argument(replan_latency, "replan_latency");
    t.allocator_options.time_limit = number_argument(allocator_time_limit, "allocator_time_limit");
}

}  // namespace

void bind_simulation(py::module_& m) {
    bind_python_policy(m);
    m.def(
        "_check_policy",
        [](py::object policy, py::object keyword) { check_python_policy(policy, string_argument(keyword, "keyword")); },
        py::arg("policy"), py::arg("keyword"), "refuses what cannot be a robot policy, naming the keyword");
    m.def(
        "_path",
        [](py::object value, py::object keyword) { return path_argument(value, string_argument(keyword, "keyword")); },
        py::arg("value"), py::arg("keyword"), "a path's text; ArgumentTypeError naming the keyword otherwise");
    m.def(
        "_simulate",
        [](py::object layout_arg, py::object layout_id_arg, py::object robot, py::object human, const py::dict& options,
           py::object seed, py::object dt, py::object time_limit, py::object replan_latency, py::object allocator,
           py::object allocator_time_limit, py::object trajectory) {
            const Layout& layout = layout_argument(layout_arg, "layout");
            const std::string layout_id = string_argument(layout_id_arg, "layout_id");
            TrialSettings settings;
            // Any 64-bit seed: hrc.env's trials have such seeds, and hrc.simulate replays them.
            settings.seed = seed_argument(seed, "seed", std::numeric_limits<std::uint64_t>::max(), "2^64 - 1");
            settings.human.kind = parse_kind(parse_human_kind, string_argument(human, "human"));
            settings.allocator = parse_kind(parse_allocator_kind, string_argument(allocator, "allocator"));
            std::optional<PythonPolicy> policy;
            if (PyUnicode_Check(robot.ptr()))
                settings.robot = parse_kind(parse_robot_kind, string_argument(robot, "robot"));
            else
                policy.emplace(py::reinterpret_borrow<py::object>(robot), "robot");
            const auto given = set_parameters(settings, options, &layout, false);
            if (!trajectory.is_none()) settings.human.trajectory = trajectory_argument(trajectory, "trajectory");
            set_trial_keywords(settings, dt, time_limit, replan_latency, allocator_time_limit);
            std::vector<std::string_view> all_given = given;
            if (!trajectory.is_none()) all_given.push_back("trajectory");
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
        [](py::object layouts_arg, py::object participants, py::object seed, py::object design, py::object human,
           const py::dict& options, py::object beta_choice_spread, py::object bezier_b_spread, py::object avoiders,
           py::object common_random_numbers, py::object dt, py::object time_limit, py::object replan_latency,
           py::object allocator_arg, py::object allocator_time_limit, py::object jobs_arg, py::object choices_arg,
           const py::object& policy_factory) {
            const std::string layouts_dir = path_argument(layouts_arg, "layouts");
            const std::string allocator = string_argument(allocator_arg, "allocator");
            // Threads: at most 1024 (more would only wait; thousands fail to start).
            const int jobs = static_cast<int>(
                integer_argument(jobs_arg, "jobs", 0, 1024, "a number of threads, 0 to 1024 (0: one per CPU)"));
            ExperimentSettings s;
            s.participants = static_cast<int>(
                integer_argument(participants, "participants", 1, 1 << 30, "a number of participants, 1 to 2^30"));
            s.seed = seed_argument(seed, "seed", max_seed, "2^53 - 1");
            s.design = parse_kind(parse_design, string_argument(design, "design"));
            s.allocator = parse_kind(parse_allocator_kind, allocator);
            // The trial's parameters through the table, onto the experiment's defaults (the population's human).
            TrialSettings t = trial_settings_of(s);
            t.human.kind = parse_kind(parse_human_kind, string_argument(human, "human"));
            std::vector<std::string_view> given = set_parameters(t, options, nullptr, true);
            set_trial_keywords(t, dt, time_limit, replan_latency, allocator_time_limit);
            const double allocator_limit = t.allocator_options.time_limit;
            set_trial_settings(s, t);
            // The spreads as hrc experiment's options: a default not given is not refused.
            const auto spread = [&](py::object value, double& field, std::string_view name, const char* keyword) {
                if (value.is_none()) return;
                field = number_argument(value, keyword);
                given.push_back(name);
            };
            spread(beta_choice_spread, s.spread.beta_choice, "beta_choice spread", "beta_choice_spread");
            spread(bezier_b_spread, s.spread.bezier_b, "bezier_b spread", "bezier_b_spread");
            spread(avoiders, s.spread.avoiders, "avoiders", "avoiders");
            s.common_random_numbers = bool_argument(common_random_numbers, "common_random_numbers");
            const std::string choices_path = choices_arg.is_none() ? "" : path_argument(choices_arg, "choices");
            if (!choices_arg.is_none() && choices_path.empty())
                throw ParameterError("choices", "choices: the path is empty (None: no choices table)");
            s.trial.record_decisions = !choices_path.empty();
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
            (void)named_allocator(allocator, allocator_limit);  // checks the kind before any work
            const AllocatorFactory make_allocator = [&] { return named_allocator(allocator, allocator_limit); };
            // A Python factory: called with the slot's robot name; None keeps hrc's own robot there.
            PolicyFactory make_policy;
            if (!policy_factory.is_none()) {
                make_policy = [&policy_factory](const TrialSpec& spec, const Layout&) -> std::unique_ptr<ReplanPolicy> {
                    PythonCall acquire;
                    const std::string robot(to_string(spec.robot));
                    py::object made = policy_factory(robot);
                    if (made.is_none()) return nullptr;
                    check_python_policy(made, "policy",
                                        "what policy(\"" + robot + "\") returned, " + describe(made) + ",");
                    return std::make_unique<PythonPolicy>(made, "policy", true);
                };
            }
            // hrc experiment --choices: the table's header, then each trial's decisions before its row.
            std::ofstream choices;
            if (!choices_path.empty()) {
                errno = 0;
                choices.open(choices_path, std::ios::binary | std::ios::trunc);
                if (!choices)
                    throw InputError(choices_path + ": cannot open the choices file for writing (" + os_reason() + ")");
                write_choices_header(choices);
            }
            std::vector<std::string> rows(trials.size());
            RunCallbacks callbacks;
            callbacks.on_row = [&](std::size_t i, const TrialRow& row) {
                rows[i] = csv_row(row, false);
                if (!choices.is_open()) return;
                const Layout& layout = layouts[static_cast<std::size_t>(row.spec.layout)].layout;
                for (const ChoiceRecord& c : choice_records(layout, row.spec, row.layout_name, row.result.decisions))
                    write_choice_row(choices, c);
            };
            SignalCheck check_signals;  // Ctrl-C: raises KeyboardInterrupt once the running trials have ended
            callbacks.on_progress = [&](std::size_t, std::size_t) { check_signals(); };
            {
                // The workers' Python thread states, freed once they have ended (after an error too).
                struct FreeKept {
                    ~FreeKept() { PythonCall::free_kept_thread_states(); }
                } free_kept;
                py::gil_scoped_release release;
                run_trials(s, layouts, trials, jobs > 0 ? jobs : available_cpus(), make_allocator, callbacks,
                           make_policy ? make_policy : PolicyFactory{});
            }
            if (choices.is_open() && !choices.flush())
                throw InputError(choices_path + ": write error (" + os_reason() + ")");
            return py::make_tuple(csv_header(false), rows);
        },
        py::arg("layouts"), py::arg("participants"), py::arg("seed"), py::arg("design"), py::arg("human"),
        py::arg("options"), py::arg("beta_choice_spread"), py::arg("bezier_b_spread"), py::arg("avoiders"),
        py::arg("common_random_numbers"), py::arg("dt"), py::arg("time_limit"), py::arg("replan_latency"),
        py::arg("allocator"), py::arg("allocator_time_limit"), py::arg("jobs"), py::arg("choices"),
        py::arg("policy_factory"));
}

}  // namespace hrc::python
