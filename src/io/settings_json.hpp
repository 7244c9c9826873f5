#pragma once
// The settings structs as JSON objects, in one place: an experiment's
// .meta.json (settings_file.cpp) and a trace's header (trace.cpp) write them with
// these, so a new field is added here once. Private to src/ (nlohmann_json is
// not part of hrc's public interface).

#include "hrc/inference.hpp"
#include "hrc/simulation.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <optional>

namespace hrc::detail {

/// `trajectory_samples`: the count a trajectory human's entry names (default
/// its samples'; a trace read back has the count without the samples).
inline nlohmann::ordered_json human_model_json(const HumanModel& h,
                                               std::optional<std::size_t> trajectory_samples = {}) {
    nlohmann::ordered_json j;
    j["model"] = to_string(h.kind);
    j["beta_choice"] = h.beta_choice;
    if (std::isfinite(h.avoid_penalty))  // JSON has no infinity
        j["avoid_penalty"] = h.avoid_penalty;
    else
        j["avoid_penalty"] = "inf";
    j["alpha"] = h.alpha;
    j["script"] = h.script;  // layout task indices
    j["a"] = h.motion.a;
    j["b"] = h.motion.b;
    // docs/model.md §3.10-§3.11, written only for these humans so that the
    // files of runs with the others stay as they were (and resume).
    if (moves_by_samples(h.kind)) j["reach_radius"] = h.reach_radius;
    if (h.kind == HumanKind::steering) {
        j["step_beta"] = h.steering.beta;
        j["change_rate"] = h.steering.change_rate;
        j["step_headings"] = h.steering.headings;
    }
    if (h.kind == HumanKind::trajectory) j["trajectory_samples"] = trajectory_samples.value_or(h.trajectory.size());
    return j;
}

inline nlohmann::ordered_json inference_json(const InferenceParams& p) {
    nlohmann::ordered_json j;
    j["beta"] = p.beta;
    j["gamma"] = p.gamma;
    j["utility"] = p.utility;
    j["cost"] = p.cost;
    j["headings"] = p.headings;
    return j;
}

/// The settings a trial and an experiment share, in the order both files have
/// them: allocator, allocator_time_limit, dt, time_limit, replan_latency (when
/// not 0), human.
inline void add_trial_model_json(nlohmann::ordered_json& j, AllocatorKind allocator,
                                 const AllocatorOptions& allocator_options, const TrialOptions& trial,
                                 const HumanModel& human, std::optional<std::size_t> trajectory_samples = {}) {
    j["allocator"] = to_string(allocator);
    j["allocator_time_limit"] = allocator_options.time_limit;
    j["dt"] = trial.dt;
    j["time_limit"] = trial.time_limit;
    // docs/model.md §6.10; written only when set, so that files of runs without
    // it stay as they were (and resume): absent means 0.
    if (trial.replan_latency != 0) j["replan_latency"] = trial.replan_latency;
    j["human"] = human_model_json(human, trajectory_samples);
}

}  // namespace hrc::detail
