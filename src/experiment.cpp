// Batch experiments (docs/model.md §8): designs, seeds, shards, the parallel runner, CSV.

#include "hrc/experiment.hpp"
#include "hrc/csv.hpp"
#include "hrc/error.hpp"
#include "hrc/random.hpp"
#include "hrc/text.hpp"

#include <sched.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

namespace hrc {

std::string_view to_string(Design design) { return design == Design::paper ? "paper" : "all"; }

Design parse_design(std::string_view text) {
    if (text == "paper") return Design::paper;
    if (text == "all") return Design::all;
    throw ParameterError("design \"" + std::string(text) + "\" is not one of paper, all");
}

std::string_view to_string(AllocatorKind kind) { return kind == AllocatorKind::search ? "search" : "milp"; }

AllocatorKind parse_allocator_kind(std::string_view text) {
    if (text == "search") return AllocatorKind::search;
    if (text == "milp") return AllocatorKind::milp;
    throw ParameterError("allocator \"" + std::string(text) + "\" is not one of search, milp");
}

bool is_layout_metadata(const std::filesystem::path& file) {
    const auto name = file.filename();
    return name == "selection.json" || name == "generation.json";
}

std::vector<NamedLayout> load_layout_dir(const std::filesystem::path& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw InputError(dir.string() + ": not a directory of layouts");
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
        if (entry.path().extension() == ".json" && entry.is_regular_file() && !is_layout_metadata(entry.path()))
            files.push_back(entry.path());
    if (ec) throw InputError(dir.string() + ": cannot list: " + ec.message());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(dir.string() + ": no *.json layout files");
    std::vector<NamedLayout> out;
    for (const auto& f : files) out.push_back({f.stem().string(), load_layout(f)});
    return out;
}

std::uint64_t trial_seed(std::uint64_t seed, int participant, std::string_view layout,
                         std::optional<RobotKind> robot) {
    // FNV-1a of the layout name: a trial's stream does not change when other
    // layouts are added to the folder.
    const std::uint64_t name_hash = fnv1a(layout);
    constexpr std::uint64_t any_robot = 0x616e79726f626f74ull;  // "anyrobot": common random numbers
    // The top 53 bits: every seed in the CSV is an integer a double holds
    // exactly, so R, pandas and jq read it unchanged and it replays the trial.
    return derive_seed({seed, static_cast<std::uint64_t>(participant), name_hash,
                        robot ? static_cast<std::uint64_t>(*robot) : any_robot}) >>
           11;
}

ParticipantParams participant_params(const ExperimentSettings& settings, int participant) {
    // docs/model.md §8.4: the participant's own stream, tagged so that it never
    // coincides with a trial's; both normals are always drawn, so turning one
    // spread on does not change the other parameter's draws.
    constexpr std::uint64_t tag = 0x7061727469636970ull;  // "particip"
    SplitMix64 rng(derive_seed({settings.seed, static_cast<std::uint64_t>(participant), tag}));
    const double z_beta = standard_normal(rng);
    const double z_b = standard_normal(rng);
    return {settings.human.beta_choice * std::exp(settings.spread.beta_choice * z_beta),
            settings.human.motion.b * std::exp(settings.spread.bezier_b * z_b)};
}

HumanModel participant_human(const HumanModel& model, const ParticipantParams& params) {
    HumanModel h = model;
    h.beta_choice = params.beta_choice;
    h.motion.b = params.bezier_b;
    return h;
}

std::vector<TrialSpec> make_trials(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts) {
    if (settings.participants < 1)
        throw ParameterError("participants " + std::to_string(settings.participants) + " must be >= 1");
    if (settings.seed > max_seed)
        throw ParameterError("seed " + std::to_string(settings.seed) + " must be at most 2^53 - 1 = " +
                             std::to_string(max_seed));
    for (double spread : {settings.spread.beta_choice, settings.spread.bezier_b})
        if (!(std::isfinite(spread) && spread >= 0))
            throw ParameterError("participant spread " + std::to_string(spread) + " must be a finite SD >= 0");
    std::vector<TrialSpec> trials;
    for (int p = 0; p < settings.participants; ++p) {
        const ParticipantParams human = participant_params(settings, p);
        // Participants alternate between the two between-subjects conditions.
        const bool oracle = p % 2 == 0;
        const std::string_view condition = settings.design == Design::all ? "all" : oracle ? "oracle" : "bayesian";
        std::vector<RobotKind> robots;
        if (settings.design == Design::all)
            robots.assign(all_robot_kinds.begin(), all_robot_kinds.end());
        else
            robots = {RobotKind::fixed, RobotKind::reactive, oracle ? RobotKind::oracle : RobotKind::bayesian};
        for (std::size_t l = 0; l < layouts.size(); ++l)
            for (RobotKind r : robots)
                trials.push_back({p, condition, r, static_cast<int>(l),
                                  trial_seed(settings.seed, p, layouts[l].name,
                                             settings.common_random_numbers ? std::nullopt : std::optional(r)),
                                  human});
    }
    return trials;
}

Shard parse_shard(std::string_view text) {
    Shard s;
    const auto slash = text.find('/');
    auto parse_int = [&](std::string_view part, int& out) {
        const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), out);
        return ec == std::errc() && ptr == part.data() + part.size();
    };
    if (slash == std::string_view::npos || !parse_int(text.substr(0, slash), s.index) ||
        !parse_int(text.substr(slash + 1), s.count) || s.count < 1 || s.index < 1 || s.index > s.count)
        throw ParameterError("shard \"" + std::string(text) + "\" must be K/N with 1 <= K <= N");
    return s;
}

std::pair<std::size_t, std::size_t> shard_range(std::size_t total, Shard shard) {
    const auto k = static_cast<std::size_t>(shard.index), n = static_cast<std::size_t>(shard.count);
    return {total * (k - 1) / n, total * k / n};
}

std::vector<ChoiceRecord> choice_records(const Layout& layout, const TrialSpec& spec, std::string_view layout_name,
                                         const std::vector<HumanDecision>& decisions) {
    auto id = [&](TaskIndex t) { return t >= 0 ? layout.tasks[static_cast<std::size_t>(t)].id : std::string(); };
    std::vector<ChoiceRecord> out;
    out.reserve(decisions.size());
    for (std::size_t k = 0; k < decisions.size(); ++k) {
        const HumanDecision& d = decisions[k];
        ChoiceRecord c;
        c.participant = spec.participant;
        c.condition = spec.condition;
        c.robot = to_string(spec.robot);
        c.layout = layout_name;
        c.seed = spec.seed;
        c.decision = static_cast<int>(k);
        c.t = d.t;
        c.human = d.human;
        for (TaskIndex t : d.remaining) c.remaining.push_back(id(t));
        c.robot_target = id(d.robot_target);
        c.robot_target_visible = d.robot_target_visible;
        c.chosen = id(d.chosen);
        out.push_back(std::move(c));
    }
    return out;
}

std::string csv_header(bool timings) {
    std::string h =
        "participant,condition,robot,layout,seed,beta_choice,bezier_b,completion_time,single_tasks,robot_single,"
        "human_single,both_single,robot_uncontested,human_uncontested,contested,replans,error_rate,status";
    if (timings) h += ",allocator_ms";
    return h;
}

std::string csv_row(const TrialRow& row, bool timings) {
    const TrialResult& r = row.result;
    std::string s;
    s.reserve(128);
    s += std::to_string(row.spec.participant);
    s += ',';
    s += csv_quote(row.spec.condition);
    s += ',';
    s += to_string(row.spec.robot);
    s += ',';
    s += csv_quote(row.layout_name);  // a file name may hold a comma
    s += ',';
    s += std::to_string(row.spec.seed);
    s += ',';
    s += number(row.spec.human.beta_choice);
    s += ',';
    s += number(row.spec.human.bezier_b);
    s += ',';
    s += number(r.completion_time);
    for (int v : {r.single_tasks, r.robot_single, r.human_single, r.both_single, robot_uncontested(r), human_uncontested(r),
                  r.contested, r.replans}) {
        s += ',';
        s += std::to_string(v);
    }
    s += ',';
    if (r.error_rate) s += number(*r.error_rate);
    s += ',';
    s += to_string(r.status);
    if (timings) {
        s += ',';
        s += number(r.allocator_seconds * 1e3);
    }
    return s;
}

int available_cpus() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    return std::max(1u, std::thread::hardware_concurrency());
}

std::size_t run_trials(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts,
                       const std::vector<TrialSpec>& trials, int jobs, const AllocatorFactory& make_allocator,
                       const RunCallbacks& callbacks) {
    if (jobs < 1) throw ParameterError("jobs " + std::to_string(jobs) + " must be >= 1");
    for (const auto& l : layouts) validate_trial(l.layout, settings.human, settings.trial);
    for (const TrialSpec& spec : trials)  // the participants' draws are valid when their medians are; say so if not
        validate(participant_human(settings.human, spec.human).motion);
    const std::size_t total = trials.size();
    std::vector<std::optional<TrialRow>> rows(total);
    std::mutex mutex;
    std::condition_variable changed;
    std::size_t next = 0;      // next trial to start
    std::size_t finished = 0;  // trials finished
    std::size_t running = 0;
    std::exception_ptr error;

    auto worker = [&] {
        std::unique_ptr<Allocator> allocator;
        try {
            allocator = make_allocator();
        } catch (...) {
            std::lock_guard lock(mutex);
            if (!error) error = std::current_exception();
            return;
        }
        TrialOptions options = settings.trial;
        options.trace = nullptr;
        for (;;) {
            std::size_t i;
            {
                std::lock_guard lock(mutex);
                if (next >= total || error || (callbacks.stop && callbacks.stop->load())) return;
                i = next++;
                ++running;
            }
            try {
                const TrialSpec& spec = trials[i];
                const Layout& layout = layouts[static_cast<std::size_t>(spec.layout)].layout;
                auto robot = make_robot(spec.robot, layout, settings.inference);
                const HumanModel human = participant_human(settings.human, spec.human);
                TrialRow row{spec, layouts[static_cast<std::size_t>(spec.layout)].name,
                             run_trial(layout, *robot, human, spec.seed, *allocator, options)};
                std::lock_guard lock(mutex);
                rows[i] = std::move(row);
                ++finished;
                --running;
            } catch (...) {
                std::lock_guard lock(mutex);
                if (!error) error = std::current_exception();
                --running;
            }
            changed.notify_all();
        }
    };

    const int threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(jobs), std::max<std::size_t>(total, 1)));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);

    // Report rows in order as the prefix grows.
    std::size_t reported = 0;
    {
        std::unique_lock lock(mutex);
        for (;;) {
            while (reported < total && rows[reported]) {
                const TrialRow row = *rows[reported];
                lock.unlock();
                if (callbacks.on_row) callbacks.on_row(reported, row);
                lock.lock();
                rows[reported].reset();
                ++reported;
            }
            if (callbacks.on_progress) {
                const std::size_t done = finished;
                lock.unlock();
                callbacks.on_progress(done, total);
                lock.lock();
            }
            const bool stopping = error || (callbacks.stop && callbacks.stop->load());
            if (reported == total || (stopping && running == 0)) break;
            changed.wait_for(lock, std::chrono::milliseconds(200));
        }
    }
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
    // After a stop: the trials that finished out of order, so none is lost.
    std::size_t count = reported;
    for (std::size_t i = reported; i < total; ++i)
        if (rows[i]) {
            if (callbacks.on_row) callbacks.on_row(i, *rows[i]);
            ++count;
        }
    return count;
}

}  // namespace hrc
