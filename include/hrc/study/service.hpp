#pragma once
// The study's logic (docs/study.md): request JSON in and reply JSON out, with
// no HTTP in it (unit-testable); `hrc serve` (apps/hrc/serve/) puts it behind
// cpp-httplib.

#include "hrc/study/design.hpp"
#include "hrc/study/platform.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/study_store.hpp"

#include "hrc/error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace hrc::study {

/// A request the study refuses: the HTTP status (4xx) it answers with, and
/// the message (what()) for the JSON error body.
class RequestError : public Error {
public:
    RequestError(int status_code, const std::string& message, double retry_after_seconds = 0)
        : Error(message), status(status_code), retry_after(retry_after_seconds) {}
    int status;  // 4xx
    double retry_after;  // [s] > 0: when to try again (a 429's Retry-After)
};

/// A token bucket (docs/study.md "Security and robustness"): at most `burst`
/// at once, refilled at `per_second`. Times are the caller's [s], increasing.
class RateLimit {
public:
    RateLimit(double per_second, double burst) : rate_(per_second), burst_(burst), tokens_(burst) {}
    /// Takes one token at `now`; false when there is none.
    bool take(double now) {
        refill(now);
        if (tokens_ < 1) return false;
        tokens_ -= 1;
        return true;
    }
    /// Seconds from `now` until a token is there (0: one is).
    double wait(double now) {
        refill(now);
        return tokens_ >= 1 ? 0.0 : (1 - tokens_) / rate_;
    }

private:
    void refill(double now) {
        if (last_ >= 0 && now > last_) tokens_ = std::min(burst_, tokens_ + (now - last_) * rate_);
        last_ = std::max(last_, now);
    }
    double rate_, burst_, tokens_;
    double last_ = -1;
};

/// How fast new participants may be made: a burst, then a rate (hrc serve's
/// --new-per-second, --new-burst).
struct CreationLimit {
    double per_second = 2;
    double burst = 30;
};

/// How participants move their avatar (hrc serve --control; docs/study.md):
/// by clicking the next task (the paper's study), or by steering it with the
/// arrow keys (the paper's future study: its samples are the human, docs/model.md §3.10).
enum class Control { choices, keys };

/// [s of wall time] how far a keys batch's last sample may lag the server's
/// clock for its attempt before the batch is refused (docs/study.md "The keys
/// study"): the page's clock is its own, and a page that stopped it would
/// give its participant time the robot does not get. The lag a real page
/// has: a 503's wait and resend of the same batch (the 0.3 s grace and the
/// 2 s Retry-After), a background tab's timers run at most once a second
/// (Chromium), and the batch period, a frame at 60 Hz and a slow round trip
/// (0.075 + 0.017 + 0.5): 3.9 s.
inline constexpr double keys_clock_lag = 4.0;
std::string_view to_string(Control control);
Control parse_control(std::string_view text);  // throws ParameterError

/// How the study runs (hrc serve's options; docs/study.md).
struct StudyOptions {
    Control control = Control::choices;
    std::optional<Condition> condition;  // every participant's (nullopt: balanced)
    /// Trials may run at another animation speed than real time (the page's
    /// ?speed; hrc serve --pilot).
    bool pilot = false;
    CreationLimit creation;
    Platform platform = Platform::none;
    std::string platform_key;  // the keyed hash's key (load_or_make_key); needed unless Platform::none
    Exits exits;
    bool attention_screen_out = false;  // a failed attention check ends the session (with the screen-out code)
    /// Enrolment closes when this many have finished (0: it stays open); the
    /// places are the design's first N cells, so those who finish are balanced.
    int participants = 0;
    /// [s] a consented participant with no request for this long is timed
    /// out, and their place goes back to the pool.
    double abandon_after = 1800;
    int consent_minutes = 0;        // the consent's "about N minutes" (0: estimated, estimate_session)
    std::function<double()> clock;  // [unix s]; empty: the system clock (tests pass their own)
};

class StudyService {
public:
    /// Throws ParameterError for options that cannot work, InputError for a
    /// database started with other stimuli or another control.
    StudyService(StudyStore& store, const Stimuli& stimuli, StudyOptions options);
    ~StudyService();

    /// POST /api/participants: `body` may hold "platform", the URL's
    /// parameters; a participant of the platform seen before gets their id
    /// again (same session) or a 409 (another session: they took part).
    nlohmann::json create_participant(const nlohmann::json& body = nlohmann::json::object());
    nlohmann::json state(const std::string& id);
    /// POST /api/participants/ID/ACTION with a JSON object; throws RequestError.
    nlohmann::json act(const std::string& id, const std::string& action, const nlohmann::json& body);

    /// The live monitor's figures (docs/study.md "The monitor"): read-only.
    nlohmann::json monitor();
    /// Opens or closes enrolment (the monitor's switch); kept in the database.
    void set_enrolment(bool open);
    /// The consent's "about N minutes", and what it rests on (for hrc serve's start-up line).
    int consent_minutes() const { return consent_minutes_; }
    const std::string& consent_basis() const { return consent_basis_; }

    struct Slot;  // one participant's record, running trial and mutex

private:
    double now() const { return options_.clock ? options_.clock() : system_now(); }
    static double system_now();
    /// The participant's slot, made (from the database) on first use; nullptr: no such participant.
    Slot* slot(const std::string& id);
    /// Ends, timed out, the session of a participant idle too long (with its slot locked).
    void time_out_if_idle(Slot& s);
    /// A request of the participant's (slot locked): times them out if their silence was too long, then notes it.
    void note_request(Slot& s);
    nlohmann::json state_of(const ParticipantRecord& record);
    int main_trials() const;
    /// open, closed (the switch, or the quota met) or full (every place held now).
    std::string enrolment_status();
    /// The places (sorted) of those who finished and of those holding one but
    /// `except`. A holder idle longer than --abandon-after is left out: timed
    /// out (`time_out`), or only counted free.
    std::vector<int> places_in_use(const std::string& except, bool time_out);
    /// Assigns the participant a place (number, slot, seed, condition, colours) and commits the consent.
    void enrol(Slot& s);

    // The actions of act(), one each, dispatched by name: called with the
    // participant's slot locked and the phase checked. A handler changes the
    // record only after the change is committed.
    nlohmann::json consent(Slot& s, const nlohmann::json& body);
    nlohmann::json attention(Slot& s, const nlohmann::json& body);
    nlohmann::json start_trial(Slot& s, const nlohmann::json& body);
    nlohmann::json decide(Slot& s, const nlohmann::json& body);
    nlohmann::json samples(Slot& s, const nlohmann::json& body);
    /// The running trial has ended: commits its row and bonus with `writes`
    /// (those that ended it) and adds them to `out`.
    void finish_trial(Slot& s, StudyWrites writes, nlohmann::json& out);
    nlohmann::json preference(Slot& s, const nlohmann::json& body);
    nlohmann::json survey(Slot& s, const nlohmann::json& body);
    nlohmann::json final_answer(Slot& s, const nlohmann::json& body);

    StudyStore& store_;
    const Stimuli& stimuli_;
    StudyOptions options_;
    double started_ = 0;  // [unix s] the service's start: the last request of those not seen since
    int consent_minutes_ = 0;
    std::string consent_basis_;
    std::mutex creation_mutex_;
    RateLimit creation_;
    std::mutex enrolment_mutex_;  // one place assigned at a time
    std::mutex slots_mutex_;
    std::map<std::string, std::unique_ptr<Slot>> slots_;
};

}  // namespace hrc::study
