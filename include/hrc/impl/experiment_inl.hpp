#pragma once
// Batch experiments (docs/model.md §8): designs, seeds, shards, the parallel runner, CSV.

#include "hrc/error.hpp"
#include "hrc/impl/util.hpp"
#include "hrc/random.hpp"
#include "hrc/parallel.hpp"
#include "hrc/text.hpp"

#include <sched.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

namespace hrc {

namespace detail {
inline constexpr std::array<EnumName<Design>, 2> design_names = {{{Design::paper, "paper"}, {Design::all, "all"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(Design design) { return detail::enum_name(detail::design_names, design); }

HRC_INLINE Design parse_design(std::string_view text) {
    return detail::parse_enum(detail::design_names, text, "design");
}

HRC_INLINE std::uint64_t trial_seed(std::uint64_t seed, int participant, std::string_view layout,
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

HRC_INLINE ParticipantParams participant_params(const ExperimentSettings& settings, int participant) {
    // docs/model.md §8.4: the participant's own stream, tagged so that it never
    // coincides with a trial's; both normals and the uniform are always drawn,
    // in that order, so turning one spread on does not change the other
    // parameters' draws (the uniform came last, after the two normals, so
    // the populations from before it are drawn as they were).
    constexpr std::uint64_t tag = 0x7061727469636970ull;  // "particip"
    SplitMix64 rng(derive_seed({settings.seed, static_cast<std::uint64_t>(participant), tag}));
    const double z_beta = standard_normal(rng);
    const double z_b = standard_normal(rng);
    const double u = uniform01(rng);
    const bool avoids = u < settings.spread.avoiders;
    return {settings.human.beta_choice * std::exp(settings.spread.beta_choice * z_beta),
            settings.human.motion.b * std::exp(settings.spread.bezier_b * z_b),
            avoids ? settings.human.avoid_penalty : 0.0};
}

HRC_INLINE HumanModel participant_human(const HumanModel& model, const ParticipantParams& params) {
    HumanModel h = model;
    h.beta_choice = params.beta_choice;
    h.motion.b = params.bezier_b;
    h.avoid_penalty = params.avoid_penalty;
    return h;
}

HRC_INLINE void validate(const ExperimentSettings& settings) {
    if (settings.participants < 1)
        throw ParameterError("participants " + std::to_string(settings.participants) + " must be >= 1");
    if (settings.seed > max_seed)
        throw ParameterError("seed " + std::to_string(settings.seed) + " must be at most 2^53 - 1 = " +
                             std::to_string(max_seed));
    for (double spread : {settings.spread.beta_choice, settings.spread.bezier_b})
        if (!(std::isfinite(spread) && spread >= 0))
            throw ParameterError("participant spread " + number(spread) + " must be a finite SD >= 0");
    if (!(settings.spread.avoiders >= 0 && settings.spread.avoiders <= 1))
        throw ParameterError("avoiders", "avoiders " + number(settings.spread.avoiders) + " must be a fraction in [0, 1]");
    if (settings.spread.avoiders != 1 && settings.human.kind != HumanKind::sees_robot &&
        settings.human.kind != HumanKind::steering)
        throw ParameterError("avoiders",
                             "avoiders " + number(settings.spread.avoiders) +
                                 ": only the sees-robot and steering humans avoid the robot's target (the human is " +
                                 std::string(to_string(settings.human.kind)) + ")");
    if (settings.human.kind == HumanKind::trajectory)
        throw ParameterError("human",
                             "human trajectory: an experiment draws its humans; a recorded trajectory "
                             "is one trial's (hrc simulate --human trajectory)");
    validate(settings.human);
    validate(settings.inference);
    validate(settings.trial);
    validate(settings.allocator_options);
}

HRC_INLINE std::vector<TrialSpec> make_trials(const ExperimentSettings& settings,
                                              const std::vector<NamedLayout>& layouts) {
    validate(settings);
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

HRC_INLINE Shard parse_shard(std::string_view text) {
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

HRC_INLINE std::pair<std::size_t, std::size_t> shard_range(std::size_t total, Shard shard) {
    const auto k = static_cast<std::size_t>(shard.index), n = static_cast<std::size_t>(shard.count);
    return {total * (k - 1) / n, total * k / n};
}

HRC_INLINE std::vector<ChoiceRecord> choice_records(const Layout& layout, const TrialSpec& spec,
                                                    std::string_view layout_name,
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

HRC_INLINE int available_cpus() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    return std::max(1u, std::thread::hardware_concurrency());
}

HRC_INLINE std::size_t run_trials(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts,
                       const std::vector<TrialSpec>& trials, int jobs, const AllocatorFactory& make_allocator,
                       const RunCallbacks& callbacks, const PolicyFactory& make_policy) {
    if (jobs < 1) throw ParameterError("jobs " + std::to_string(jobs) + " must be >= 1");
    for (const auto& l : layouts) validate_trial(l.layout, settings.human, settings.trial);
    for (const TrialSpec& spec : trials)  // the participants' draws are valid when their medians are; say so if not
        validate(participant_human(settings.human, spec.human).motion);
    const std::size_t total = trials.size();
    std::vector<std::optional<TrialRow>> rows(total);
    std::mutex mutex;          // guards rows and finished
    std::size_t finished = 0;  // trials finished
    std::size_t reported = 0;  // rows given to on_row: the finished prefix

    struct Worker {
        std::unique_ptr<Allocator> allocator;
        TrialOptions options;
    };
    ParallelOptions parallel;
    parallel.stop = callbacks.stop;
    // On the calling thread: the rows in order as the prefix grows, and progress.
    parallel.monitor = [&] {
        std::unique_lock lock(mutex);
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
        }
    };
    parallel_for(
        total, jobs,
        [&] {
            Worker w{make_allocator(), settings.trial};
            w.options.observer = nullptr;
            return w;
        },
        [&](Worker& w, std::size_t i) {
            const TrialSpec& spec = trials[i];
            const Layout& layout = layouts[static_cast<std::size_t>(spec.layout)].layout;
            std::unique_ptr<ReplanPolicy> robot = make_policy ? make_policy(spec, layout) : nullptr;
            if (!robot) robot = make_robot(spec.robot, layout, settings.inference);
            const HumanModel human = participant_human(settings.human, spec.human);
            TrialRow row{spec, layouts[static_cast<std::size_t>(spec.layout)].name,
                         run_trial(layout, *robot, human, spec.seed, *w.allocator, w.options),
                         std::string(robot->name())};
            std::lock_guard lock(mutex);
            rows[i] = std::move(row);
            ++finished;
        },
        parallel);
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
