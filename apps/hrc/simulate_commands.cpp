// `hrc simulate`, `hrc experiment`, `hrc merge` and `hrc calibrate`: parse, call
// the library, print.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/calibration.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/io/fit_json.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/io/merge.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/summary.hpp"
#include "hrc/io/trace.hpp"
#include "hrc/io/trajectory_csv.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/io/trial_files.hpp"
#include "hrc/problem_builder.hpp"
#include "hrc/simulation.hpp"
#include "hrc/trial_setup.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace hrc::cli {
namespace {

/// The options of the trial's parameters, from hrc/trial_setup.hpp's table
/// (their names, help, and which human or robot takes each): the numeric
/// ones bound to `bound` through the table's set (so a parameter added to the
/// table is an option here with nothing else to write), the kinds, the
/// scripted order and the trajectory as text.
struct ModelArgs {
    explicit ModelArgs(TrialSettings& to) : bound(&to) {}
    TrialSettings* bound;  // what the numeric options set (hrc experiment's: copied into its settings)
    std::string human = std::string(to_string(HumanModel{}.kind));
    std::string order;
    std::string trajectory;  // hrc simulate --human trajectory: the recorded motion
    bool straight = false;
    std::string allocator = std::string(to_string(TrialSettings{}.allocator));
    /// Every option bound to a parameter of the table, by the parameter's library name.
    std::vector<std::pair<std::string_view, CLI::Option*>> options;
    /// The parameters given on the command line (library names), for check_parameters_apply.
    std::vector<std::string_view> given() const {
        std::vector<std::string_view> out;
        for (const auto& [name, option] : options)
            if (cli::given(option)) out.push_back(name);
        return out;
    }
    bool given(std::string_view name) const {
        for (const auto& [n, option] : options)
            if (n == name) return cli::given(option);
        return false;
    }
};

/// The table's help for this command.
std::string help_of(const TrialParameter& p, bool experiment) {
    return std::string(experiment && !p.experiment_help.empty() ? p.experiment_help : p.help);
}

/// Adds the option of the table's parameter `name`, bound to `variable`.
template <class T>
CLI::Option* add_parameter(CLI::App& cmd, ModelArgs& m, std::string_view name, T& variable, bool experiment,
                           bool show_default = true) {
    const TrialParameter& p = trial_parameter(name);
    CLI::Option* o = cmd.add_option(std::string(p.option), variable, help_of(p, experiment));
    if (show_default) o->capture_default_str();
    m.options.emplace_back(p.name, o);
    return o;
}

/// Adds the option of a numeric parameter of the table: set through the table, its default shown as CLI11 shows
/// a bound variable's.
CLI::Option* add_numeric_parameter(CLI::App& cmd, ModelArgs& m, const TrialParameter& p, bool experiment) {
    TrialSettings& bound = *m.bound;
    CLI::Option* o =
        p.integer ? cmd.add_option_function<int>(
                           std::string(p.option), [&bound, &p](int v) { p.set(bound, v); }, help_of(p, experiment))
                        ->check(integer_value)
                        ->default_str(CLI::detail::to_string(static_cast<int>(p.get(bound))))
                  : cmd.add_option_function<double>(
                           std::string(p.option), [&bound, &p](double v) { p.set(bound, v); }, help_of(p, experiment))
                        ->default_str(CLI::detail::to_string(p.get(bound)));
    if (!p.cli_type.empty()) o->type_name(std::string(p.cli_type));
    m.options.emplace_back(p.name, o);
    return o;
}

/// Every option of the table's trial parameters but the robot and the seed
/// (each command's own), in the table's order; `trajectory`: hrc simulate,
/// which can run a recorded trajectory (--human trajectory).
void add_model_options(CLI::App& cmd, ModelArgs& m, bool trajectory = false) {
    const bool experiment = !trajectory;
    std::vector<std::string> humans;
    for (HumanKind k : all_human_kinds)
        if (trajectory || k != HumanKind::trajectory) humans.emplace_back(to_string(k));
    CLI::Option* bezier_b = nullptr;
    for (const TrialParameter& p : trial_parameters()) {
        if (p.experiment || p.name == "robot" || p.name == "seed") continue;
        if (p.set) {
            CLI::Option* o = add_numeric_parameter(cmd, m, p, experiment);
            if (p.name == "bezier b") bezier_b = o;
            if (p.name == "time limit")
                deprecated_alias(cmd, "--time-limit", o, m.bound->trial.time_limit);  // checked against o
        } else if (p.name == "human") {
            add_parameter(cmd, m, p.name, m.human, experiment)->check(CLI::IsMember(humans));
        } else if (p.name == "trajectory") {
            if (trajectory) add_parameter(cmd, m, p.name, m.trajectory, experiment, false);
        } else if (p.name == "order") {
            add_parameter(cmd, m, p.name, m.order, experiment, false);
        } else if (p.name == "straight") {
            m.options.emplace_back(
                p.name, cmd.add_flag(std::string(p.option), m.straight, std::string(p.help))->excludes(bezier_b));
        } else if (p.name == "allocator") {
            add_parameter(cmd, m, p.name, m.allocator, experiment)->check(CLI::IsMember({"search", "milp"}));
        } else {
            throw LogicError("hrc: the CLI binds no option for the trial parameter \"" + std::string(p.name) + "\"");
        }
    }
}

/// Completes the human model the options were bound to (--straight, a
/// scripted order, a recorded trajectory), once check_parameters_apply has
/// refused what the chosen model would ignore; the values themselves are the
/// library's to validate. `layout`: the single layout of hrc simulate.
void complete_model(const ModelArgs& m, HumanModel& h, const Layout* layout, const std::string& layout_file = "") {
    if (m.straight) h.motion.b = 0;
    if (!layout) return;
    if (h.kind == HumanKind::trajectory) h.trajectory = read_trajectory_csv(m.trajectory);
    if (h.kind == HumanKind::scripted) as_usage([&] { h.script = parse_task_order(*layout, m.order, layout_file); });
}

// ---------------------------------------------------------------------------
// hrc simulate

struct SimulateArgs {
    std::string layout;
    std::string robot;
    std::string trace;
    bool force = false;
    std::string choices;
    std::string samples;     // the steering or trajectory human's samples, as CSV
    TrialSettings settings;  // --seed and the model options
    ModelArgs model{settings};
};

/// The library's trial setup of hrc simulate's settings, its errors in the
/// options' terms (a trajectory's sample errors name the file).
TrialSetup set_up_trial(const Layout& layout, const TrialSettings& settings, const ModelArgs& m) {
    try {
        return TrialSetup(layout, settings);
    } catch (const ParameterError& e) {
        if (e.parameter() == "trajectory") {
            // "trajectory: sample 3 (t = ...): ..." -> "FILE: sample 3 (t = ...): ..."
            const std::string what = e.what();
            throw InputError(m.trajectory + what.substr(what.find(':')));
        }
        throw UsageError(spelled_message(e, Spelling::cli));
    } catch (const InputError& e) {
        throw InputError(spelled_message(e, Spelling::cli));  // the MILP in a build without GLPK
    }
}

void simulate(SimulateArgs& a) {
    const Layout layout = load_layout(a.layout);
    TrialSettings& settings = a.settings;
    as_usage([&] {
        settings.robot = parse_robot_kind(a.robot);
        settings.allocator = parse_allocator_kind(a.model.allocator);
        settings.human.kind = parse_human_kind(a.model.human);
        check_parameters_apply(settings, a.model.given(), Spelling::cli);
    });
    complete_model(a.model, settings.human, &layout, a.layout);
    if (!a.samples.empty() && !moves_by_samples(settings.human.kind))
        throw UsageError("--samples: only the steering and trajectory humans move by samples (--human is " +
                         std::string(to_string(settings.human.kind)) + ")");
    // --trace -: the trace is stdout, so the result goes to stderr (docs/trace.md).
    const bool trace_stdout = a.trace == "-";
    std::ofstream trace_file;  // opened once the setup has accepted the settings, before the trial runs
    std::ostream* trace = trace_stdout ? &std::cout : !a.trace.empty() ? &trace_file : nullptr;
    settings.trial.record_decisions = !a.choices.empty();
    std::optional<TraceWriter> trace_writer;
    if (trace) settings.trial.observer = &trace_writer.emplace(*trace, layout);
    TrialSetup setup = set_up_trial(layout, settings, a.model);  // before a file is created
    if (!a.trace.empty() && !trace_stdout) refuse_overwrite(a.trace, a.force);
    if (!a.choices.empty()) refuse_overwrite(a.choices, a.force);
    if (!a.samples.empty()) refuse_overwrite(a.samples, a.force);
    if (trace == &trace_file) {
        errno = 0;
        trace_file.open(a.trace, std::ios::binary | std::ios::trunc);
        if (!trace_file) throw InputError(a.trace + ": cannot open the trace file for writing (" + os_reason() + ")");
    }
    std::ofstream choices;
    if (!a.choices.empty()) {
        errno = 0;
        choices.open(a.choices, std::ios::binary | std::ios::trunc);
        if (!choices) throw InputError(a.choices + ": cannot open the choices file for writing (" + os_reason() + ")");
    }
    if (trace) *trace << trace_header_record(layout, setup.settings(), HRC_VERSION) << '\n';
    const TrialResult& r = setup.run();
    // The layout as hrc experiment's CSV and seeds name it: the file's stem.
    const std::string layout_id = std::filesystem::path(a.layout).stem().string();
    const TrialRecord record = trial_record(layout, setup.settings(), r, layout_id);
    if (trace) {
        *trace << trace_result_record(record) << '\n';
        if (!trace->flush())
            throw InputError((trace_stdout ? std::string("stdout") : a.trace) + ": write error (" + os_reason() + ")");
    }
    if (choices.is_open()) {
        TrialSpec spec;
        spec.robot = settings.robot;
        spec.seed = settings.seed;
        write_choices_header(choices);
        for (const ChoiceRecord& c : choice_records(layout, spec, layout_id, r.decisions)) write_choice_row(choices, c);
        if (!choices.flush()) throw InputError(a.choices + ": write error (" + os_reason() + ")");
    }
    if (!a.samples.empty()) {
        errno = 0;
        std::ofstream out(a.samples, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(a.samples + ": cannot open the samples file for writing (" + os_reason() + ")");
        const auto samples = setup.trial().human_samples();
        write_trajectory_csv(out, Trajectory(samples.begin(), samples.end()));
        if (!out.flush()) throw InputError(a.samples + ": write error (" + os_reason() + ")");
    }
    (trace_stdout ? std::cerr : std::cout) << trial_record_json(record) << "\n";
}

// ---------------------------------------------------------------------------
// hrc experiment

std::atomic<bool> interrupted{false};
extern "C" void on_signal(int) { interrupted.store(true); }

struct ExperimentArgs {
    std::string layouts;
    std::string design = std::string(to_string(ExperimentSettings{}.design));
    ExperimentSettings settings;                        // --participants, --seed, the spreads
    TrialSettings trial = trial_settings_of(settings);  // the model options, onto the experiment's defaults
    int jobs = 0;
    std::string shard = std::to_string(Shard{}.index) + "/" + std::to_string(Shard{}.count);  // all trials
    std::string out;
    std::string choices;
    bool resume = false;
    bool force = false;
    bool timings = false;
    bool progress = false;
    ModelArgs model{trial};
};

class Progress {
public:
    explicit Progress(bool on) : on_(on), start_(std::chrono::steady_clock::now()) {}
    void update(std::size_t done, std::size_t total, bool final = false) {
        if (!on_) return;
        const auto now = std::chrono::steady_clock::now();
        if (!final && now - last_ < std::chrono::milliseconds(200)) return;
        last_ = now;
        const double secs = std::chrono::duration<double>(now - start_).count();
        if (done == 0 || secs <= 0) {
            // No rate and no ETA before the first trial: they would be 0 and mean nothing.
            std::fprintf(stderr, "\rhrc experiment: %zu/%zu trials   ", done, total);
        } else {
            const double rate = static_cast<double>(done) / secs;
            const double eta = static_cast<double>(total - done) / rate;
            std::fprintf(stderr, "\rhrc experiment: %zu/%zu trials, %.0f trials/s, ETA %.0f s   ", done, total, rate,
                         eta);
        }
        if (final) std::fprintf(stderr, "\n");
        std::fflush(stderr);
    }

private:
    bool on_;
    std::chrono::steady_clock::time_point start_, last_{};
};

int experiment(ExperimentArgs& a) {
    ExperimentSettings& settings = a.settings;
    a.trial.seed = settings.seed;  // --seed is the experiment's own
    set_trial_settings(settings, a.trial);
    as_usage([&] {
        settings.design = parse_design(a.design);
        settings.allocator = parse_allocator_kind(a.model.allocator);
        settings.human.kind = parse_human_kind(a.model.human);
        check_parameters_apply(settings, a.model.given(), Spelling::cli);
    });
    complete_model(a.model, settings.human, nullptr);
    as_usage([&] { validate(settings); });
    if (a.model.given("bezier_b spread") && a.model.straight)
        throw UsageError("--bezier-b-spread: --straight paths have no sideways deviation to spread");
    Shard shard;
    as_usage([&] { shard = parse_shard(a.shard); });
    if (a.resume && a.out.empty()) throw UsageError("--resume needs --out FILE.csv (a run on stdout cannot be resumed)");
    if (a.resume && a.force) throw UsageError("--resume and --force: choose one (finish the file, or replace it)");
    const int jobs = a.jobs > 0 ? a.jobs : available_cpus();
    settings.trial.record_decisions = !a.choices.empty();
    if (a.resume && !a.choices.empty())
        throw UsageError("--choices cannot be resumed (the finished trials' decisions are not in --out): "
                         "run the experiment again without --resume");

    const auto layouts =
        load_layout_dir(a.layouts.empty() ? default_stimuli("experiment") : std::filesystem::path(a.layouts));
    RunPlan plan;
    as_usage([&] {
        plan = plan_run(settings, layouts, shard, a.timings);
        for (const auto& l : layouts) validate_trial(l.layout, settings.human, settings.trial);
    });
    const AllocatorFactory make_allocator = allocator_factory(settings.allocator, settings.allocator_options);

    if (!a.choices.empty()) refuse_overwrite(a.choices, a.force);  // before --out is created
    std::optional<RunFileWriter> file;
    if (!a.out.empty()) {
        const std::filesystem::path path = a.out;
        check_run_file(path, a.resume ? RunFileMode::resume : a.force ? RunFileMode::replace : RunFileMode::create);
        if (a.resume) plan = plan_resume(path, std::move(plan), settings, layouts, jobs, make_allocator);
        file.emplace(path, plan);
        if (plan.resumed)
            std::fprintf(stderr, "hrc experiment: resuming %s: %zu of %zu trials already done, running %zu\n",
                         path.string().c_str(), plan.kept.size(), plan.keys.size(), plan.todo.size());
    } else {
        std::cout << plan.header << '\n';
    }

    std::ofstream choices;
    if (!a.choices.empty()) {
        errno = 0;
        choices.open(a.choices, std::ios::binary | std::ios::trunc);
        if (!choices) throw InputError(a.choices + ": cannot open the choices file for writing (" + os_reason() + ")");
        write_choices_header(choices);
    }

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    Progress progress(a.progress || isatty(STDERR_FILENO));
    std::size_t done = 0;
    std::vector<std::string> printed;  // the rows written to stdout (no --out)
    RunCallbacks callbacks;
    callbacks.stop = &interrupted;
    callbacks.on_row = [&](std::size_t, const TrialRow& row) {
        ++done;
        std::string line = csv_row(row, a.timings);
        if (choices.is_open()) {  // before the trial's row: a row in --out always has its decisions
            const Layout& layout = layouts[static_cast<std::size_t>(row.spec.layout)].layout;
            for (const ChoiceRecord& c : choice_records(layout, row.spec, row.layout_name, row.result.decisions))
                write_choice_row(choices, c);
            choices.flush();
        }
        if (file) {
            file->append(std::move(line));
            return;
        }
        std::cout << line << '\n';
        std::cout.flush();  // a finished trial is never lost
        printed.push_back(std::move(line));
    };
    callbacks.on_progress = [&](std::size_t n, std::size_t total) { progress.update(n, total); };
    run_trials(settings, layouts, plan.todo, jobs, make_allocator, callbacks);
    progress.update(done, plan.todo.size(), true);
    if (file)
        file->check();
    else if (!std::cout)
        throw InputError("stdout: write error (" + os_reason() + ")");
    if (choices.is_open() && !choices) throw InputError(a.choices + ": write error (" + os_reason() + ")");
    if (interrupted.load()) {
        if (file) {
            file->checkpoint();
            std::fprintf(stderr, "hrc experiment: interrupted; %zu trials of %zu are in %s (finish with --resume)\n",
                         file->rows().size(), plan.keys.size(), a.out.c_str());
        } else {
            std::fprintf(stderr,
                         "hrc experiment: interrupted; %zu trials of %zu were written to stdout (a run written with "
                         "--out FILE can be finished with --resume)\n",
                         printed.size(), plan.keys.size());
        }
        return 130;
    }
    if (file) file->finish();
    std::cerr << summary_table(plan.header, file ? file->rows() : printed);
    return 0;
}

// ---------------------------------------------------------------------------
// hrc merge

void merge(const std::vector<std::string>& files, const std::string& out_path, bool force) {
    std::vector<std::filesystem::path> shards(files.begin(), files.end());
    if (out_path.empty()) {
        merge_shards(shards, std::cout);
        return;
    }
    const std::filesystem::path path = out_path;
    refuse_overwrite(path, force);
    std::error_code ec;
    for (const auto& s : shards)
        if (std::filesystem::equivalent(s, path, ec))
            throw UsageError("--out " + out_path + " is one of the shards");
    merge_shard_files(shards, path);
}

// ---------------------------------------------------------------------------
// hrc calibrate

struct CalibrateArgs {
    std::string layouts;
    std::string robots = "all";
    ExperimentSettings settings;                        // --participants, --seed, --beta-choice-spread
    TrialSettings trial = trial_settings_of(settings);  // the model options, onto the experiment's defaults
    CalibrationOptions options;
    int jobs = 0;
    bool progress = false;
    ModelArgs model{trial};
};

constexpr OptionName calibration_option_names[] = {
    {"target", "--target"}, {"bracket", "--lower/--upper"}, {"tolerance", "--tolerance"}};

void calibrate(CalibrateArgs& a) {
    ExperimentSettings& settings = a.settings;
    a.trial.seed = settings.seed;  // --seed is the pilot's own
    set_trial_settings(settings, a.trial);
    if (a.model.given("beta_choice"))
        throw UsageError("--beta-choice: hrc calibrate finds the median beta_choice; give the estimate to reach "
                         "with --target");
    as_usage([&] {
        settings.allocator = parse_allocator_kind(a.model.allocator);
        settings.human.kind = parse_human_kind(a.model.human);
        check_parameters_apply(settings, a.model.given(), Spelling::cli);
    });
    complete_model(a.model, settings.human, nullptr);
    if (settings.human.kind != HumanKind::sees_robot && settings.human.kind != HumanKind::boltzmann)
        throw UsageError("--human: only the sees-robot and boltzmann humans have a beta_choice to calibrate (--human is " +
                         std::string(to_string(settings.human.kind)) + ")");
    as_usage([&] { validate(settings); });
    std::vector<std::optional<RobotKind>> robots;
    std::stringstream list(a.robots);
    for (std::string name; std::getline(list, name, ',');) {
        if (name == "all")
            robots.emplace_back(std::nullopt);
        else
            as_usage([&] { robots.emplace_back(parse_robot_kind(name)); });
    }
    if (robots.empty()) throw UsageError("--pilot-robot: give a robot, or all");
    a.options.jobs = a.jobs > 0 ? a.jobs : available_cpus();

    const auto layouts =
        load_layout_dir(a.layouts.empty() ? default_stimuli("calibrate") : std::filesystem::path(a.layouts));
    for (const auto& l : layouts) as_usage([&] { validate_trial(l.layout, settings.human, settings.trial); });
    const AllocatorFactory make_allocator = allocator_factory(settings.allocator, settings.allocator_options);
    const bool progress = a.progress || isatty(STDERR_FILENO);
    for (const auto& robot : robots) {
        const PilotDesign pilot{robot, settings};
        const std::string name = robot ? std::string(to_string(*robot)) : "all";
        int runs = 0;
        const auto on_point = [&](const CalibrationPoint& p) {
            ++runs;
            if (!progress) return;
            std::fprintf(stderr, "\rhrc calibrate: pilot robot %s, run %d: median %.6g gives %.6g   ", name.c_str(), runs,
                         p.median, p.estimate);
            std::fflush(stderr);
        };
        CalibrationResult result;
        as_usage([&] { result = calibrate_beta_choice(pilot, layouts, a.options, make_allocator, on_point); },
                 calibration_option_names);
        if (progress) std::fprintf(stderr, "\n");
        std::cout << calibration_json(result, pilot, a.options, static_cast<int>(layouts.size())) << std::endl;
    }
}

}  // namespace

void register_simulation(CLI::App& app) {
    auto sim_args = std::make_shared<SimulateArgs>();
    CLI::App* sim = app.add_subcommand("simulate", "run one trial and print its result as JSON");
    sim->add_option("LAYOUT", sim_args->layout, "layout file (JSON)")->required();
    add_parameter(*sim, sim_args->model, "robot", sim_args->robot, false, false)
        ->required()
        ->check(CLI::IsMember({"fixed", "reactive", "oracle", "bayesian"}));
    add_parameter(*sim, sim_args->model, "seed", sim_args->settings.seed, false)->check(seed_value);
    sim->add_option("--trace", sim_args->trace,
                    "write the trial's JSON Lines trace (docs/trace.md) to this file; - is stdout (the result "
                    "JSON then goes to stderr)");
    sim->add_option("--choices", sim_args->choices,
                    "write every decision of the human to this CSV (the format hrc fit reads; docs/model.md §7.8)");
    sim->add_option("--samples", sim_args->samples,
                    "steering and trajectory humans: write the human's samples to this CSV (t,x,y; the steering "
                    "human's reach one step past the end), which --human trajectory --trajectory replays exactly "
                    "and hrc infer reads");
    sim->add_flag("--force", sim_args->force, "replace an existing --trace, --choices or --samples file");
    add_model_options(*sim, sim_args->model, true);
    sim->callback([sim_args] { simulate(*sim_args); });

    auto ex_args = std::make_shared<ExperimentArgs>();
    CLI::App* ex = app.add_subcommand("experiment", "run a batch of trials (docs/model.md §8) and write CSV");
    ex->add_option("--layouts", ex_args->layouts, "folder of layouts (default: the shipped paper stimuli)");
    ex->add_option("--design", ex_args->design, "paper or all")
        ->check(CLI::IsMember({"paper", "all"}))
        ->capture_default_str();
    ex->add_option("--participants", ex_args->settings.participants, "simulated participants")
        ->check(integer_value)
        ->check(CLI::Range(1, 10000000))
        ->capture_default_str();
    add_parameter(*ex, ex_args->model, "seed", ex_args->settings.seed, true)->check(seed_value);
    ex->add_option("--jobs", ex_args->jobs, "worker threads (default: the CPUs this process may use)")
        ->check(integer_value)
        ->check(CLI::Range(1, 4096));
    ex->add_option("--shard", ex_args->shard, "run only shard K of N: K/N")->capture_default_str();
    ex->add_option("--out", ex_args->out, "CSV file (default: stdout); its settings go to FILE.meta.json");
    ex->add_flag("--resume", ex_args->resume, "finish the run in --out: run only the trials missing from it");
    ex->add_flag("--force", ex_args->force, "replace an existing --out (and its .meta.json) or --choices file");
    ex->add_option("--choices", ex_args->choices,
                   "write every decision of the simulated humans to this CSV, in trial order (the format hrc fit "
                   "reads; docs/model.md §7.8)");
    ex->add_flag("--timings", ex_args->timings, "add the allocator_ms column (not deterministic)");
    ex->add_flag("--progress", ex_args->progress, "show progress on stderr even when it is not a terminal");
    add_parameter(*ex, ex_args->model, "beta_choice spread", ex_args->settings.spread.beta_choice, true)
        ->check(CLI::NonNegativeNumber);
    add_parameter(*ex, ex_args->model, "bezier_b spread", ex_args->settings.spread.bezier_b, true)
        ->check(CLI::NonNegativeNumber);
    add_parameter(*ex, ex_args->model, "avoiders", ex_args->settings.spread.avoiders, true)
        ->check(CLI::Range(0.0, 1.0));
    ex->add_flag("--common-random-numbers", ex_args->settings.common_random_numbers,
                 "a participant's random stream for a layout is the same with every robot (docs/model.md §8.5)");
    add_model_options(*ex, ex_args->model);
    ex->callback([ex_args] {
        const int rc = experiment(*ex_args);
        if (rc != 0) throw Exit{rc};
    });

    auto cal_args = std::make_shared<CalibrateArgs>();
    CLI::App* cal = app.add_subcommand(
        "calibrate",
        "find the population median beta_choice for which the paper's estimator (a pooled blind fit of simulated "
        "pilot choices) returns --target (docs/model.md §8.4); one JSON line per pilot robot");
    cal->add_option("--layouts", cal_args->layouts, "the pilot's layouts (default: the shipped paper stimuli)");
    cal->add_option("--pilot-robot", cal_args->robots,
                    "the robot the pilot participants worked with: fixed, reactive, oracle, bayesian, or all (each "
                    "participant with all four, pooled); several, comma-separated, give one line each")
        ->capture_default_str();
    cal->add_option("--participants", cal_args->settings.participants, "pilot participants")
        ->check(integer_value)
        ->check(CLI::Range(1, 10000000))
        ->capture_default_str();
    cal->add_option("--seed", cal_args->settings.seed, "pilot seed, 0 .. 2^53-1 (the same for every run)")
        ->check(seed_value)
        ->capture_default_str();
    // The pilot's own help: they describe the pilot participants.
    cal_args->model.options.emplace_back(
        "beta_choice spread", cal->add_option("--beta-choice-spread", cal_args->settings.spread.beta_choice,
                                              "SD of ln(beta_choice) across pilot participants (docs/model.md §8.4)")
                                  ->check(CLI::NonNegativeNumber)
                                  ->capture_default_str());
    cal_args->model.options.emplace_back(
        "avoiders", cal->add_option("--avoiders", cal_args->settings.spread.avoiders,
                                    "sees-robot human: the fraction of pilot participants who avoid the robot's "
                                    "visible target (docs/model.md §8.4)")
                        ->check(CLI::Range(0.0, 1.0))
                        ->capture_default_str());
    cal->add_option("--target", cal_args->options.target, "the estimate to reach (the paper's fitted beta)")
        ->capture_default_str();
    cal->add_option("--lower", cal_args->options.lower, "the smallest median searched")->capture_default_str();
    cal->add_option("--upper", cal_args->options.upper, "the largest median searched")->capture_default_str();
    cal->add_option("--tolerance", cal_args->options.tolerance, "stop when upper / lower - 1 is below this")
        ->capture_default_str();
    cal->add_option("--jobs", cal_args->jobs, "worker threads (default: the CPUs this process may use)")
        ->check(integer_value)
        ->check(CLI::Range(1, 4096));
    cal->add_flag("--progress", cal_args->progress, "show each pilot run on stderr even when it is not a terminal");
    add_model_options(*cal, cal_args->model);
    cal->callback([cal_args] { calibrate(*cal_args); });

    auto merge_files = std::make_shared<std::vector<std::string>>();
    auto merge_out = std::make_shared<std::string>();
    auto merge_force = std::make_shared<bool>(false);
    CLI::App* mg = app.add_subcommand("merge", "check that shard CSVs form one complete run and write it");
    mg->add_option("SHARD", *merge_files, "shard CSV files (each with its .meta.json)")->required();
    mg->add_option("--out", *merge_out, "merged CSV file (default: stdout)");
    mg->add_flag("--force", *merge_force, "replace an existing --out file");
    mg->callback([merge_files, merge_out, merge_force] { merge(*merge_files, *merge_out, *merge_force); });
}

}  // namespace hrc::cli
