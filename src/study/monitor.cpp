// The live monitor's figures (docs/study.md "The monitor"): read-only, from
// the participants' records and the store's counts.

#include "hrc/study/service.hpp"

#include "participant_slot.hpp"

#include <map>
#include <string>
#include <vector>

namespace hrc::study {

using nlohmann::json;

json StudyService::monitor() {
    const double t = now();
    const int main_trials = this->main_trials();
    std::map<std::string, std::map<std::string, int>> phases;        // phase -> condition -> participants
    std::map<std::string, std::map<std::string, int>> by_condition;  // condition -> enrolled, finished
    std::map<std::string, int> arrangements;  // "condition: fixed,reactive,predictive colours" -> finished
    int owed = 0, earning = 0, held = 0, finished = 0, timed_out = 0, screened_out = 0;
    for (const Record& r : store_.participants()) {
        const std::string condition(to_string(r.condition));
        const std::string phase = phase_of(r, main_trials);
        ++phases[phase][condition];
        ++by_condition[condition]["enrolled"];
        by_condition[condition]["finished"] += 0;  // listed even while none has
        if (phase == "done") {
            ++finished;
            ++by_condition[condition]["finished"];
            owed += r.bonus_cents;
            ++arrangements[condition + ": " + r.colours[0] + "," + r.colours[1] + "," + r.colours[2]];
        } else if (holds_place(r)) {
            ++held;
            earning += r.bonus_cents;
        }
        timed_out += phase == "timed_out";
        screened_out += phase == "screened_out";
    }
    const MonitorCounts counts = store_.monitor_counts();
    const std::vector<double>& sessions = counts.session_seconds;
    // Visitors who have not consented: still reading the consent, or declined.
    phases["consent"]["no place"] = static_cast<int>(counts.reading_consent);
    phases["declined"]["no place"] = static_cast<int>(counts.declined);
    json colours = json::object();
    for (const auto& [k, n] : arrangements) colours[k] = n;
    json median = nullptr;
    if (!sessions.empty()) median = sessions[sessions.size() / 2] / 60;
    return {
        {"time", t},
        {"enrolment",
         {{"status", enrolment_status()},
          {"quota", options_.participants},
          {"finished", finished},
          {"playing", held},
          {"timed_out", timed_out},
          {"screened_out", screened_out},
          {"abandon_after_minutes", options_.abandon_after / 60}}},
        {"phases", phases},
        {"conditions", by_condition},
        {"colours", colours},
        {"trials",
         {{"running", counts.running},
          {"interrupted", counts.interrupted},
          {"restarted", counts.restarted},
          {"finished", counts.main_finished}}},
        {"attention", {{"failed_check", counts.failed_check}, {"final_no", counts.final_no}}},
        {"bonus_cents", {{"owed", owed}, {"earned_by_those_playing", earning}}},
        {"session_minutes",
         {{"median", median},
          {"finished", sessions.size()},
          {"consent_says", consent_minutes_},
          {"consent_basis", consent_basis_}}},
        {"platform", std::string(to_string(options_.platform))},
    };
}

}  // namespace hrc::study
