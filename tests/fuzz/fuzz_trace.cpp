// Fuzz harness: the trace reader of hrc replay (read_trace, docs/trace.md)
// and the trial picture drawn from what it accepts (trial_svg). An accepted
// trace is consistent: its task indices are the layout's, its times do not
// decrease, its beliefs have one entry per task.

#include "harness.hpp"

#include "hrc/error.hpp"
#include "hrc/io/svg.hpp"
#include "hrc/io/trace.hpp"

#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using hrc::fuzz::require;
    hrc::Trace trace;
    try {
        std::istringstream in{std::string(hrc::fuzz::as_text(data, size))};
        trace = hrc::read_trace(in, "fuzz");
    } catch (const hrc::Error&) {
        return 0;  // rejected with a message: fine
    }
    const auto n = static_cast<hrc::TaskIndex>(trace.layout.tasks.size());
    const auto task_ok = [n](hrc::TaskIndex t) { return t >= -1 && t < n; };
    double last = 0;
    for (const auto& s : trace.steps) {
        require(s.t >= last, "trace steps go back in time");
        last = s.t;
        require(task_ok(s.human_target) && task_ok(s.robot_target), "a step's target is not a task of the layout");
        require(s.belief.empty() || s.belief.size() == trace.layout.tasks.size(), "a belief has the wrong size");
    }
    for (const auto& e : trace.events) require(task_ok(e.task), "an event's task is not a task of the layout");
    for (const auto& r : trace.replans) {
        require(task_ok(r.human_first), "a re-plan's forced task is not a task of the layout");
        for (hrc::TaskIndex t : r.human) require(t >= 0 && t < n, "a re-plan's human sequence has a bad task");
        for (hrc::TaskIndex t : r.robot) require(t >= 0 && t < n, "a re-plan's robot sequence has a bad task");
    }
    require(trace.lines >= 2, "an accepted trace has fewer than two records");
    try {
        (void)hrc::trial_svg(trace);
    } catch (const hrc::Error&) {
    }
    return 0;
}
