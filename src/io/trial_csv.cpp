// The trial CSV's header and rows (docs/model.md §7.3).

#include "hrc/io/trial_csv.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/text.hpp"  // number(): the shortest round-trip form

namespace hrc {

std::string csv_header(bool timings) {
    std::string h =
        "participant,condition,robot,layout,seed,beta_choice,bezier_b,avoid_penalty,completion_time,single_tasks,robot_single,"
        "human_single,both_single,robot_uncontested,human_uncontested,contested,replans,error_rate,error_rate_belief,status";
    if (timings) h += ",allocator_ms";
    return h;
}

std::string csv_row(const TrialRow& row, bool timings) {
    const TrialResult& r = row.result;
    std::string s;
    s.reserve(128);
    s += std::to_string(row.spec.participant);
    s += ',';
    s += csv_quote(row.spec.condition);
    s += ',';
    s += row.robot.empty() ? std::string(to_string(row.spec.robot)) : csv_quote(row.robot);
    s += ',';
    s += csv_quote(row.layout_name);  // a file name may hold a comma
    s += ',';
    s += std::to_string(row.spec.seed);
    s += ',';
    s += number(row.spec.human.beta_choice);
    s += ',';
    s += number(row.spec.human.bezier_b);
    s += ',';
    s += number(row.spec.human.avoid_penalty);  // "inf": never chosen while another task remains
    s += ',';
    s += number(r.completion_time);
    for (int v : {r.single_tasks, r.robot_single, r.human_single, r.both_single, robot_uncontested(r), human_uncontested(r),
                  r.contested, r.replans}) {
        s += ',';
        s += std::to_string(v);
    }
    s += ',';
    if (r.error_rate) s += number(*r.error_rate);
    s += ',';
    if (r.error_rate_belief) s += number(*r.error_rate_belief);
    s += ',';
    s += to_string(r.status);
    if (timings) {
        s += ',';
        s += number(r.allocator_seconds * 1e3);
    }
    return s;
}

}  // namespace hrc
