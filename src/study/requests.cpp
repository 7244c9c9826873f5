// The service's requests (docs/study.md "The procedure"): a participant's
// state, and act(), which routes each action to its handler in the phase it is
// allowed in; the handlers are in enrolment.cpp, trials.cpp and questions.cpp.

#include "hrc/study/service.hpp"

#include "participant_slot.hpp"
#include "request_fields.hpp"

#include <algorithm>
#include <array>
#include <string_view>

namespace hrc::study {

using nlohmann::json;

json StudyService::state(const std::string& id) {
    Slot* s = slot(id);
    if (!s) refuse(404, "no participant " + id);
    std::lock_guard lock(s->mutex);
    note_request(*s);
    return state_of(s->record);
}

json StudyService::state_of(const Record& record) {
    const Record* r = &record;
    const std::string& id = r->id;
    const int main_trials = this->main_trials();
    const std::string phase = phase_of(*r, main_trials);
    json out{{"participant", id},
             {"phase", phase},
             {"colours", json::array({colour_names[0], colour_names[1], colour_names[2]})},
             {"trials", main_trials},
             {"blocks", main_trials / trials_per_block},
             {"practice_trials", practice_trials},
             {"pilot", options_.pilot},
             {"control", std::string(to_string(options_.control))},
             {"platform", std::string(to_string(options_.platform))}};
    if (phase == "consent") {
        out["enrolment"] = enrolment_status();
        out["minutes"] = consent_minutes_;
    }
    if (phase == "practice" || phase == "trial") out["seq"] = r->trials_done;
    if (phase == "trial" || phase == "preference" || phase == "survey") {
        out["trials_done"] = std::max(0, r->trials_done - practice_trials);
        out["bonus_cents"] = r->bonus_cents;  // earned so far: the page shows it
    }
    if (phase == "preference") out["block"] = r->preferences + 1;
    // The ways out: a code to show, or where the page sends the participant.
    std::string code;
    if (phase == "done") {
        code = r->completion_code;
        out["bonus_cents"] = r->bonus_cents;
    } else if (phase == "declined" || phase == "screened_out") {
        code = options_.exits.screen_out_code;
    } else if (phase == "timed_out") {
        code = options_.exits.time_out_code;
    }
    if (!code.empty()) {
        out["completion_code"] = code;
        out["redirect"] = exit_redirect(options_.platform, options_.exits, code, r->platform);
    }
    return out;
}

json StudyService::act(const std::string& id, const std::string& action, const json& body) {
    // Each action: the phases it is allowed in and its handler.
    struct Action {
        std::string_view name;
        std::array<std::string_view, 2> phases;
        json (StudyService::*handler)(Slot&, const json&);
    };
    static constexpr std::array<Action, 8> actions = {{
        {"consent", {"consent"}, &StudyService::consent},
        {"attention", {"attention"}, &StudyService::attention},
        {"trial", {"practice", "trial"}, &StudyService::start_trial},
        {"decide", {"practice", "trial"}, &StudyService::decide},
        {"samples", {"practice", "trial"}, &StudyService::samples},
        {"preference", {"preference"}, &StudyService::preference},
        {"survey", {"survey"}, &StudyService::survey},
        {"final", {"final"}, &StudyService::final_answer},
    }};
    if (!body.is_object()) refuse(400, "the request body must be a JSON object");
    Slot* s = slot(id);
    if (!s) refuse(404, "no participant " + id);
    std::lock_guard lock(s->mutex);  // one request of a participant at a time
    note_request(*s);
    const auto it = std::find_if(actions.begin(), actions.end(), [&](const Action& a) { return a.name == action; });
    if (it == actions.end()) refuse(404, "no action " + action.substr(0, 40));
    const std::string phase = phase_of(s->record, main_trials());
    if (std::find(it->phases.begin(), it->phases.end(), phase) == it->phases.end())
        refuse(409, action + ": not now (the participant is at \"" + phase + "\")");
    return (this->*it->handler)(*s, body);
}

}  // namespace hrc::study
