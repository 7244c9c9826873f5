#pragma once
// The study's logic (docs/study.md): request JSON in and reply JSON out, with
// no HTTP in it (unit-testable); `hrc serve` (apps/hrc/serve/) puts it behind
// cpp-httplib.

#include "hrc/study/design.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/store.hpp"

#include "hrc/error.hpp"

#include <nlohmann/json.hpp>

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
    RequestError(int status_code, const std::string& message) : Error(message), status(status_code) {}
    int status;  // 4xx
};

struct Record;  // a participant, as the database has them (service.cpp)

class StudyService {
public:
    /// `condition`: every new participant's condition (nullopt: balanced).
    /// `pilot`: trials may run at another animation speed than real time (the
    /// page's ?speed; hrc serve --pilot). Upgrades an older database's schema.
    StudyService(Store& store, const Stimuli& stimuli, std::optional<Condition> condition, bool pilot = false);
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
    std::mutex slots_mutex_;
    std::map<std::string, std::unique_ptr<Slot>> slots_;
};

}  // namespace hrc::study
