// `hrc simulate`, `hrc experiment`, `hrc merge` and `hrc calibrate`: parse, call
// the library, print.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/calibration.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/io/fit_json.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/problem_builder.hpp"
#include "hrc/io/merge.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/summary.hpp"
#include "hrc/io/trial_files.hpp"
#include "hrc/simulation.hpp"
#include "hrc/io/trajectory_csv.hpp"
#include "hrc/io/trace.hpp"
#include "hrc/io/trial_csv.hpp"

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

/// What simulate and experiment run: the library's structs, which the options
/// bind to (their defaults are the library's).
struct ModelSettings {
    HumanModel& human;
    InferenceParams& inference;
    TrialOptions& trial;
    AllocatorOptions& allocator;  // per solve time limit
};

/// The human model and inference options shared by simulate and experiment
/// that are not a field of a library struct.
struct ModelArgs {
    std::string human = std::string(to_string(HumanModel{}.kind));
    std::string order;
    std::string trajectory;  // hrc simulate --human trajectory: the recorded motion
    bool straight = false;
    std::string allocator = std::string(to_string(TrialSettings{}.allocator));
    // The options, to tell which were given (options that do nothing are refused).
    CLI::Option *order_opt = nullptr, *alpha_opt = nullptr, *beta_choice_opt = nullptr, *avoid_penalty_opt = nullptr;
    CLI::Option *trajectory_opt = nullptr, *reach_radius_opt = nullptr, *step_beta_opt = nullptr,
                *change_rate_opt = nullptr, *bezier_a_opt = nullptr, *bezier_b_opt = nullptr, *straight_opt = nullptr;
    std::vector<CLI::Option*> inference_opts;
};

/// `trajectory`: hrc simulate, which can run a recorded trajectory (--human trajectory).
void add_model_options(CLI::App& cmd, ModelArgs& m, const ModelSettings& s, bool trajectory = false) {
    std::vector<std::string> humans = {"sees-robot", "boltzmann", "optimal", "epsilon", "scripted", "steering"};
    if (trajectory) humans.push_back("trajectory");
    cmd.add_option("--human", m.human,
                   std::string("human model (docs/model.md §3): sees-robot avoids the one-agent task the robot is "
                               "visibly moving to; boltzmann is the same chooser blind to the robot; steering "
                               "chooses as sees-robot and steers toward its choice by noisy steps (§3.11)") +
                       (trajectory ? "; trajectory replays --trajectory FILE, open loop: the recorded person does "
                                     "not react to this robot (§3.10)"
                                   : ""))
        ->check(CLI::IsMember(humans))
        ->capture_default_str();
    if (trajectory)
        m.trajectory_opt = cmd.add_option("--trajectory", m.trajectory,
                                          "trajectory human: CSV with columns t,x,y (as hrc trajectory writes), from "
                                          "t = 0 at the layout's human start, the path linear between rows");
    m.reach_radius_opt = cmd.add_option("--reach-radius", s.human.reach_radius,
                                        "steering and trajectory humans: a task is reached on entering this disc "
                                        "around it [units] (the study page's task marker)")
                             ->capture_default_str();
    m.step_beta_opt = cmd.add_option("--step-beta", s.human.steering.beta,
                                     "steering human: rationality of its steps (0: a random walk)")
                          ->capture_default_str();
    m.change_rate_opt = cmd.add_option("--change-rate", s.human.steering.change_rate,
                                       "steering human: rate of picking anew while moving [1/s]")
                            ->capture_default_str();
    m.avoid_penalty_opt =
        cmd.add_option("--avoid-penalty", s.human.avoid_penalty,
                       "sees-robot human: distance added to the robot's visible one-agent target [units]; inf: never "
                       "chosen while another task remains")
            ->capture_default_str();
    m.order_opt = cmd.add_option("--order", m.order, "scripted human: every task id once, in order: ID,ID,...");
    m.alpha_opt = cmd.add_option("--alpha", s.human.alpha, "epsilon human: probability of the optimal choice")
                      ->capture_default_str();
    m.beta_choice_opt = cmd.add_option("--beta-choice", s.human.beta_choice, "Boltzmann human: beta_choice [1/units]; in hrc experiment the participants' median (docs/model.md §8.4)")
                            ->capture_default_str();
    m.bezier_a_opt = cmd.add_option("--bezier-a", s.human.motion.a, "human motion: control point along the track")
                         ->capture_default_str();
    CLI::Option* b = cmd.add_option("--bezier-b", s.human.motion.b, "human motion: sideways deviation (0 = straight)")
                         ->capture_default_str();
    m.bezier_b_opt = b;
    m.straight_opt =
        cmd.add_flag("--straight", m.straight, "straight-line human motion (same as --bezier-b 0)")->excludes(b);
    cmd.add_option("--dt", s.trial.dt, "observation time step [s]")->capture_default_str();
    CLI::Option* limit =
        cmd.add_option("--trial-time-limit", s.trial.time_limit, "simulated seconds before a trial fails")
            ->type_name("SECONDS")
            ->capture_default_str();
    deprecated_alias(cmd, "--time-limit", limit, s.trial.time_limit);
    cmd.add_option("--replan-latency", s.trial.replan_latency,
                   "simulated seconds from the state a re-plan is computed from to its taking effect; the robot "
                   "follows its old plan meanwhile (docs/model.md §6.10)")
        ->type_name("SECONDS")
        ->capture_default_str();
    cmd.add_option("--allocator", m.allocator, "task allocator")
        ->check(CLI::IsMember({"search", "milp"}))
        ->capture_default_str();
    cmd.add_option("--allocator-time-limit", s.allocator.time_limit,
                   "per allocator solve [s], in (0, 86400]; when it runs out, the best plan found")
        ->type_name("SECONDS")
        ->capture_default_str();
    m.inference_opts = {
        cmd.add_option("--beta", s.inference.beta, "inference: rationality beta")->capture_default_str(),
        cmd.add_option("--gamma", s.inference.gamma, "inference: discount gamma")->capture_default_str(),
        cmd.add_option("--utility", s.inference.utility, "inference: goal reward U")->capture_default_str(),
        cmd.add_option("--cost", s.inference.cost, "inference: running cost c")->capture_default_str(),
        cmd.add_option("--headings", s.inference.headings, "inference: headings K")
            ->check(integer_value)
            ->capture_default_str(),
    };
}

/// Completes the human model the options were bound to (its kind, --straight,
/// a scripted order) and refuses options that the chosen model would ignore;
/// the values themselves are the library's to validate. `layout`: the single
/// layout of hrc simulate (nullptr: hrc experiment).
void complete_model(const ModelArgs& m, const ModelSettings& s, const Layout* layout,
                    const std::string& layout_file = "") {
    HumanModel& h = s.human;
    as_usage([&] { h.kind = parse_human_kind(m.human); });
    const std::string_view kind = to_string(h.kind);
    if (given(m.order_opt) && h.kind != HumanKind::scripted)
        throw UsageError("--order: only the scripted human follows an order (--human is " + std::string(kind) +
                         "; add --human scripted)");
    if (given(m.alpha_opt) && h.kind != HumanKind::epsilon)
        throw UsageError("--alpha: only the epsilon human has alpha (--human is " + std::string(kind) +
                         "; add --human epsilon)");
    const bool chooses =
        h.kind == HumanKind::boltzmann || h.kind == HumanKind::sees_robot || h.kind == HumanKind::steering;
    if (given(m.beta_choice_opt) && !chooses)
        throw UsageError(
            "--beta-choice: only the sees-robot, boltzmann and steering humans have beta_choice (--human is " +
            std::string(kind) + ")");
    if (given(m.avoid_penalty_opt) && h.kind != HumanKind::sees_robot && h.kind != HumanKind::steering)
        throw UsageError(
            "--avoid-penalty: only the sees-robot and steering humans avoid the robot's target (--human is " +
            std::string(kind) + "; add --human sees-robot)");
    for (const CLI::Option* o : {m.step_beta_opt, m.change_rate_opt})
        if (given(o) && h.kind != HumanKind::steering)
            throw UsageError(o->get_name() + ": only the steering human steps (--human is " + std::string(kind) +
                             "; add --human steering)");
    if (given(m.reach_radius_opt) && !moves_by_samples(h.kind))
        throw UsageError("--reach-radius: only the steering and trajectory humans reach tasks by a disc (--human is " +
                         std::string(kind) + ")");
    if (moves_by_samples(h.kind))
        for (const CLI::Option* o : {m.bezier_a_opt, m.bezier_b_opt, m.straight_opt})
            if (given(o))
                throw UsageError(o->get_name() + ": the " + std::string(kind) +
                                 " human does not move on Bezier paths (docs/model.md §3.10)");
    if (given(m.trajectory_opt) && h.kind != HumanKind::trajectory)
        throw UsageError("--trajectory: only the trajectory human replays one (--human is " + std::string(kind) +
                         "; add --human trajectory)");
    if (h.kind == HumanKind::trajectory) {
        if (m.trajectory.empty()) throw UsageError("--human trajectory needs --trajectory FILE.csv (t,x,y)");
        h.trajectory = read_trajectory_csv(m.trajectory);
        try {
            (void)given_motion(*layout, h.trajectory, h.reach_radius);
        } catch (const ParameterError& e) {
            if (e.parameter() == "reach radius") throw UsageError(in_option_terms(e, model_option_names));
            // "trajectory: sample 3 (t = ...): ..." -> "FILE: sample 3 (t = ...): ..."
            const std::string what = e.what();
            throw InputError(m.trajectory + what.substr(what.find(':')));
        }
    }
    if (m.straight) h.motion.b = 0;
    if (h.kind == HumanKind::scripted) {
        if (m.order.empty()) throw UsageError("--human scripted needs --order ID,ID,... (every task id once)");
        if (!layout)
            throw UsageError("--order: hrc experiment runs many layouts; a scripted human is for hrc simulate LAYOUT");
        as_usage([&] { h.script = parse_task_order(*layout, m.order, layout_file); }, model_option_names);
    }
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
    ModelArgs model;
    ModelSettings model_settings() {
        return {settings.human, settings.inference, settings.trial, settings.allocator_options};
    }
};

void simulate(SimulateArgs& a) {
    const Layout layout = load_layout(a.layout);
    TrialSettings& settings = a.settings;
    as_usage([&] {
        settings.robot = parse_robot_kind(a.robot);
        settings.allocator = parse_allocator_kind(a.model.allocator);
    });
    complete_model(a.model, a.model_settings(), &layout, a.layout);
    as_usage([&] { validate(settings, layout); }, model_option_names);  // before a file is created
    if (settings.robot != RobotKind::bayesian)
        for (const CLI::Option* o : a.model.inference_opts)
            if (given(o))
                throw UsageError(o->get_name() + ": only the bayesian robot infers goals (--robot is " +
                                 std::string(to_string(settings.robot)) + ")");
    auto allocator = make_named_allocator(a.model.allocator, settings.allocator_options, "--allocator");
    // --trace -: the trace is stdout, so the result goes to stderr (docs/trace.md).
    const bool trace_stdout = a.trace == "-";
    if (!a.trace.empty() && !trace_stdout) refuse_overwrite(a.trace, a.force);
    if (!a.choices.empty()) refuse_overwrite(a.choices, a.force);
    if (!a.samples.empty() && !moves_by_samples(settings.human.kind))
        throw UsageError("--samples: only the steering and trajectory humans move by samples (--human is " +
                         std::string(to_string(settings.human.kind)) + ")");
    if (!a.samples.empty()) refuse_overwrite(a.samples, a.force);
    std::ofstream trace_file;
    std::ostream* trace = nullptr;
    if (trace_stdout) {
        trace = &std::cout;
    } else if (!a.trace.empty()) {
        errno = 0;
        trace_file.open(a.trace, std::ios::binary | std::ios::trunc);
        if (!trace_file) throw InputError(a.trace + ": cannot open the trace file for writing (" + os_reason() + ")");
        trace = &trace_file;
    }
    settings.trial.record_decisions = !a.choices.empty();
    std::ofstream choices;
    if (!a.choices.empty()) {
        errno = 0;
        choices.open(a.choices, std::ios::binary | std::ios::trunc);
        if (!choices) throw InputError(a.choices + ": cannot open the choices file for writing (" + os_reason() + ")");
    }
    std::optional<TraceWriter> trace_writer;
    if (trace) {
        *trace << trace_header_record(layout, settings, HRC_VERSION) << '\n';
        settings.trial.observer = &trace_writer.emplace(*trace, layout);
    }
    const auto robot = make_robot(settings.robot, layout, settings.inference);
    Trial trial(layout, *robot, settings.human, settings.seed, allocator.get(), settings.trial);
    while (trial.advance()) {
    }
    const TrialResult& r = trial.result();
    // The layout as hrc experiment's CSV and seeds name it: the file's stem.
    const std::string layout_id = std::filesystem::path(a.layout).stem().string();
    const std::string result = trial_result_json(layout, settings, r, layout_id);
    if (trace) {
        *trace << trace_result_record(result) << '\n';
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
        write_trajectory_csv(out, Trajectory(trial.human_samples().begin(), trial.human_samples().end()));
        if (!out.flush()) throw InputError(a.samples + ": write error (" + os_reason() + ")");
    }
    (trace_stdout ? std::cerr : std::cout) << result << "\n";
}

// ---------------------------------------------------------------------------
// hrc experiment

std::atomic<bool> interrupted{false};
extern "C" void on_signal(int) { interrupted.store(true); }

struct ExperimentArgs {
    std::string layouts;
    std::string design = std::string(to_string(ExperimentSettings{}.design));
    ExperimentSettings settings;  // --participants, --seed, the spreads and the model options
    int jobs = 0;
    std::string shard = std::to_string(Shard{}.index) + "/" + std::to_string(Shard{}.count);  // all trials
    std::string out;
    std::string choices;
    bool resume = false;
    bool force = false;
    bool timings = false;
    bool progress = false;
    ModelArgs model;
    ModelSettings model_settings() {
        return {settings.human, settings.inference, settings.trial, settings.allocator_options};
    }
    CLI::Option *beta_choice_spread_opt = nullptr, *bezier_b_spread_opt = nullptr;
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
    as_usage([&] {
        settings.design = parse_design(a.design);
        settings.allocator = parse_allocator_kind(a.model.allocator);
    });
    complete_model(a.model, a.model_settings(), nullptr);
    as_usage([&] { validate(settings); }, model_option_names);
    if (given(a.beta_choice_spread_opt) && settings.human.kind != HumanKind::sees_robot &&
        settings.human.kind != HumanKind::boltzmann && settings.human.kind != HumanKind::steering)
        throw UsageError(
            "--beta-choice-spread: only the sees-robot, boltzmann and steering humans have beta_choice "
            "(--human is " +
            std::string(to_string(settings.human.kind)) + ")");
    if (given(a.bezier_b_spread_opt) && moves_by_samples(settings.human.kind))
        throw UsageError("--bezier-b-spread: the " + std::string(to_string(settings.human.kind)) +
                         " human does not move on Bezier paths (docs/model.md §3.10)");
    if (given(a.bezier_b_spread_opt) && a.model.straight)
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
    const std::string allocator_name = a.model.allocator;
    const AllocatorFactory make_allocator = [&] {
        return make_named_allocator(allocator_name, settings.allocator_options, "--allocator");
    };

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
    ExperimentSettings settings;  // --participants, --seed, --beta-choice-spread and the model options
    CalibrationOptions options;
    int jobs = 0;
    bool progress = false;
    ModelArgs model;
    ModelSettings model_settings() {
        return {settings.human, settings.inference, settings.trial, settings.allocator_options};
    }
};

constexpr OptionName calibration_option_names[] = {
    {"target", "--target"}, {"bracket", "--lower/--upper"}, {"tolerance", "--tolerance"}};

void calibrate(CalibrateArgs& a) {
    ExperimentSettings& settings = a.settings;
    as_usage([&] { settings.allocator = parse_allocator_kind(a.model.allocator); });
    if (given(a.model.beta_choice_opt))
        throw UsageError("--beta-choice: hrc calibrate finds the median beta_choice; give the estimate to reach "
                         "with --target");
    complete_model(a.model, a.model_settings(), nullptr);
    if (settings.human.kind != HumanKind::sees_robot && settings.human.kind != HumanKind::boltzmann)
        throw UsageError("--human: only the sees-robot and boltzmann humans have a beta_choice to calibrate (--human is " +
                         std::string(to_string(settings.human.kind)) + ")");
    as_usage([&] { validate(settings); }, model_option_names);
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
    const std::string allocator_name = a.model.allocator;
    const AllocatorFactory make_allocator = [&] {
        return make_named_allocator(allocator_name, settings.allocator_options, "--allocator");
    };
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
    sim->add_option("--robot", sim_args->robot, "robot policy")
        ->required()
        ->check(CLI::IsMember({"fixed", "reactive", "oracle", "bayesian"}));
    sim->add_option("--seed", sim_args->settings.seed,
                    "seed of the trial's random stream, 0 .. 2^53-1 (the CSV's seed column)")
        ->check(seed_value)
        ->capture_default_str();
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
    add_model_options(*sim, sim_args->model, sim_args->model_settings(), true);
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
    ex->add_option("--seed", ex_args->settings.seed, "experiment seed, 0 .. 2^53-1")
        ->check(seed_value)
        ->capture_default_str();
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
    ex_args->beta_choice_spread_opt =
        ex->add_option("--beta-choice-spread", ex_args->settings.spread.beta_choice,
                       "participants differ: SD of ln(beta_choice) across participants, around --beta-choice "
                       "(docs/model.md §8.4; 0: all alike)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    ex_args->bezier_b_spread_opt =
        ex->add_option("--bezier-b-spread", ex_args->settings.spread.bezier_b,
                       "participants differ: SD of ln(b) across participants, around --bezier-b (0: all alike)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
    ex->add_option("--avoiders", ex_args->settings.spread.avoiders,
                   "sees-robot human: the fraction of participants who avoid the robot's visible target (with "
                   "--avoid-penalty); the others race it, choosing as the blind human (docs/model.md §8.4)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    ex->add_flag("--common-random-numbers", ex_args->settings.common_random_numbers,
                 "a participant's random stream for a layout is the same with every robot (docs/model.md §8.5)");
    add_model_options(*ex, ex_args->model, ex_args->model_settings());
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
    cal->add_option("--beta-choice-spread", cal_args->settings.spread.beta_choice,
                    "SD of ln(beta_choice) across pilot participants (docs/model.md §8.4)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cal->add_option("--avoiders", cal_args->settings.spread.avoiders,
                    "sees-robot human: the fraction of pilot participants who avoid the robot's visible target "
                    "(docs/model.md §8.4)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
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
    add_model_options(*cal, cal_args->model, cal_args->model_settings());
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
