// The study's service (docs/study.md): its options checked, the study the
// database holds claimed, the consent's minutes, and the participants' slots.
// Its requests are in requests.cpp, enrolment.cpp, trials.cpp, questions.cpp
// and monitor.cpp; every statement on the database is the StudyStore's.

#include "hrc/study/service.hpp"

#include "participant_slot.hpp"

#include "hrc/text.hpp"

#include <chrono>
#include <cmath>
#include <utility>

namespace hrc::study {

std::string_view to_string(Control control) { return control == Control::keys ? "keys" : "choices"; }

Control parse_control(std::string_view text) {
    if (text == "choices") return Control::choices;
    if (text == "keys") return Control::keys;
    throw ParameterError("control \"" + std::string(text) + "\" is not one of choices, keys");
}

double StudyService::system_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

namespace {

/// The options as the service runs them; ParameterError for those that cannot work.
StudyOptions checked(StudyOptions o) {
    if (!(o.creation.per_second > 0) || !(o.creation.burst >= 1))
        throw ParameterError("new participants: a rate > 0 per second and a burst >= 1");
    if (o.participants < 0) throw ParameterError("participants: at least 0 (0: no quota)");
    if (o.control == Control::keys) {
        // The paper's future design: fixed, reactive and bayesian; the oracle
        // needs to know the goal, which a person steering does not announce.
        if (o.condition == Condition::oracle)
            throw ParameterError(
                "condition oracle: the keys study has the fixed, reactive and bayesian robots "
                "(the oracle cannot know a steering person's goal)");
        o.condition = Condition::bayesian;
    }
    if (o.participants % 2 != 0 && !o.condition)
        throw ParameterError("participants " + std::to_string(o.participants) +
                             ": the two conditions get half each, so an even number (or --condition)");
    if (!(o.abandon_after > 0)) throw ParameterError("abandon after: a time > 0");
    validate(o.platform, o.exits);
    if (o.platform != Platform::none && o.platform_key.empty())
        throw ParameterError("platform " + std::string(to_string(o.platform)) + ": no key for its ids' hash");
    return o;
}

/// The stimuli and the control are part of the data: a database started with
/// one set refuses another (the schedules and the trial seeds depend on it),
/// and holds one study (one from before the keys study is a choices study).
/// Kept in the database at its first start; InputError for another.
void claim_study(StudyStore& store, const Stimuli& stimuli, Control control_kind) {
    std::string names;
    for (const auto& l : stimuli.main) names += (names.empty() ? "" : ",") + l.name;
    const std::optional<std::string> have = store.setting("stimuli");
    if (!have)
        store.set_setting("stimuli", names);
    else if (*have != names)
        throw InputError(store.path().string() + ": was started with the stimuli " + *have + "; --stimuli has " +
                         names + " (use the same folder, or a new --db)");
    const std::string control(to_string(control_kind));
    std::optional<std::string> had = store.setting("control");
    if (!had && have) had = "choices";
    if (had && *had != control)
        throw InputError(store.path().string() + ": holds a study with --control " + *had + ", not " + control +
                         " (use a new --db)");
    if (!had) store.set_setting("control", control);
}

/// The consent's "about N minutes", and what it rests on.
struct ConsentEstimate {
    int minutes = 0;
    std::string basis;
};

/// As given, else from the design at the pace of the decisions recorded so
/// far (a pilot's, `response` [ms] sorted), else at an assumed pace.
ConsentEstimate estimate_consent(const Stimuli& stimuli, Control control, int given,
                                 const std::vector<double>& response) {
    if (given > 0) return {given, "as given (--minutes)"};
    constexpr std::size_t measured_from = 200;  // about one participant's decisions
    // [s] a choice: none with the keys (no pause to choose); else assumed, twice the 1.5 s of a quick, practised click.
    double choice = control == Control::keys ? 0.0 : 3.0;
    std::string basis;
    if (control == Control::keys) {
        basis = "estimated from the design's motion (with the keys there is no pause to choose) and a " +
                number(keys_ready_seconds) + " s ready cue a trial";
    } else if (response.size() >= measured_from) {
        choice = response[response.size() / 2] / 1000;
        basis = "estimated from the design at " + number(std::round(choice * 10) / 10) +
                " s a choice, the median of the " + std::to_string(response.size()) + " decisions recorded";
    } else {
        basis = "estimated from the design at an assumed " + number(choice) +
                " s a choice (a pilot's decisions replace it once " + std::to_string(measured_from) + " are recorded)";
    }
    // Rounded up to 5 minutes: "about 30 minutes" rather than a false precision.
    const double ready = control == Control::keys ? keys_ready_seconds : 0.0;
    return {5 * static_cast<int>(std::ceil(estimate_session(stimuli, choice, ready).total() / 300)), basis};
}

}  // namespace

StudyService::StudyService(StudyStore& store, const Stimuli& stimuli, StudyOptions options)
    : store_(store),
      stimuli_(stimuli),
      options_(checked(std::move(options))),
      creation_(options_.creation.per_second, options_.creation.burst) {
    started_ = now();
    claim_study(store, stimuli, options_.control);
    ConsentEstimate consent =
        estimate_consent(stimuli, options_.control, options_.consent_minutes, store.response_times());
    consent_minutes_ = consent.minutes;
    consent_basis_ = std::move(consent.basis);
}

StudyService::~StudyService() = default;

StudyService::Slot* StudyService::slot(const std::string& id) {
    std::lock_guard lock(slots_mutex_);
    if (const auto it = slots_.find(id); it != slots_.end()) return it->second.get();
    // An unknown id gets no slot: made-up ids cannot grow the server's memory.
    auto record = store_.participant(id);
    if (!record) return nullptr;
    auto made = std::make_unique<Slot>();
    made->record = std::move(*record);
    made->last_request = started_;
    return slots_.emplace(id, std::move(made)).first->second.get();
}

int StudyService::main_trials() const { return static_cast<int>(stimuli_.main.size()) * roles; }

}  // namespace hrc::study
