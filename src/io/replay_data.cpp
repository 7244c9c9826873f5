// hrc replay's page data (docs/trace.md, "hrc replay"), from the traces as read.

#include "hrc/io/replay_data.hpp"
#include "layout_doc.hpp"
#include "trace_doc.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace hrc {
namespace {

using ojson = nlohmann::ordered_json;

// Positions to 1e-6 units: far below a pixel, and a smaller page than full precision.
double round_to(double x, double unit) { return std::round(x / unit) * unit; }

/// What the page's script reads for one trace: columns of numbers rather than
/// records, in the trace's own order (docs/trace.md, "hrc replay").
ojson trace_document(const Trace& trace, const std::string& file) {
    ojson j;
    j["file"] = file;
    j["robot"] = to_string(trace.settings.robot);
    j["seed"] = trace.settings.seed;
    j["dt"] = trace.settings.trial.dt;
    j["hrc"] = trace.hrc_version;
    j["settings"] = detail::trial_settings_document(trace.settings, trace.trajectory_samples);
    j["result"] = detail::trial_record_document(trace.result);

    // Keyframes: every recorded position (steps and events), in record order.
    struct Key {
        int line;
        double t;
        Vec2 h, r;
    };
    std::vector<Key> keys;
    for (const TraceStep& s : trace.steps) keys.push_back({s.line, s.t, s.human, s.robot});
    for (const TraceEvent& e : trace.events) keys.push_back({e.line, e.t, e.human, e.robot});
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.line < b.line; });
    ojson kt = ojson::array(), kh = ojson::array(), kr = ojson::array();
    for (const Key& k : keys) {
        kt.push_back(k.t);
        kh.push_back(round_to(k.h.x(), 1e-6)), kh.push_back(round_to(k.h.y(), 1e-6));
        kr.push_back(round_to(k.r.x(), 1e-6)), kr.push_back(round_to(k.r.y(), 1e-6));
    }
    j["keys"] = {{"t", kt}, {"h", kh}, {"r", kr}};

    ojson st = ojson::array(), ht = ojson::array(), rt = ojson::array(), hw = ojson::array(), rw = ojson::array();
    ojson belief = ojson::array();
    bool has_belief = false;
    for (const TraceStep& s : trace.steps) {
        st.push_back(s.t);
        ht.push_back(s.human_target);
        rt.push_back(s.robot_target);
        hw.push_back(s.human_waiting ? 1 : 0);
        rw.push_back(s.robot_waiting ? 1 : 0);
        ojson b = ojson::array();
        for (double p : s.belief) b.push_back(p);  // exact: the MAP goal is an argmax
        has_belief = has_belief || !s.belief.empty();
        belief.push_back(std::move(b));
    }
    j["steps"] = {{"t", st}, {"ht", ht}, {"rt", rt}, {"hw", hw}, {"rw", rw}};
    j["steps"]["belief"] = has_belief ? belief : ojson(nullptr);

    // Events and re-plans, one list in record order.
    struct Rec {
        int line;
        ojson value;
    };
    std::vector<Rec> recs;
    for (const TraceEvent& e : trace.events)
        recs.push_back({e.line, ojson::array({e.t, to_string(e.kind), e.task, to_string(e.by)})});
    for (const TraceReplan& p : trace.replans)
        recs.push_back({p.line, ojson::array({p.t, "replan", p.human_first, to_string(p.status), p.human, p.robot,
                                              p.makespan ? ojson(*p.makespan) : ojson(nullptr), to_string(p.reason),
                                              p.counted ? 1 : 0})});
    std::sort(recs.begin(), recs.end(), [](const Rec& a, const Rec& b) { return a.line < b.line; });
    ojson records = ojson::array();
    for (Rec& r : recs) records.push_back(std::move(r.value));
    j["records"] = records;
    return j;
}

}  // namespace

std::string replay_page_data(const std::vector<Trace>& traces, const std::vector<std::string>& files,
                             std::string_view generator) {
    ojson data;
    data["generator"] = std::string(generator);
    data["format"] = trace_format_version;
    data["layout"] = detail::layout_page_document(traces.front().layout, true);
    data["traces"] = ojson::array();
    for (std::size_t i = 0; i < traces.size(); ++i) data["traces"].push_back(trace_document(traces[i], files[i]));
    return data.dump();
}

}  // namespace hrc
