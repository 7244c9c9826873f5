#pragma once
// Definitions for hrc/trial_setup.hpp: the parameter table and the one check of
// which human and robot take which parameter.

#include "hrc/trial_setup.hpp"

#include <algorithm>
#include <string>

namespace hrc {
namespace detail {

inline constexpr HumanKinds choosers =
    human_bit(HumanKind::boltzmann) | human_bit(HumanKind::sees_robot) | human_bit(HumanKind::steering);
inline constexpr HumanKinds path_movers = ~(human_bit(HumanKind::steering) | human_bit(HumanKind::trajectory));
inline constexpr std::string_view choosers_only = "only the sees-robot, boltzmann and steering humans have beta_choice";
inline constexpr std::string_view no_bezier = "the {kind} human does not move on Bezier paths (docs/model.md §3.10)";
inline constexpr std::string_view infers_only = "only the bayesian robot infers goals";

inline const TrialParameter trial_parameter_table[] = {
    {.name = "human",
     .option = "--human",
     .keyword = "human",
     .help = "human model (docs/model.md §3): sees-robot avoids the one-agent task the robot is visibly moving to; "
             "boltzmann is the same chooser blind to the robot; steering chooses as sees-robot and steers toward "
             "its choice by noisy steps (§3.11); trajectory replays --trajectory FILE, open loop: the recorded "
             "person does not react to this robot (§3.10)",
     .experiment_help = "human model (docs/model.md §3): sees-robot avoids the one-agent task the robot is visibly "
                        "moving to; boltzmann is the same chooser blind to the robot; steering chooses as "
                        "sees-robot and steers toward its choice by noisy steps (§3.11)"},
    {.name = "robot", .option = "--robot", .keyword = "robot", .help = "robot policy"},
    {.name = "seed",
     .option = "--seed",
     .keyword = "seed",
     .help = "seed of the trial's random stream, 0 .. 2^53-1 (the CSV's seed column)",
     .experiment_help = "experiment seed, 0 .. 2^53-1"},
    {.name = "trajectory",
     .option = "--trajectory",
     .keyword = "trajectory",
     .humans = human_bit(HumanKind::trajectory),
     .only = "only the trajectory human replays one",
     .suggest = "trajectory",
     .help = "trajectory human: CSV with columns t,x,y (as hrc trajectory writes), from t = 0 at the layout's "
             "human start, the path linear between rows"},
    {.name = "reach radius",
     .option = "--reach-radius",
     .keyword = "reach_radius",
     .humans = human_bit(HumanKind::steering) | human_bit(HumanKind::trajectory),
     .only = "only the steering and trajectory humans reach tasks by a disc",
     .help = "steering and trajectory humans: a task is reached on entering this disc around it [units] (the "
             "study page's task marker)",
     .get = [](const TrialSettings& s) { return s.human.reach_radius; },
     .set = [](TrialSettings& s, double v) { s.human.reach_radius = v; }},
    {.name = "step beta",
     .option = "--step-beta",
     .keyword = "step_beta",
     .humans = human_bit(HumanKind::steering),
     .only = "only the steering human steps",
     .suggest = "steering",
     .help = "steering human: rationality of its steps (0: a random walk)",
     .get = [](const TrialSettings& s) { return s.human.steering.beta; },
     .set = [](TrialSettings& s, double v) { s.human.steering.beta = v; }},
    {.name = "change rate",
     .option = "--change-rate",
     .keyword = "change_rate",
     .humans = human_bit(HumanKind::steering),
     .only = "only the steering human steps",
     .suggest = "steering",
     .help = "steering human: rate of picking anew while moving [1/s]",
     .get = [](const TrialSettings& s) { return s.human.steering.change_rate; },
     .set = [](TrialSettings& s, double v) { s.human.steering.change_rate = v; }},
    {.name = "avoidance penalty",
     .option = "--avoid-penalty",
     .keyword = "avoid_penalty",
     .humans = human_bit(HumanKind::sees_robot) | human_bit(HumanKind::steering),
     .only = "only the sees-robot and steering humans avoid the robot's target",
     .suggest = "sees-robot",
     .help = "sees-robot human: distance added to the robot's visible one-agent target [units]; inf: never chosen "
             "while another task remains",
     .get = [](const TrialSettings& s) { return s.human.avoid_penalty; },
     .set = [](TrialSettings& s, double v) { s.human.avoid_penalty = v; }},
    {.name = "order",
     .option = "--order",
     .keyword = "order",
     .humans = human_bit(HumanKind::scripted),
     .only = "only the scripted human follows an order",
     .suggest = "scripted",
     .help = "scripted human: every task id once, in order: ID,ID,..."},
    {.name = "alpha",
     .option = "--alpha",
     .keyword = "alpha",
     .humans = human_bit(HumanKind::epsilon),
     .only = "only the epsilon human has alpha",
     .suggest = "epsilon",
     .help = "epsilon human: probability of the optimal choice",
     .get = [](const TrialSettings& s) { return s.human.alpha; },
     .set = [](TrialSettings& s, double v) { s.human.alpha = v; }},
    {.name = "beta_choice",
     .option = "--beta-choice",
     .keyword = "beta_choice",
     .humans = choosers,
     .only = choosers_only,
     .help = "Boltzmann human: beta_choice [1/units]",
     .experiment_help = "Boltzmann human: the participants' median beta_choice [1/units] (docs/model.md §8.4)",
     .get = [](const TrialSettings& s) { return s.human.beta_choice; },
     .set = [](TrialSettings& s, double v) { s.human.beta_choice = v; }},
    {.name = "bezier a",
     .option = "--bezier-a",
     .keyword = "bezier_a",
     .humans = path_movers,
     .only = no_bezier,
     .help = "human motion: control point along the track",
     .get = [](const TrialSettings& s) { return s.human.motion.a; },
     .set = [](TrialSettings& s, double v) { s.human.motion.a = v; }},
    {.name = "bezier b",
     .option = "--bezier-b",
     .keyword = "bezier_b",
     .humans = path_movers,
     .only = no_bezier,
     .help = "human motion: sideways deviation (0 = straight)",
     .get = [](const TrialSettings& s) { return s.human.motion.b; },
     .set = [](TrialSettings& s, double v) { s.human.motion.b = v; }},
    {.name = "straight",
     .option = "--straight",
     .humans = path_movers,
     .only = no_bezier,
     .help = "straight-line human motion (same as --bezier-b 0)"},
    {.name = "dt",
     .option = "--dt",
     .keyword = "dt",
     .help = "observation time step [s]",
     .get = [](const TrialSettings& s) { return s.trial.dt; },
     .set = [](TrialSettings& s, double v) { s.trial.dt = v; }},
    {.name = "time limit",
     .option = "--trial-time-limit",
     .keyword = "time_limit",
     .help = "simulated seconds before a trial fails",
     .get = [](const TrialSettings& s) { return s.trial.time_limit; },
     .set = [](TrialSettings& s, double v) { s.trial.time_limit = v; },
     .cli_type = "SECONDS"},
    {.name = "replan latency",
     .option = "--replan-latency",
     .keyword = "replan_latency",
     .help = "simulated seconds from the state a re-plan is computed from to its taking effect, 0 or at least "
             "1e-9 (the engine's instant); the robot follows its old plan meanwhile (docs/model.md §6.10)",
     .get = [](const TrialSettings& s) { return s.trial.replan_latency; },
     .set = [](TrialSettings& s, double v) { s.trial.replan_latency = v; },
     .cli_type = "SECONDS"},
    {.name = "allocator", .option = "--allocator", .keyword = "allocator", .help = "task allocator"},
    {.name = "allocator time limit",
     .option = "--allocator-time-limit",
     .keyword = "allocator_time_limit",
     .help = "per allocator solve [s], in (0, 86400]; when it runs out, the best plan found",
     .get = [](const TrialSettings& s) { return s.allocator_options.time_limit; },
     .set = [](TrialSettings& s, double v) { s.allocator_options.time_limit = v; },
     .cli_type = "SECONDS"},
    {.name = "beta",
     .option = "--beta",
     .keyword = "beta",
     .bayesian = true,
     .only = infers_only,
     .help = "inference: rationality beta",
     .get = [](const TrialSettings& s) { return s.inference.beta; },
     .set = [](TrialSettings& s, double v) { s.inference.beta = v; }},
    {.name = "gamma",
     .option = "--gamma",
     .keyword = "gamma",
     .bayesian = true,
     .only = infers_only,
     .help = "inference: discount gamma",
     .get = [](const TrialSettings& s) { return s.inference.gamma; },
     .set = [](TrialSettings& s, double v) { s.inference.gamma = v; }},
    {.name = "utility",
     .option = "--utility",
     .keyword = "utility",
     .bayesian = true,
     .only = infers_only,
     .help = "inference: goal reward U",
     .get = [](const TrialSettings& s) { return s.inference.utility; },
     .set = [](TrialSettings& s, double v) { s.inference.utility = v; }},
    {.name = "cost",
     .option = "--cost",
     .keyword = "cost",
     .bayesian = true,
     .only = infers_only,
     .help = "inference: running cost c",
     .get = [](const TrialSettings& s) { return s.inference.cost; },
     .set = [](TrialSettings& s, double v) { s.inference.cost = v; }},
    {.name = "headings",
     .option = "--headings",
     .keyword = "headings",
     .bayesian = true,
     .only = infers_only,
     .help = "inference: headings K",
     .get = [](const TrialSettings& s) { return static_cast<double>(s.inference.headings); },
     .set = [](TrialSettings& s, double v) { s.inference.headings = static_cast<int>(v); },
     .integer = true},
    // An experiment's.
    {.name = "beta_choice spread",
     .option = "--beta-choice-spread",
     .keyword = "beta_choice_spread",
     .humans = choosers,
     .experiment = true,
     .only = choosers_only,
     .help = "participants differ: SD of ln(beta_choice) across participants, around --beta-choice (docs/model.md "
             "§8.4; 0: all alike)"},
    {.name = "bezier_b spread",
     .option = "--bezier-b-spread",
     .keyword = "bezier_b_spread",
     .humans = path_movers,
     .experiment = true,
     .only = no_bezier,
     .help = "participants differ: SD of ln(b) across participants, around --bezier-b (0: all alike)"},
    {.name = "avoiders",
     .option = "--avoiders",
     .keyword = "avoiders",
     .experiment = true,
     .help = "sees-robot human: the fraction of participants who avoid the robot's visible target (with "
             "--avoid-penalty); the others race it, choosing as the blind human (docs/model.md §8.4)"},
};

inline bool takes(const TrialParameter& p, HumanKind kind) { return p.humans == 0 || (p.humans & human_bit(kind)); }

// "--human epsilon" / human="epsilon": what to add to a call for this kind.
inline std::string assignment(std::string_view parameter, std::string_view value, Spelling spelling) {
    const std::string name(spelled(trial_parameter(parameter), spelling));
    if (spelling == Spelling::python) return name + "=\"" + std::string(value) + "\"";
    return name + " " + std::string(value);
}

inline std::string placed_kind(std::string_view text, HumanKind kind) {
    constexpr std::string_view mark = "{kind}";
    const std::size_t at = text.find(mark);
    if (at == std::string_view::npos) return std::string(text);
    return std::string(text.substr(0, at)) + std::string(to_string(kind)) + std::string(text.substr(at + mark.size()));
}

inline void check_human_takes(const HumanModel& human, std::span<const std::string_view> given, Spelling spelling) {
    const std::string human_name(spelled(trial_parameter("human"), spelling));
    for (std::string_view name : given) {
        const TrialParameter& p = trial_parameter(name);
        if (takes(p, human.kind)) continue;
        std::string message = std::string(spelled(p, spelling)) + ": " + placed_kind(p.only, human.kind);
        if (p.only.find("{kind}") == std::string_view::npos) {
            message += " (" + human_name + " is " + std::string(to_string(human.kind));
            if (!p.suggest.empty()) message += "; add " + assignment("human", p.suggest, spelling);
            message += ")";
        }
        throw ParameterError(std::string(p.name), message);
    }
}

inline bool given_name(std::span<const std::string_view> given, std::string_view name) {
    return std::find(given.begin(), given.end(), name) != given.end();
}

}  // namespace detail

HRC_INLINE std::span<const TrialParameter> trial_parameters() { return detail::trial_parameter_table; }

HRC_INLINE const TrialParameter* find_trial_parameter(std::string_view name, Spelling spelling) {
    for (const TrialParameter& p : detail::trial_parameter_table)
        if (!name.empty() && spelled(p, spelling) == name) return &p;
    return nullptr;
}

HRC_INLINE const TrialParameter& trial_parameter(std::string_view name) {
    if (const TrialParameter* p = find_trial_parameter(name)) return *p;
    throw LogicError("trial parameter \"" + std::string(name) + "\" is not in the table");
}

HRC_INLINE std::string_view spelled(const TrialParameter& parameter, Spelling spelling) {
    switch (spelling) {
        case Spelling::cli: return parameter.option.empty() ? parameter.name : parameter.option;
        case Spelling::python: return parameter.keyword.empty() ? parameter.name : parameter.keyword;
        case Spelling::library: break;
    }
    return parameter.name;
}

HRC_INLINE std::string spelled_message(const Error& error, Spelling spelling) {
    std::string message = error.what();
    const TrialParameter* p = find_trial_parameter(error.parameter());
    if (p && message.starts_with(p->name)) return std::string(spelled(*p, spelling)) + message.substr(p->name.size());
    return message;
}

HRC_INLINE std::vector<std::string_view> trial_keywords(Spelling spelling) {
    std::vector<std::string_view> out;
    for (const TrialParameter& p : detail::trial_parameter_table)
        if (p.set) out.push_back(spelled(p, spelling));
    return out;
}

HRC_INLINE void check_parameters_apply(const TrialSettings& settings, std::span<const std::string_view> given,
                                       Spelling spelling, const RobotChoice& robot) {
    detail::check_human_takes(settings.human, given, spelling);
    const bool infers = robot.caller.empty() ? settings.robot == RobotKind::bayesian : robot.infers;
    for (std::string_view name : given) {
        const TrialParameter& p = trial_parameter(name);
        if (!p.bayesian || infers) continue;
        const std::string robot_name(spelled(trial_parameter("robot"), spelling));
        const std::string who =
            robot.caller.empty() ? std::string(to_string(settings.robot)) : std::string(robot.caller);
        throw ParameterError(std::string(p.name), std::string(spelled(p, spelling)) + ": " + std::string(p.only) +
                                                      " (" + robot_name + " is " + who + ")");
    }
    // What a human needs that nothing else gives it.
    const auto needs = [&](HumanKind kind, std::string_view parameter, std::string_view what) {
        if (settings.human.kind != kind || detail::given_name(given, parameter)) return;
        throw ParameterError(std::string(parameter),
                             detail::assignment("human", to_string(kind), spelling) + " needs " +
                                 std::string(spelled(trial_parameter(parameter), spelling)) + ": " + std::string(what));
    };
    needs(HumanKind::scripted, "order", "every task id once, in order");
    needs(HumanKind::trajectory, "trajectory", "the samples t,x,y from t = 0 at the layout's human start");
}

HRC_INLINE TrialSettings trial_settings_of(const ExperimentSettings& experiment) {
    TrialSettings t;
    t.seed = experiment.seed;
    t.allocator = experiment.allocator;
    t.allocator_options = experiment.allocator_options;
    t.human = experiment.human;
    t.inference = experiment.inference;
    t.trial = experiment.trial;
    return t;
}

HRC_INLINE void set_trial_settings(ExperimentSettings& experiment, const TrialSettings& trial) {
    experiment.seed = trial.seed;
    experiment.allocator = trial.allocator;
    experiment.allocator_options = trial.allocator_options;
    experiment.human = trial.human;
    experiment.inference = trial.inference;
    experiment.trial = trial.trial;
}

HRC_INLINE void check_parameters_apply(const ExperimentSettings& settings, std::span<const std::string_view> given,
                                       Spelling spelling) {
    if (detail::given_name(given, "order"))
        throw ParameterError("order", std::string(spelled(trial_parameter("order"), spelling)) +
                                          ": an experiment runs many layouts; a scripted human is for a single "
                                          "trial (simulate)");
    if (detail::given_name(given, "trajectory"))
        throw ParameterError("trajectory", std::string(spelled(trial_parameter("trajectory"), spelling)) +
                                               ": an experiment runs many layouts; a trajectory is for a single "
                                               "trial (simulate)");
    detail::check_human_takes(settings.human, given, spelling);
    TrialSettings trial = trial_settings_of(settings);
    trial.robot = RobotKind::bayesian;  // an experiment's design runs the bayesian robot: it takes the inference
    std::vector<std::string_view> trial_given;
    for (std::string_view name : given)
        if (!trial_parameter(name).experiment) trial_given.push_back(name);
    check_parameters_apply(trial, trial_given, spelling);
}

}  // namespace hrc
