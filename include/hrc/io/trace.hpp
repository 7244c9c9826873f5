#pragma once
// Trial traces (docs/trace.md): the JSON Lines record of one trial that
// `hrc simulate --trace` writes and `hrc replay` draws. Self-describing: the
// first record holds the layout and every setting, the last the result, so a
// trace alone is enough to replay and to re-run the trial.

#include "hrc/error.hpp"
#include "hrc/allocation.hpp"
#include "hrc/experiment.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/simulation.hpp"
#include "hrc/trial_observer.hpp"
#include "hrc/trial_record.hpp"

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// The trace format this hrc writes and the newest it reads. Raise it when a
/// record or field changes meaning or a required field is added.
inline constexpr int trace_format_version = 1;

/// The settings as one JSON object (text): robot, seed, allocator,
/// allocator_time_limit, dt, time_limit, human {...}, inference {...}. The
/// human and inference objects are the ones an experiment's .meta.json holds;
/// a trajectory human's samples are not in it, only their count
/// (`trajectory_samples`, default the settings' own).
std::string trial_settings_json(const TrialSettings& settings, std::optional<std::size_t> trajectory_samples = {});

/// The trace's first record, one line without its newline:
/// {"type":"header","format":"hrc-trace","version":N,"hrc":VERSION,"layout":{...},"settings":{...}}.
std::string trace_header_record(const Layout& layout, const TrialSettings& settings, std::string_view hrc_version);

/// A trial's record as `hrc simulate` prints it: one JSON object, one line,
/// its fields in for_each_field's order (hrc/trial_record.hpp).
std::string trial_record_json(const TrialRecord& record);

/// The trace's last record: {"type":"result","result":RECORD}, RECORD as
/// trial_record_json writes it.
std::string trace_result_record(const TrialRecord& record);

/// Writes a running trial's events, steps and plans as the trace's JSON Lines
/// records (docs/trace.md): pass it as TrialOptions::observer. The header and
/// result records around them are the caller's (trace_header_record,
/// trace_result_record). `layout` must outlive the writer.
class TraceWriter final : public TrialObserver {
public:
    TraceWriter(std::ostream& out, const Layout& layout) : out_(out), layout_(layout) {}
    void on_event(const TrialEvent& event) override;
    void on_step(const TrialStep& step) override;
    void on_replan(const ReplanRecord& record) override;

private:
    std::ostream& out_;
    const Layout& layout_;
};

// ---------------------------------------------------------------------------
// Reading a trace back.

/// The agents' state at a step boundary t_k = k dt (docs/model.md §2).
struct TraceStep {
    int line = 0;                                     // 1-based line in the trace file
    double t = 0;                                     // [s]
    Vec2 human = Vec2::Zero(), robot = Vec2::Zero();  // [units]
    TaskIndex human_target = -1, robot_target = -1;   // -1: none
    bool human_waiting = false, robot_waiting = false;
    /// The bayesian robot's belief over the layout's tasks (0 for done
    /// tasks); empty for robots without one.
    std::vector<double> belief;
};

/// A trace's event kinds are the engine's (hrc/trial_observer.hpp).
using TraceEventKind = TrialEventKind;

struct TraceEvent {
    int line = 0;
    double t = 0;  // [s], exact (not on the step grid)
    TraceEventKind kind = TraceEventKind::complete;
    TaskIndex task = -1;
    Actor by = Actor::none;                           // none only for events without a "by"
    Vec2 human = Vec2::Zero(), robot = Vec2::Zero();  // positions at t [units]
};

/// An allocator call: the initial plan or a re-plan.
struct TraceReplan {
    int line = 0;
    double t = 0;            // when the plan took effect [s]
    double computed_at = 0;  // the time of the state it was computed from (t less the re-plan latency) [s]
    bool counted = true;     // false for the initial plan only
    /// Why: initial, start, human_arrived, human_picked, tasks_completed, step, deadlock (docs/trace.md).
    ReplanReason reason = ReplanReason::none;
    TaskIndex human_first = -1;                    // the task forced as the human's first (-1: none)
    SolveStatus status = SolveStatus::infeasible;  // optimal, time_limit, infeasible, heuristic
    std::vector<TaskIndex> human, robot;  // the new plan's sequences (empty when infeasible)
    std::optional<double> makespan;       // [s]; absent when infeasible
};

struct Trace {
    int version = 0;          // the format version of the file
    std::string hrc_version;  // the hrc that wrote it
    Layout layout;
    /// The header's settings. A trajectory human's samples are not in a
    /// trace (settings.human.trajectory is empty), only their count.
    TrialSettings settings;
    std::size_t trajectory_samples = 0;
    std::vector<TraceStep> steps;
    std::vector<TraceEvent> events;
    std::vector<TraceReplan> replans;
    /// The result record. A format-1 trace written before error_rate_belief
    /// existed reads it as absent, as for a robot without a belief.
    TrialRecord result;
    int lines = 0;  // records in the file
};

/// Parses and checks a whole trace: the header first (a supported version),
/// the result last, every record of a known type with its fields, times
/// finite and non-decreasing, task ids of the layout, beliefs summing to 1.
/// Throws InputError "SOURCE:LINE: what is wrong" (a trace cut short names
/// its last line and says it has no result record).
Trace read_trace(std::istream& in, std::string_view source = "trace");
Trace load_trace(const std::filesystem::path& path);

}  // namespace hrc
