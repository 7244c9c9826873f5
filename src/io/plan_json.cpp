// A plan as JSON (hrc/io/plan_json.hpp).

#include "hrc/io/plan_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace hrc {

std::string plan_json(const Layout& layout, const Plan& plan, std::string_view solver) {
    using ojson = nlohmann::ordered_json;
    const bool has_plan = plan.status != SolveStatus::infeasible;
    auto id_of = [&](TaskIndex t) { return layout.tasks[static_cast<std::size_t>(t)].id; };
    ojson out;
    out["makespan"] = has_plan ? ojson(plan.makespan) : ojson(nullptr);
    out["total"] = has_plan ? ojson(plan.total) : ojson(nullptr);
    for (Agent a : agents) {
        ojson seq = ojson::array();
        if (has_plan)
            for (TaskIndex t : plan.of(a)) seq.push_back(id_of(t));
        out[std::string(to_string(a))] = std::move(seq);
    }
    ojson completion = ojson::object();
    if (has_plan)
        for (const TaskCompletion& c : plan.completion) completion[id_of(c.task)] = c.time;
    out["completion"] = std::move(completion);
    out["solver"] = std::string(solver);
    out["status"] = std::string(to_string(plan.status));
    out["solve_ms"] = std::round(plan.solve_seconds * 1e6) / 1e3;  // [ms], to the microsecond
    return out.dump(-1, ' ', false, ojson::error_handler_t::replace);
}

}  // namespace hrc
