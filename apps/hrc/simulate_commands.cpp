// `hrc simulate`, `hrc experiment` and `hrc merge`: parse, call the library, print.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/problem_builder.hpp"
#include "hrc/run_files.hpp"
#include "hrc/simulation.hpp"
#include "hrc/trace.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace hrc::cli {
namespace {

/// Human model and inference options shared by simulate and experiment.
struct ModelArgs {
    std::string human = "sees-robot";
    std::string order;
    double alpha = 0.9;
    double beta_choice = 1.05;
    double avoid_penalty = std::numeric_limits<double>::infinity();
    double bezier_a = 0.25, bezier_b = 0.35;
    bool straight = false;
    double dt = 0.05;
    double time_limit = 1000;
    std::string allocator = "search";
    double allocator_time_limit = 10.0;  // per solve [s]
    InferenceParams inference;
};

void add_model_options(CLI::App& cmd, ModelArgs& m) {
    cmd.add_option("--human", m.human,
                   "human model (docs/model.md §3): sees-robot avoids the one-agent task the robot is visibly "
                   "moving to; boltzmann is the same chooser blind to the robot")
        ->check(CLI::IsMember({"sees-robot", "boltzmann", "optimal", "epsilon", "scripted"}))
        ->capture_default_str();
    cmd.add_option("--avoid-penalty", m.avoid_penalty,
                   "sees-robot human: distance added to the robot's visible one-agent target [units]; inf: never "
                   "chosen while another task remains")
        ->capture_default_str();
    cmd.add_option("--order", m.order, "scripted human: task ids in order, ID,ID,...");
    cmd.add_option("--alpha", m.alpha, "epsilon human: probability of the optimal choice")->capture_default_str();
    cmd.add_option("--beta-choice", m.beta_choice, "Boltzmann human: beta_choice [1/units]")->capture_default_str();
    cmd.add_option("--bezier-a", m.bezier_a, "human motion: control point along the track")->capture_default_str();
    cmd.add_option("--bezier-b", m.bezier_b, "human motion: sideways deviation (0 = straight)")->capture_default_str();
    cmd.add_flag("--straight", m.straight, "straight-line human motion (same as --bezier-b 0)");
    cmd.add_option("--dt", m.dt, "observation time step [s]")->capture_default_str();
    cmd.add_option("--time-limit", m.time_limit, "simulated seconds before a trial fails")->capture_default_str();
    cmd.add_option("--allocator", m.allocator, "task allocator")
        ->check(CLI::IsMember({"search", "milp"}))
        ->capture_default_str();
    cmd.add_option("--allocator-time-limit", m.allocator_time_limit,
                   "per allocator solve [s], in (0, 86400]; when it runs out, the best plan found")
        ->type_name("SECONDS")
        ->capture_default_str();
    cmd.add_option("--beta", m.inference.beta, "inference: rationality beta")->capture_default_str();
    cmd.add_option("--gamma", m.inference.gamma, "inference: discount gamma")->capture_default_str();
    cmd.add_option("--utility", m.inference.utility, "inference: goal reward U")->capture_default_str();
    cmd.add_option("--cost", m.inference.cost, "inference: running cost c")->capture_default_str();
    cmd.add_option("--headings", m.inference.headings, "inference: headings K")->capture_default_str();
}

HumanModel human_model(const ModelArgs& m, const Layout* layout) {
    HumanModel h;
    h.kind = parse_human_kind(m.human);
    h.alpha = m.alpha;
    h.beta_choice = m.beta_choice;
    h.avoid_penalty = m.avoid_penalty;
    h.motion = {m.bezier_a, m.straight ? 0.0 : m.bezier_b};
    if (!m.order.empty()) {
        if (!layout) throw ParameterError("--order: a scripted order needs a single layout (hrc simulate)");
        std::stringstream ids(m.order);
        for (std::string id; std::getline(ids, id, ',');) h.script.push_back(require_task(*layout, id, "--order"));
    }
    if (h.kind == HumanKind::scripted && h.script.empty())
        throw ParameterError("--human scripted needs --order ID,ID,...");
    validate(m.inference);
    return h;
}

// ---------------------------------------------------------------------------
// hrc simulate

struct SimulateArgs {
    std::string layout;
    std::string robot;
    std::uint64_t seed = 1;
    std::string trace;
    std::string choices;
    ModelArgs model;
};

void simulate(const SimulateArgs& a) {
    const Layout layout = load_layout(a.layout);
    TrialSettings settings;
    settings.robot = parse_robot_kind(a.robot);
    settings.seed = a.seed;
    settings.allocator = parse_allocator_kind(a.model.allocator);
    settings.human = human_model(a.model, &layout);
    settings.inference = a.model.inference;
    settings.trial.dt = a.model.dt;
    settings.trial.time_limit = a.model.time_limit;
    settings.allocator_options = allocator_options(a.model.allocator_time_limit, "--allocator-time-limit");
    auto robot = make_robot(settings.robot, layout, settings.inference);
    auto allocator = make_named_allocator(a.model.allocator, settings.allocator_options, "--allocator");
    TrialOptions options = settings.trial;
    validate_trial(layout, settings.human, options);  // before a trace file is created
    // --trace -: the trace is stdout, so the result goes to stderr (docs/trace.md).
    const bool trace_stdout = a.trace == "-";
    std::ofstream trace_file;
    std::ostream* trace = nullptr;
    if (trace_stdout) {
        trace = &std::cout;
    } else if (!a.trace.empty()) {
        trace_file.open(a.trace, std::ios::binary | std::ios::trunc);
        if (!trace_file) throw InputError(a.trace + ": cannot open the trace file for writing");
        trace = &trace_file;
    }
    options.record_decisions = !a.choices.empty();
    std::ofstream choices;
    if (!a.choices.empty()) {
        choices.open(a.choices, std::ios::binary | std::ios::trunc);
        if (!choices) throw InputError(a.choices + ": cannot open the choices file for writing");
    }
    if (trace) {
        *trace << trace_header_record(layout, settings, HRC_VERSION) << '\n';
        options.trace = trace;
    }
    const TrialResult r = run_trial(layout, *robot, settings.human, settings.seed, *allocator, options);
    const std::string result = trial_result_json(layout, settings, r);
    if (trace) {
        *trace << trace_result_record(result) << '\n';
        if (!trace->flush()) throw InputError((trace_stdout ? std::string("stdout") : a.trace) + ": write error");
    }
    if (choices.is_open()) {
        TrialSpec spec;
        spec.robot = settings.robot;
        spec.seed = a.seed;
        write_choices_header(choices);
        for (const ChoiceRecord& c : choice_records(layout, spec, layout.name, r.decisions)) write_choice_row(choices, c);
        if (!choices.flush()) throw InputError(a.choices + ": write error");
    }
    (trace_stdout ? std::cerr : std::cout) << result << "\n";
}

// ---------------------------------------------------------------------------
// hrc experiment

std::atomic<bool> interrupted{false};
extern "C" void on_signal(int) { interrupted.store(true); }

struct ExperimentArgs {
    std::string layouts;
    std::string design = "paper";
    int participants = 196;
    std::uint64_t seed = 1;
    int jobs = 0;
    std::string shard = "1/1";
    std::string out;
    std::string choices;
    bool resume = false;
    bool timings = false;
    bool progress = false;
    ParticipantSpread spread;
    bool common_random_numbers = false;
    ModelArgs model;
};

std::filesystem::path default_layouts() {
    const std::filesystem::path paper = std::filesystem::path(HRC_DATA_DIR) / "layouts" / "paper";
    if (std::filesystem::is_directory(paper)) return paper;
    return std::filesystem::path(HRC_DATA_DIR) / "layouts" / "examples";
}

class Progress {
public:
    explicit Progress(bool on) : on_(on), start_(std::chrono::steady_clock::now()) {}
    void update(std::size_t done, std::size_t total, bool final = false) {
        if (!on_) return;
        const auto now = std::chrono::steady_clock::now();
        if (!final && now - last_ < std::chrono::milliseconds(200)) return;
        last_ = now;
        const double secs = std::chrono::duration<double>(now - start_).count();
        const double rate = secs > 0 ? static_cast<double>(done) / secs : 0.0;
        const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
        std::fprintf(stderr, "\rhrc experiment: %zu/%zu trials, %.0f trials/s, ETA %.0f s   ", done, total, rate, eta);
        if (final) std::fprintf(stderr, "\n");
        std::fflush(stderr);
    }

private:
    bool on_;
    std::chrono::steady_clock::time_point start_, last_{};
};

int experiment(const ExperimentArgs& a) {
    ExperimentSettings settings;
    settings.design = parse_design(a.design);
    settings.participants = a.participants;
    settings.seed = a.seed;
    settings.allocator = parse_allocator_kind(a.model.allocator);
    settings.allocator_time_limit =
        allocator_options(a.model.allocator_time_limit, "--allocator-time-limit").time_limit;
    settings.human = human_model(a.model, nullptr);
    settings.spread = a.spread;
    settings.common_random_numbers = a.common_random_numbers;
    settings.inference = a.model.inference;
    settings.trial.dt = a.model.dt;
    settings.trial.time_limit = a.model.time_limit;
    settings.trial.record_decisions = !a.choices.empty();
    const Shard shard = parse_shard(a.shard);
    const int jobs = a.jobs > 0 ? a.jobs : available_cpus();
    if (a.resume && a.out.empty()) throw ParameterError("--resume needs --out FILE.csv");
    if (a.resume && !a.choices.empty())
        throw ParameterError("--choices cannot be resumed (the finished trials' decisions are not in --out): "
                             "run the experiment again without --resume");

    const auto layouts = load_layout_dir(a.layouts.empty() ? default_layouts() : std::filesystem::path(a.layouts));
    const auto all = make_trials(settings, layouts);
    const auto [begin, end] = shard_range(all.size(), shard);
    const RunMeta meta{settings_json(settings, layouts), shard, begin, end, all.size(), a.timings};
    const std::string header = csv_header(a.timings);

    // The rows this run already has (resume) and the trials still to run.
    std::vector<std::string> kept;
    std::vector<TrialSpec> todo;
    std::vector<std::string> keys;  // per shard trial, its key
    for (std::size_t i = begin; i < end; ++i)
        keys.push_back(trial_key(all[i], layouts[static_cast<std::size_t>(all[i].layout)].name));
    std::ofstream file;
    std::ostream* out = &std::cout;
    const std::filesystem::path path = a.out;
    if (!a.out.empty()) {
        // The file is rewritten and renamed on resume and gets a .meta.json
        // sibling: a device or a directory (say /dev/null) must not be.
        std::error_code ec;
        if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
            throw InputError(path.string() + ": --out must be a regular file (or a new one), not a device or directory");
        std::set<std::string> have;
        if (a.resume && std::filesystem::exists(path)) {
            const RunMeta old = read_meta(path);
            if (old.settings != meta.settings || old.shard.index != shard.index || old.shard.count != shard.count ||
                old.timings != a.timings)
                throw InputError(path.string() + ": was written with other settings (see " + meta_path(path).string() +
                                 "); resume with the same options, or choose another --out");
            TrialCsv csv = read_trial_csv(path);
            if (csv.header != header)
                throw InputError(path.string() + ": was written by another version of hrc or with other columns: its "
                                 "header is\n  " + csv.header + "\nwhere this run writes\n  " + header +
                                 "\nstart a new --out file (results of different versions must not be mixed)");
            const std::set<std::string> valid(keys.begin(), keys.end());
            for (auto& row : csv.rows) {
                const std::string key = trial_key(row);
                if (!valid.count(key)) throw InputError(path.string() + ": row for trial " + key + " is not in this run");
                if (!have.insert(key).second) throw InputError(path.string() + ": trial " + key + " appears twice");
                kept.push_back(std::move(row));
            }
            // Rewrite without a torn last row, then append.
            {
                std::ofstream rewrite(path, std::ios::binary | std::ios::trunc);
                rewrite << header << '\n';
                for (const auto& row : kept) rewrite << row << '\n';
                if (!rewrite) throw InputError(path.string() + ": cannot write");
            }
            file.open(path, std::ios::binary | std::ios::app);
        } else {
            file.open(path, std::ios::binary | std::ios::trunc);
            if (file) file << header << '\n';
        }
        if (!file) throw InputError(path.string() + ": cannot open for writing");
        write_meta(path, meta);
        out = &file;
        for (std::size_t i = begin; i < end; ++i)
            if (!have.count(keys[i - begin])) todo.push_back(all[i]);
    } else {
        std::cout << header << '\n';
        todo.assign(all.begin() + static_cast<std::ptrdiff_t>(begin), all.begin() + static_cast<std::ptrdiff_t>(end));
    }

    std::ofstream choices;
    if (!a.choices.empty()) {
        choices.open(a.choices, std::ios::binary | std::ios::trunc);
        if (!choices) throw InputError(a.choices + ": cannot open the choices file for writing");
        write_choices_header(choices);
    }

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    Progress progress(a.progress || isatty(STDERR_FILENO));
    std::vector<std::string> fresh;
    RunCallbacks callbacks;
    callbacks.stop = &interrupted;
    callbacks.on_row = [&](std::size_t, const TrialRow& row) {
        fresh.push_back(csv_row(row, a.timings));
        if (choices.is_open()) {  // before the trial's row: a row in --out always has its decisions
            const Layout& layout = layouts[static_cast<std::size_t>(row.spec.layout)].layout;
            for (const ChoiceRecord& c : choice_records(layout, row.spec, row.layout_name, row.result.decisions))
                write_choice_row(choices, c);
            choices.flush();
        }
        *out << fresh.back() << '\n';
        out->flush();  // a finished trial is never lost
    };
    callbacks.on_progress = [&](std::size_t done, std::size_t total) { progress.update(done, total); };
    const std::string allocator_name = a.model.allocator;
    const AllocatorOptions per_solve{.time_limit = settings.allocator_time_limit};
    run_trials(
        settings, layouts, todo, jobs, [&] { return make_named_allocator(allocator_name, per_solve, "--allocator"); },
        callbacks);
    progress.update(fresh.size(), todo.size(), true);
    if (!*out) throw InputError((a.out.empty() ? std::string("stdout") : a.out) + ": write error");
    if (choices.is_open() && !choices) throw InputError(a.choices + ": write error");
    if (interrupted.load()) {
        std::fprintf(stderr, "hrc experiment: interrupted; %zu trials of %zu are in %s (finish with --resume)\n",
                     kept.size() + fresh.size(), keys.size(), a.out.empty() ? "stdout" : a.out.c_str());
        return 130;
    }
    std::vector<std::string> rows = kept;
    rows.insert(rows.end(), fresh.begin(), fresh.end());
    if (!kept.empty()) {
        // A resumed run: put the rows in trial order, as an uninterrupted run has them.
        std::map<std::string, const std::string*> by_key;
        for (const auto& row : rows) by_key[trial_key(row)] = &row;
        const std::filesystem::path tmp = path.string() + ".tmp";
        {
            std::ofstream sorted(tmp, std::ios::binary | std::ios::trunc);
            sorted << header << '\n';
            for (const auto& key : keys) sorted << *by_key.at(key) << '\n';
            if (!sorted) throw InputError(tmp.string() + ": cannot write");
        }
        file.close();
        std::filesystem::rename(tmp, path);
    }
    std::cerr << summary_table(header, rows, layouts);
    return 0;
}

// ---------------------------------------------------------------------------
// hrc merge

void merge(const std::vector<std::string>& files, const std::string& out_path) {
    std::vector<std::filesystem::path> shards(files.begin(), files.end());
    if (out_path.empty()) {
        merge_shards(shards, std::cout);
        return;
    }
    std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(out_path + ": cannot open for writing");
    const RunMeta merged = merge_shards(shards, out);
    if (!out.flush()) throw InputError(out_path + ": write error");
    write_meta(out_path, merged);
}

}  // namespace

void register_simulation(CLI::App& app) {
    auto sim_args = std::make_shared<SimulateArgs>();
    CLI::App* sim = app.add_subcommand("simulate", "run one trial and print its result as JSON");
    sim->add_option("layout", sim_args->layout, "layout file (JSON)")->required();
    sim->add_option("--robot", sim_args->robot, "robot policy")
        ->required()
        ->check(CLI::IsMember({"fixed", "reactive", "oracle", "bayesian"}));
    sim->add_option("--seed", sim_args->seed, "seed of the trial's random stream")->capture_default_str();
    sim->add_option("--trace", sim_args->trace,
                    "write the trial's JSON Lines trace (docs/trace.md) to this file; - is stdout (the result "
                    "JSON then goes to stderr)");
    sim->add_option("--choices", sim_args->choices,
                    "write every decision of the human to this CSV (the format hrc fit reads; docs/model.md §7.8)");
    add_model_options(*sim, sim_args->model);
    sim->callback([sim_args] { simulate(*sim_args); });

    auto ex_args = std::make_shared<ExperimentArgs>();
    CLI::App* ex = app.add_subcommand("experiment", "run a batch of trials (docs/model.md §8) and write CSV");
    ex->add_option("--layouts", ex_args->layouts, "folder of layouts (default: the shipped paper stimuli)");
    ex->add_option("--design", ex_args->design, "paper or all")
        ->check(CLI::IsMember({"paper", "all"}))
        ->capture_default_str();
    ex->add_option("--participants", ex_args->participants, "simulated participants")
        ->check(CLI::Range(1, 10000000))
        ->capture_default_str();
    ex->add_option("--seed", ex_args->seed, "experiment seed")->capture_default_str();
    ex->add_option("--jobs", ex_args->jobs, "worker threads (default: the CPUs this process may use)")
        ->check(CLI::Range(1, 4096));
    ex->add_option("--shard", ex_args->shard, "run only shard K of N: K/N")->capture_default_str();
    ex->add_option("--out", ex_args->out, "CSV file (default: stdout); its settings go to FILE.meta.json");
    ex->add_flag("--resume", ex_args->resume, "run only the trials missing from --out");
    ex->add_option("--choices", ex_args->choices,
                   "write every decision of the simulated humans to this CSV, in trial order (the format hrc fit "
                   "reads; docs/model.md §7.8)");
    ex->add_flag("--timings", ex_args->timings, "add the allocator_ms column (not deterministic)");
    ex->add_flag("--progress", ex_args->progress, "show progress on stderr even when it is not a terminal");
    ex->add_option("--beta-choice-spread", ex_args->spread.beta_choice,
                   "participants differ: SD of ln(beta_choice) across participants, around --beta-choice "
                   "(docs/model.md §8.4; 0: all alike)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    ex->add_option("--bezier-b-spread", ex_args->spread.bezier_b,
                   "participants differ: SD of ln(b) across participants, around --bezier-b (0: all alike)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    ex->add_flag("--common-random-numbers", ex_args->common_random_numbers,
                 "a participant's random stream for a layout is the same with every robot (docs/model.md §8.5)");
    add_model_options(*ex, ex_args->model);
    ex->callback([ex_args] {
        const int rc = experiment(*ex_args);
        if (rc != 0) throw Exit{rc};
    });

    auto merge_files = std::make_shared<std::vector<std::string>>();
    auto merge_out = std::make_shared<std::string>();
    CLI::App* mg = app.add_subcommand("merge", "check that shard CSVs form one complete run and write it");
    mg->add_option("shards", *merge_files, "shard CSV files (each with its .meta.json)")->required();
    mg->add_option("--out", *merge_out, "merged CSV file (default: stdout)");
    mg->callback([merge_files, merge_out] { merge(*merge_files, *merge_out); });
}

}  // namespace hrc::cli
