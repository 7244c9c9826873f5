// The trace's JSON Lines records of a running trial (docs/trace.md): the engine
// reports through TrialObserver; this is the only place that formats them.

#include "hrc/io/trace.hpp"

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace hrc {
namespace {

std::string id(const Layout& layout, TaskIndex t) {
    return t >= 0 ? layout.tasks[static_cast<std::size_t>(t)].id : "";
}

nlohmann::ordered_json point(const Vec2& p) { return {p.x(), p.y()}; }

}  // namespace

void TraceWriter::on_event(const TrialEvent& e) {
    nlohmann::ordered_json line{{"type", "event"}, {"t", e.t}, {"event", to_string(e.kind)}, {"task", id(layout_, e.task)}};
    if (e.by != Actor::none) line["by"] = to_string(e.by);
    line["human"] = point(e.human);
    line["robot"] = point(e.robot);
    out_ << line.dump() << '\n';
}

void TraceWriter::on_step(const TrialStep& s) {
    nlohmann::ordered_json line{{"type", "step"},
                                {"t", s.t},
                                {"human", point(s.human)},
                                {"robot", point(s.robot)},
                                {"human_target", id(layout_, s.human_target)},
                                {"robot_target", id(layout_, s.robot_target)},
                                {"human_waiting", s.human_waiting},
                                {"robot_waiting", s.robot_waiting}};
    if (!s.belief.empty()) {
        nlohmann::ordered_json b;
        for (std::size_t i = 0; i < s.belief.size(); ++i)
            if (!s.done[i]) b[layout_.tasks[i].id] = s.belief[i];
        line["belief"] = b;
    }
    out_ << line.dump() << '\n';
}

void TraceWriter::on_replan(const ReplanRecord& r) {
    nlohmann::ordered_json line{{"type", "replan"},
                                {"t", r.t},
                                {"counted", r.counted},
                                {"reason", to_string(r.reason)},
                                {"human_first", id(layout_, r.human_first)},
                                {"status", to_string(r.status)}};
    // docs/model.md §6.10: only a plan that took effect later than its state
    // says when it was computed (no key without a re-plan latency).
    if (r.computed_at != r.t) line["computed_at"] = r.computed_at;
    if (r.status != SolveStatus::infeasible) {
        std::vector<std::string> h, rb;
        for (TaskIndex t : r.human) h.push_back(id(layout_, t));
        for (TaskIndex t : r.robot) rb.push_back(id(layout_, t));
        line["human"] = h;
        line["robot"] = rb;
        line["makespan"] = r.makespan;
    }
    out_ << line.dump() << '\n';
}

}  // namespace hrc
