#pragma once
// The study's logic (docs/study.md): request JSON in and reply JSON out, with
// no HTTP in it (unit-testable); `hrc serve` (apps/hrc/serve/) puts it behind
// cpp-httplib.

#include "hrc/study/design.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/store.hpp"

#include "hrc/error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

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

struct Record;  // a participant, as the database has them (service.cpp)

class StudyService {
public:
    /// `condition`: every new participant's condition (nullopt: balanced).
    /// `pilot`: trials may run at another animation speed than real time (the
    /// page's ?speed; hrc serve --pilot). Upgrades an older database's schema.
    StudyService(Store& store, const Stimuli& stimuli, std::optional<Condition> condition, bool pilot = false,
                 CreationLimit creation = {});
    ~StudyService();

    nlohmann::json create_participant();
    nlohmann::json state(const std::string& id);
    /// POST /api/participants/ID/ACTION with a JSON object; throws RequestError.
    nlohmann::json act(const std::string& id, const std::string& action, const nlohmann::json& body);

    struct Slot;  // one participant's record, running trial and mutex

private:
    /// The participant's slot, made (from the database) on first use; nullptr: no such participant.
    Slot* slot(const std::string& id);
    nlohmann::json state_of(const Record& record) const;
    int main_trials() const;

    // The actions of act(), one each, dispatched by name: called with the
    // participant's slot locked and the phase checked. A handler changes the
    // record only after the change is committed.
    nlohmann::json consent(Slot& s, const nlohmann::json& body);
    nlohmann::json attention(Slot& s, const nlohmann::json& body);
    nlohmann::json start_trial(Slot& s, const nlohmann::json& body);
    nlohmann::json decide(Slot& s, const nlohmann::json& body);
    nlohmann::json preference(Slot& s, const nlohmann::json& body);
    nlohmann::json survey(Slot& s, const nlohmann::json& body);
    nlohmann::json final_answer(Slot& s, const nlohmann::json& body);

    Store& store_;
    const Stimuli& stimuli_;
    std::optional<Condition> condition_;
    bool pilot_ = false;
    std::mutex creation_mutex_;
    RateLimit creation_;
    std::mutex slots_mutex_;
    std::map<std::string, std::unique_ptr<Slot>> slots_;
};

}  // namespace hrc::study
