#pragma once
// Private to src/study/: what the service's files share of a participant: their
// phase, the slot the server keeps of them, and their running trial.

#include "hrc/study/service.hpp"
#include "hrc/study/study_store.hpp"

#include "hrc/experiment.hpp"
#include "hrc/random.hpp"
#include "hrc/simulation.hpp"
#include "hrc/trial_setup.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace hrc::study {

using Record = ParticipantRecord;

/// The participant's phase, from their record: what they may do now.
inline const char* phase_of(const Record& r, int main_trials) {
    if (!r.consented) return r.declined ? "declined" : "consent";
    if (r.ended) return r.end_reason == "attention" ? "screened_out" : "timed_out";
    if (!r.attention) return "attention";
    if (r.trials_done < practice_trials) return "practice";
    const int main_done = r.trials_done - practice_trials;
    if (main_done > 0 && main_done % trials_per_block == 0 && r.preferences < main_done / trials_per_block)
        return "preference";
    if (main_done < main_trials) return "trial";
    if (!r.survey) return "survey";
    if (!r.final_attention) return "final";
    return "done";
}

/// Consented and neither finished nor ended: their place in the design is theirs.
inline bool holds_place(const Record& r) { return r.enrolled && r.consented && !r.final_attention && !r.ended; }

inline double rounded(double x) {
    return std::round(x * 1e4) / 1e4;
}  // display only: a tenth of a thousandth of a unit

// The motion between two decisions, as the engine reports it: both avatars'
// positions at every step boundary and event, and the completions.
struct SegmentRecorder final : TrialObserver {
    const Layout* layout = nullptr;
    nlohmann::json frames = nlohmann::json::array(), completed = nlohmann::json::array();
    void frame(double t, const Vec2& h, const Vec2& r) {
        frames.push_back({rounded(t), rounded(h.x()), rounded(h.y()), rounded(r.x()), rounded(r.y())});
    }
    void on_step(const TrialStep& s) override { frame(s.t, s.human, s.robot); }
    void on_event(const TrialEvent& e) override {
        frame(e.t, e.human, e.robot);
        if (e.kind == TrialEventKind::complete)
            completed.push_back(
                {e.t, layout->tasks[static_cast<std::size_t>(e.task)].id, std::string(to_string(e.by))});
    }
};

// A participant's running trial: hrc's engine with external decisions, or
// (--control keys) with the participant's samples as the human.
struct ActiveTrial {
    bool keys = false;
    double started_at = 0;  // [unix s] the server's clock at the start
    double speed = 1;       // the page's animation speed
    int batches = 0;        // sample batches taken
    int seq = 0;
    int attempt = 0;
    int step = 0;  // decisions made
    bool practice = false;
    int block = -1;
    RobotKind robot = RobotKind::reactive;
    std::string colour;
    const NamedLayout* layout = nullptr;
    int layout_index = -1;  // into Stimuli::main (-1: practice)
    std::uint64_t seed = 0;
    SplitMix64 sides{0};
    SegmentRecorder segment;  // what the browser animates between two decisions
    std::vector<std::string> chosen;
    /// The library's one trial setup (its robot, allocator and engine); it borrows the stimulus's
    /// layout (the service's for its lifetime) and `segment`, so the ActiveTrial stays put (on the heap).
    std::optional<TrialSetup> setup;
    Trial& trial() { return setup->trial(); }
    const HumanModel& human() const { return setup->settings().human; }
};

// A participant the server has met since it started: the database's record,
// read once and then kept in step with every commit (this server is the
// database's only writer), and the running trial. Requests of one participant
// take `mutex`, one at a time.
struct StudyService::Slot {
    std::mutex mutex;
    Record record;
    std::unique_ptr<ActiveTrial> active;
    /// [unix s] the participant's last request (before the first since the
    /// server started: the start), read without the mutex by enrol().
    std::atomic<double> last_request{0};
};

}  // namespace hrc::study
