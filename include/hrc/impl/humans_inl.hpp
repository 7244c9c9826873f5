#pragma once
// The built-in human models (docs/model.md §3).

#include "hrc/humans.hpp"
#include "hrc/problem_builder.hpp"
#include "hrc/text.hpp"

#include "hrc/impl/util.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hrc {

HRC_INLINE TaskIndex BoltzmannHuman::pick(HumanContext& context, SplitMix64& rng) {
    // docs/model.md §3.2, §3.9: exp(-beta (d + penalty)), relative to the nearest
    // task so that no weight underflows to all-zero.
    constexpr double inf = std::numeric_limits<double>::infinity();
    const Layout& layout = context.layout();
    const Vec2 h = context.position();
    TaskIndex avoid = -1;
    if (sees_robot_ && context.tasks_left() > 1) {
        const TaskIndex seen = context.robot_visible_target();
        if (seen >= 0 && !is_joint(layout.tasks[static_cast<std::size_t>(seen)])) avoid = seen;
    }
    auto cost = [&](std::size_t i) {
        const double d = (layout.tasks[i].pos - h).norm();
        return static_cast<TaskIndex>(i) == avoid ? d + penalty_ : d;
    };
    weights_.assign(layout.tasks.size(), 0.0);
    double nearest = inf;
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        if (!context.done(static_cast<TaskIndex>(i))) nearest = std::min(nearest, cost(i));
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        if (!context.done(static_cast<TaskIndex>(i)) && cost(i) < inf)  // an infinite penalty: never chosen
            weights_[i] = std::exp(-beta_ * (cost(i) - nearest));
    return categorical(rng, weights_);
}

HRC_INLINE TaskIndex EpsilonHuman::pick(HumanContext& context, SplitMix64& rng) {
    if (uniform01(rng) < alpha_) return context.team_optimal_first();
    const std::size_t n = context.layout().tasks.size();
    weights_.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) weights_[i] = context.done(static_cast<TaskIndex>(i)) ? 0.0 : 1.0;
    return categorical(rng, weights_);
}

HRC_INLINE std::unique_ptr<HumanPolicy> make_human(const HumanModel& model) {
    switch (model.kind) {
        case HumanKind::boltzmann: return std::make_unique<BoltzmannHuman>(model.beta_choice, false, model.avoid_penalty);
        case HumanKind::sees_robot: return std::make_unique<BoltzmannHuman>(model.beta_choice, true, model.avoid_penalty);
        case HumanKind::optimal: return std::make_unique<OptimalHuman>();
        case HumanKind::epsilon: return std::make_unique<EpsilonHuman>(model.alpha);
        case HumanKind::scripted: return std::make_unique<ScriptedHuman>(model.script);
        // docs/model.md §3.11: the steering human picks as the sees-robot one.
        case HumanKind::steering: return std::make_unique<BoltzmannHuman>(model.beta_choice, true, model.avoid_penalty);
        case HumanKind::trajectory:
            throw ParameterError("human model \"trajectory\" does not pick: its motion is given (docs/model.md §3.10)");
    }
    throw LogicError("make_human: unknown human kind");
}

namespace detail {
inline constexpr std::array<EnumName<HumanKind>, 7> human_kind_names = {{{HumanKind::boltzmann, "boltzmann"},
                                                                         {HumanKind::sees_robot, "sees-robot"},
                                                                         {HumanKind::optimal, "optimal"},
                                                                         {HumanKind::epsilon, "epsilon"},
                                                                         {HumanKind::scripted, "scripted"},
                                                                         {HumanKind::steering, "steering"},
                                                                         {HumanKind::trajectory, "trajectory"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(HumanKind kind) { return detail::enum_name(detail::human_kind_names, kind); }

HRC_INLINE HumanKind parse_human_kind(std::string_view text) {
    return detail::parse_enum(detail::human_kind_names, text, "human model");
}

HRC_INLINE void validate(const HumanModel& human) {
    if (!(std::isfinite(human.beta_choice) && human.beta_choice >= 0))
        throw ParameterError("beta_choice", "beta_choice " + number(human.beta_choice) + " must be finite and >= 0");
    if (!(human.avoid_penalty >= 0))  // +infinity allowed: never chosen
        throw ParameterError("avoidance penalty", "avoidance penalty " + number(human.avoid_penalty) +
                                                      " must be >= 0 distance units (inf: never chosen)");
    if (!(human.alpha >= 0 && human.alpha <= 1))
        throw ParameterError("alpha", "alpha " + number(human.alpha) + " must be in [0, 1]");
    validate(human.motion);
    const SteeringParams& s = human.steering;
    if (!(std::isfinite(s.beta) && s.beta >= 0))
        throw ParameterError("step beta", "step beta " + number(s.beta) + " must be finite and >= 0");
    if (!(std::isfinite(s.change_rate) && s.change_rate >= 0))
        throw ParameterError("change rate",
                             "change rate " + number(s.change_rate) + " must be a finite rate >= 0 per second");
    if (s.headings < 3 || s.headings > 65536)
        throw ParameterError("step headings", "step headings " + std::to_string(s.headings) + " must be in [3, 65536]");
}

namespace detail {
HRC_INLINE void validate_but_samples(const HumanModel& human, const Layout& layout) {
    validate(human);
    std::vector<char> seen(layout.tasks.size(), 0);
    for (TaskIndex t : human.script) {
        if (t < 0 || t >= static_cast<TaskIndex>(layout.tasks.size()))
            throw ParameterError("scripted human: task index " + std::to_string(t) + " is not in the layout");
        if (seen[static_cast<std::size_t>(t)]++)
            throw ParameterError("scripted human: task \"" + layout.tasks[static_cast<std::size_t>(t)].id +
                                 "\" appears twice in the order");
    }
    if (human.kind == HumanKind::scripted && human.script.empty())
        throw ParameterError("scripted human: the task order is empty");
    if (moves_by_samples(human.kind)) validate_reach_radius(layout, human.reach_radius);
}
}  // namespace detail

HRC_INLINE void validate(const HumanModel& human, const Layout& layout) {
    detail::validate_but_samples(human, layout);
    if (human.kind == HumanKind::trajectory) (void)given_motion(layout, human.trajectory, human.reach_radius);
}

HRC_INLINE std::vector<TaskIndex> parse_task_order(const Layout& layout, std::string_view ids,
                                                   std::string_view source) {
    const std::string parameter = "order";
    std::vector<TaskIndex> order;
    std::vector<bool> listed(layout.tasks.size(), false);
    std::size_t begin = 0;
    for (;;) {  // the pieces between commas, as std::getline splits them (a trailing comma ends the list)
        if (begin >= ids.size()) break;
        const std::size_t comma = std::min(ids.find(',', begin), ids.size());
        const std::string_view id = ids.substr(begin, comma - begin);
        begin = comma + 1;
        const TaskIndex t = find_task(layout, id);
        if (t < 0) {
            try {
                require_task(layout, id, parameter);  // its message lists the known ids
            } catch (const InputError& e) {
                throw ParameterError(parameter, e.what());
            }
        }
        if (listed[static_cast<std::size_t>(t)])
            throw ParameterError(parameter, parameter + ": task " + quoted_excerpt(id) + " is listed twice");
        listed[static_cast<std::size_t>(t)] = true;
        order.push_back(t);
    }
    std::string missing;
    std::size_t n_missing = 0;
    for (std::size_t t = 0; t < listed.size(); ++t)
        if (!listed[t]) {
            if (++n_missing > 8) continue;
            if (!missing.empty()) missing += ", ";
            missing += layout.tasks[t].id;
        }
    if (n_missing > 0)
        throw ParameterError(parameter, parameter + ": " + std::to_string(n_missing) + " task(s) of " +
                                            std::string(source) + " are not in it (" + missing +
                                            (n_missing > 8 ? ", ..." : "") +
                                            "): a scripted human does every task, in the order given");
    return order;
}

}  // namespace hrc
