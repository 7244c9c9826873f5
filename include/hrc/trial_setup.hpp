#pragma once
// One trial set up from its settings, for every front-end (the CLI, the Python
// module, the study service): the one table of the parameters a front-end sets
// by name (which human and robot kinds take each, how each front-end spells
// it), the one check that refuses a parameter the chosen model would ignore,
// and TrialSetup, which validates the settings once and owns the robot policy,
// the allocator and the Trial. A front-end only binds its own spelling of the
// options to TrialSettings and says which it set (docs/architecture.md).

#include "hrc/allocator_factory.hpp"
#include "hrc/config.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/humans.hpp"
#include "hrc/layout.hpp"
#include "hrc/replanner.hpp"
#include "hrc/simulation.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// Which front-end speaks: how a parameter is spelled in its messages.
enum class Spelling {
    library,  ///< the library's names (ParameterError::parameter): "beta_choice", "time limit"
    cli,      ///< hrc simulate / experiment / calibrate: "--beta-choice", "--trial-time-limit"
    python,   ///< the Python module's keywords: "beta_choice", "time_limit"
};

/// The human kinds a parameter applies to, as a set of bits (1 << HumanKind).
using HumanKinds = std::uint32_t;
constexpr HumanKinds human_bit(HumanKind kind) { return HumanKinds{1} << static_cast<unsigned>(kind); }

/// A parameter of a trial (or an experiment) that a front-end sets by name.
/// Its default is the settings struct's member initialiser; its range is
/// checked by the validate() of that struct, whose ParameterError names it by
/// `name`. Parameters without `get`/`set` (the kinds, the scripted order, a
/// trajectory, --straight) are bound by each front-end its own way.
struct TrialParameter {
    std::string_view name{};     ///< the library's (ParameterError::parameter of its range errors)
    std::string_view option{};   ///< the CLI's ("" where it has none)
    std::string_view keyword{};  ///< the Python module's ("" where it has none)
    /// The human kinds that take it; 0: every human.
    HumanKinds humans = 0;
    /// Only the bayesian robot takes it (the goal inference's parameters).
    bool bayesian = false;
    /// An experiment's parameter (hrc experiment, hrc.experiment), not a single trial's.
    bool experiment = false;
    /// The refusal when the human does not take it: "only the epsilon human has
    /// alpha"; with "{kind}" the human's kind is put in its place and nothing
    /// is added (else "(human is K[; add human N])").
    std::string_view only{};
    std::string_view suggest{};          ///< the human kind to suggest in that refusal ("" none)
    std::string_view help{};             ///< --help and the docstrings
    std::string_view experiment_help{};  ///< hrc experiment's and calibrate's text, where it differs ("" the same)
    double (*get)(const TrialSettings&) = nullptr;  ///< numeric parameters of a trial: read ...
    void (*set)(TrialSettings&, double) = nullptr;  ///< ... and write
    bool integer = false;                           ///< a whole number (set takes it as a double)
    std::string_view cli_type{};                    ///< the CLI's type name in --help ("" its own: FLOAT, INT)
};

/// Every parameter, in the order --help lists them.
std::span<const TrialParameter> trial_parameters();
/// The parameter named `name` in `spelling`; nullptr when there is none.
const TrialParameter* find_trial_parameter(std::string_view name, Spelling spelling = Spelling::library);
/// The parameter of this library name; throws LogicError when there is none (a typo in hrc's own code).
const TrialParameter& trial_parameter(std::string_view name);
/// Its name in `spelling` (the library's name where the front-end has none).
std::string_view spelled(const TrialParameter& parameter, Spelling spelling);
/// A library error's message in the front-end's terms: the parameter it starts
/// with (Error::parameter) spelled the front-end's way ("beta_choice -1 must be
/// ..." -> "--beta-choice -1 must be ..."); other messages as they are.
std::string spelled_message(const Error& error, Spelling spelling);
/// The keywords of the trial's numeric parameters a front-end sets by name.
std::vector<std::string_view> trial_keywords(Spelling spelling);

/// Whom the trial's robot is: the settings' built-in kind, or a policy of the
/// caller's (named in messages; it infers nothing hrc knows of).
struct RobotChoice {
    std::string_view caller;  ///< "" the built-in settings.robot; else the caller's policy's description
    bool infers = false;      ///< the caller's policy holds the bayesian robot's belief (hrc.env's belief)
};

/// Refuses (ParameterError, parameter() the parameter) every parameter in
/// `given` (library names, each set by the caller) that the settings' human or
/// robot would ignore, and a human that lacks what it needs (the scripted
/// human's order, the trajectory human's samples): the same refusal from every
/// front-end, in `spelling`'s terms.
void check_parameters_apply(const TrialSettings& settings, std::span<const std::string_view> given, Spelling spelling,
                            const RobotChoice& robot = {});
/// The same for an experiment: its human's and robot's parameters, its
/// spreads, and the parameters that only one layout can take (the order).
void check_parameters_apply(const ExperimentSettings& settings, std::span<const std::string_view> given,
                            Spelling spelling);

/// An experiment's trial settings, the table's parameters among them (the
/// human, the inference, the trial options, the allocator), so that a front-end
/// sets an experiment's parameters as a trial's ...
TrialSettings trial_settings_of(const ExperimentSettings& experiment);
/// ... and puts them back.
void set_trial_settings(ExperimentSettings& experiment, const TrialSettings& trial);

/// What a trial takes beyond its settings, all optional.
struct TrialParts {
    /// The caller's robot policy instead of settings.robot's (the Trial copies
    /// it, as it copies every policy: it need only live for the constructor).
    const ReplanPolicy* robot = nullptr;
    /// An allocator the caller keeps (it must outlive the setup) instead of one
    /// the setup makes from settings.allocator (make_allocator).
    Allocator* allocator = nullptr;
    /// The caller makes the human's every pick (Trial::decide): a study participant.
    bool external_decisions = false;
};

/// A trial set up from its settings: validated once (what validate(settings,
/// layout) checks, each part once), with the robot policy (make_robot, or the caller's), the allocator
/// (make_allocator, or the caller's) and the Trial it owns. The layout and
/// settings.trial.observer are borrowed and must outlive it. Not copyable (the
/// Trial borrows its parts); movable. Throws ParameterError on invalid settings.
class TrialSetup {
public:
    TrialSetup(const Layout& layout, TrialSettings settings, const TrialParts& parts = {});
    TrialSetup(const TrialSetup&) = delete;
    TrialSetup& operator=(const TrialSetup&) = delete;
    TrialSetup(TrialSetup&&) noexcept = default;
    TrialSetup& operator=(TrialSetup&&) noexcept = default;

    Trial& trial() { return *trial_; }
    const Trial& trial() const { return *trial_; }
    const TrialSettings& settings() const { return settings_; }
    /// The robot policy's name (the CSV's robot column): settings.robot's, or the caller's policy's.
    const std::string& robot_name() const { return robot_name_; }
    Allocator& allocator() { return *allocator_; }
    /// Runs the trial to its end (a trial without external decisions or open samples).
    const TrialResult& run();

private:
    TrialSettings settings_;
    std::string robot_name_;
    std::unique_ptr<Allocator> own_allocator_;
    Allocator* allocator_ = nullptr;
    std::unique_ptr<Trial> trial_;  // on the heap: it borrows the allocator and the observer, which a move keeps
};

// The constructor makes the allocator through make_allocator, whose MILP branch
// depends on HRC_HAS_GLPK: it is defined here, in the user's translation unit,
// never in the compiled core (which is built without GLPK).
inline TrialSetup::TrialSetup(const Layout& layout, TrialSettings settings, const TrialParts& parts)
    : settings_(std::move(settings)) {
    detail::validate_beyond_trial(settings_);  // the Trial checks its options and the human model
    std::unique_ptr<ReplanPolicy> built_in;
    if (!parts.robot) built_in = make_robot(settings_.robot, layout, settings_.inference);
    const ReplanPolicy& robot = parts.robot ? *parts.robot : *built_in;
    robot_name_ = robot.name();
    if (parts.allocator) {
        allocator_ = parts.allocator;
    } else {
        own_allocator_ = make_allocator(settings_.allocator, settings_.allocator_options);
        allocator_ = own_allocator_.get();
    }
    trial_ = std::make_unique<Trial>(layout, robot, settings_.human, settings_.seed, allocator_, settings_.trial,
                                     parts.external_decisions);
}

inline const TrialResult& TrialSetup::run() {
    while (trial_->advance()) {
    }
    return trial_->result();
}

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/trial_setup_inl.hpp"
#endif
