#pragma once
// One finished trial as hrc reports it (docs/trace.md, "result"): who played
// it and what came out. `hrc simulate`'s JSON object, a trace's result
// record and Python's `hrc.simulate` dict are this struct's fields, named and
// ordered by for_each_field, so that a field is added in one place.

#include "hrc/humans.hpp"
#include "hrc/layout.hpp"
#include "hrc/simulation.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace hrc {

struct TrialRecord {
    std::string layout;  // the layout file's stem (docs/model.md §7.2), else the layout's name
    std::string robot;   // the robot kind's name, or the name of a robot of the caller's (a Python policy)
    HumanKind human = HumanKind::sees_robot;
    std::uint64_t seed = 0;
    TrialStatus status = TrialStatus::ok;
    double completion_time = 0;  // [s]
    int robot_single = 0, human_single = 0, both_single = 0;
    int robot_uncontested = 0, human_uncontested = 0;  // docs/model.md §7.1
    int contested = 0, single_tasks = 0, replans = 0;
    std::optional<double> error_rate, error_rate_belief;  // bayesian robot only
    double allocator_ms = 0;  // wall time in the allocator [ms]; not deterministic
};

/// The record of a trial run with `settings` on `layout`; `layout_id` empty:
/// the layout's name.
inline TrialRecord trial_record(const Layout& layout, const TrialSettings& settings, const TrialResult& r,
                                std::string_view layout_id = {}) {
    TrialRecord out;
    out.layout = layout_id.empty() ? layout.name : std::string(layout_id);
    out.robot = std::string(to_string(settings.robot));
    out.human = settings.human.kind;
    out.seed = settings.seed;
    out.status = r.status;
    out.completion_time = r.completion_time;
    out.robot_single = r.robot_single;
    out.human_single = r.human_single;
    out.both_single = r.both_single;
    out.robot_uncontested = robot_uncontested(r);
    out.human_uncontested = human_uncontested(r);
    out.contested = r.contested;
    out.single_tasks = r.single_tasks;
    out.replans = r.replans;
    out.error_rate = r.error_rate;
    out.error_rate_belief = r.error_rate_belief;
    out.allocator_ms = r.allocator_seconds * 1e3;
    return out;
}

/// Calls f(name, field) for each field in the record's order; `record` const
/// or not (a reader fills the fields through the same names).
template <class Record, class F>
    requires std::is_same_v<std::remove_const_t<Record>, TrialRecord>
void for_each_field(Record& record, F&& f) {
    f("layout", record.layout);
    f("robot", record.robot);
    f("human", record.human);
    f("seed", record.seed);
    f("status", record.status);
    f("completion_time", record.completion_time);
    f("robot_single", record.robot_single);
    f("human_single", record.human_single);
    f("both_single", record.both_single);
    f("robot_uncontested", record.robot_uncontested);
    f("human_uncontested", record.human_uncontested);
    f("contested", record.contested);
    f("single_tasks", record.single_tasks);
    f("replans", record.replans);
    f("error_rate", record.error_rate);
    f("error_rate_belief", record.error_rate_belief);
    f("allocator_ms", record.allocator_ms);
}

}  // namespace hrc
