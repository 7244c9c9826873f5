// Trial traces (docs/trace.md): the header and result records, and reading a
// trace back with errors that name the line.

#include "hrc/io/trace.hpp"
#include "hrc/error.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/text.hpp"
#include "layout_doc.hpp"
#include "settings_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <istream>
#include <sstream>

namespace hrc {
namespace {

using ojson = nlohmann::ordered_json;

// Reads one record's fields; every failure names the trace and the line.
class TraceRecord {
public:
    TraceRecord(const ojson& j, std::string_view source, int line, const Layout* layout)
        : j_(j), source_(source), line_(line), layout_(layout) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(std::string(source_) + ":" + std::to_string(line_) + ": " + what);
    }
    const ojson& at(const char* key) const {
        const auto it = j_.find(key);
        if (it == j_.end()) fail(type() + " record has no \"" + key + "\"");
        return *it;
    }
    bool has(const char* key) const { return j_.contains(key); }
    std::string type() const {
        const auto it = j_.find("type");
        return it != j_.end() && it->is_string() ? "a \"" + it->get<std::string>() + "\"" : "the";
    }
    double number(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_number() || !std::isfinite(v.get<double>()))
            fail(std::string("\"") + key + "\" is not a finite number");
        return v.get<double>();
    }
    std::string string(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_string()) fail(std::string("\"") + key + "\" is not a string");
        return v.get<std::string>();
    }
    bool boolean(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_boolean()) fail(std::string("\"") + key + "\" is not true or false");
        return v.get<bool>();
    }
    Vec2 point(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
            !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()))
            fail(std::string("\"") + key + "\" is not a point [x, y]");
        return {v[0].get<double>(), v[1].get<double>()};
    }
    /// A task id of the layout; "" is -1 when `allow_none`.
    TaskIndex task(const std::string& id, const char* key, bool allow_none) const {
        if (id.empty()) {
            if (!allow_none) fail(std::string("\"") + key + "\" is empty");
            return -1;
        }
        const TaskIndex t = find_task(*layout_, id);
        if (t < 0) fail(std::string("\"") + key + "\": task \"" + id + "\" is not in the layout");
        return t;
    }
    TaskIndex task(const char* key, bool allow_none) const { return task(string(key), key, allow_none); }
    std::vector<TaskIndex> tasks(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_array()) fail(std::string("\"") + key + "\" is not an array of task ids");
        std::vector<TaskIndex> out;
        for (const ojson& id : v) {
            if (!id.is_string()) fail(std::string("\"") + key + "\" is not an array of task ids");
            out.push_back(task(id.get<std::string>(), key, false));
        }
        return out;
    }

    /// The value of the enum `parse` reads from the string at `key` (through
    /// its name table); a name it does not know fails with `parse`'s message.
    template <class E>
    E named(const char* key, E (*parse)(std::string_view)) const {
        const std::string text = string(key);
        try {
            return parse(text);
        } catch (const ParameterError& e) {
            fail(std::string("\"") + key + "\": " + e.what());
        }
    }

private:
    const ojson& j_;
    std::string_view source_;
    int line_;
    const Layout* layout_;
};

TraceEventKind parse_event_kind(const TraceRecord& r, const std::string& text) {
    try {
        return parse_trial_event_kind(text);
    } catch (const ParameterError&) {
        r.fail("unknown event \"" + text + "\"");
    }
}

void read_header(const ojson& j, std::string_view source, Trace& trace) {
    const TraceRecord r(j, source, 1, nullptr);
    const auto type = j.find("type");
    if (type == j.end() || !type->is_string() || type->get<std::string>() != "header")
        r.fail("the first record is " + r.type() +
               " record, not the trace header: not an hrc trace, or one written before trace format 1 "
               "(run hrc simulate --trace again)");
    if (r.string("format") != "hrc-trace") r.fail("\"format\" is not \"hrc-trace\"");
    const ojson& version = r.at("version");
    if (!version.is_number_integer() || version.get<long long>() < 1) r.fail("\"version\" is not a positive integer");
    if (version.get<long long>() > trace_format_version)
        r.fail("trace format version " + std::to_string(version.get<long long>()) + " is newer than this hrc reads (" +
               std::to_string(trace_format_version) + "); use a newer hrc");
    trace.version = static_cast<int>(version.get<long long>());
    trace.hrc_version = r.string("hrc");
    const ojson& layout = r.at("layout");
    if (!layout.is_object()) r.fail("\"layout\" is not an object");
    trace.layout = detail::layout_from_document(layout, std::string(source) + ":1: the header's layout");
    const ojson& settings = r.at("settings");
    if (!settings.is_object()) r.fail("\"settings\" is not an object");
    const TraceRecord s(settings, source, 1, nullptr);
    try {
        trace.robot = parse_robot_kind(s.string("robot"));
    } catch (const ParameterError& e) {
        r.fail(std::string("settings: ") + e.what());
    }
    const ojson& seed = s.at("seed");
    if (!seed.is_number_unsigned()) r.fail("settings: \"seed\" is not an unsigned integer");
    trace.seed = seed.get<std::uint64_t>();
    trace.dt = s.number("dt");
    if (!(trace.dt > 0)) r.fail("settings: \"dt\" must be > 0");
    trace.settings = settings.dump();
}

}  // namespace

namespace {
ojson trial_settings_document(const TrialSettings& s) {
    ojson j;
    j["robot"] = to_string(s.robot);
    j["seed"] = s.seed;
    detail::add_trial_model_json(j, s.allocator, s.allocator_options, s.trial, s.human);
    j["inference"] = detail::inference_json(s.inference);
    return j;
}
}  // namespace

std::string trial_settings_json(const TrialSettings& s) { return trial_settings_document(s).dump(); }

std::string trace_header_record(const Layout& layout, const TrialSettings& settings, std::string_view hrc_version) {
    ojson j;
    j["type"] = "header";
    j["format"] = "hrc-trace";
    j["version"] = trace_format_version;
    j["hrc"] = hrc_version;
    j["layout"] = detail::layout_document(layout);
    j["settings"] = trial_settings_document(settings);
    return j.dump();
}

std::string trial_result_json(const Layout& layout, const TrialSettings& settings, const TrialResult& r,
                              std::string_view layout_id) {
    ojson out;
    out["layout"] = layout_id.empty() ? layout.name : std::string(layout_id);
    out["robot"] = to_string(settings.robot);
    out["human"] = to_string(settings.human.kind);
    out["seed"] = settings.seed;
    out["status"] = to_string(r.status);
    out["completion_time"] = r.completion_time;
    out["robot_single"] = r.robot_single;
    out["human_single"] = r.human_single;
    out["both_single"] = r.both_single;
    out["robot_uncontested"] = robot_uncontested(r);
    out["human_uncontested"] = human_uncontested(r);
    out["contested"] = r.contested;
    out["single_tasks"] = r.single_tasks;
    out["replans"] = r.replans;
    out["error_rate"] = r.error_rate ? ojson(*r.error_rate) : ojson(nullptr);
    out["error_rate_belief"] = r.error_rate_belief ? ojson(*r.error_rate_belief) : ojson(nullptr);
    out["allocator_ms"] = r.allocator_seconds * 1e3;
    return out.dump(-1, ' ', false, ojson::error_handler_t::replace);  // a file stem need not be UTF-8
}

std::string trace_result_record(std::string_view result_json) {
    return std::string(R"({"type":"result","result":)") + std::string(result_json) + "}";
}

Trace read_trace(std::istream& in, std::string_view source) {
    Trace trace;
    std::string text;
    int line = 0;
    double last_t = 0;
    bool have_result = false;
    while (std::getline(in, text)) {
        ++line;
        if (have_result)
            throw InputError(std::string(source) + ":" + std::to_string(line) +
                             ": a record after the result record (the result must be the last line)");
        if (text.empty() || text.find_first_not_of(" \t\r") == std::string::npos)
            throw InputError(std::string(source) + ":" + std::to_string(line) + ": empty line");
        ojson j;
        try {
            j = ojson::parse(text);
        } catch (const nlohmann::json::out_of_range& e) {
            // A number too large for a double ("1e999", found by the trace fuzz
            // harness): an InputError in our words, not the library's exception.
            const std::string what = e.what();
            const auto open = what.find("parsing '"), close = what.rfind('\'');
            const std::string number =
                open != std::string::npos && close > open + 9 ? what.substr(open + 9, close - open - 9) : "";
            throw InputError(std::string(source) + ":" + std::to_string(line) + ": not valid JSON: the number " +
                             quoted_excerpt(number) + " is out of range");
        } catch (const nlohmann::json::parse_error& e) {
            throw InputError(std::string(source) + ":" + std::to_string(line) + ": not valid JSON (" +
                             (in.eof() ? "the last line is cut short: a truncated trace? " : "") + e.what() + ")");
        }
        if (!j.is_object()) throw InputError(std::string(source) + ":" + std::to_string(line) + ": not a JSON object");
        if (line == 1) {
            read_header(j, source, trace);
            continue;
        }
        const TraceRecord r(j, source, line, &trace.layout);
        const std::string type = r.string("type");
        if (type == "header") r.fail("a second header record");
        if (type == "result") {
            const ojson& result = r.at("result");
            if (!result.is_object()) r.fail("\"result\" is not an object");
            const TraceRecord res(result, source, line, nullptr);
            trace.completion_time = res.number("completion_time");
            // The object as it was written (simulate's stdout), not re-serialised.
            const std::string prefix = R"({"type":"result","result":)";
            trace.result = text.rfind(prefix, 0) == 0 && text.back() == '}'
                               ? text.substr(prefix.size(), text.size() - prefix.size() - 1)
                               : result.dump();
            have_result = true;
            continue;
        }
        const double t = r.number("t");
        if (t < 0) r.fail("\"t\" is negative");
        if (t < last_t)
            r.fail("\"t\" " + std::to_string(t) + " is before the previous record's " + std::to_string(last_t));
        last_t = t;
        if (type == "step") {
            TraceStep s;
            s.line = line;
            s.t = t;
            s.human = r.point("human");
            s.robot = r.point("robot");
            s.human_target = r.task("human_target", true);
            s.robot_target = r.task("robot_target", true);
            s.human_waiting = r.boolean("human_waiting");
            s.robot_waiting = r.boolean("robot_waiting");
            if (r.has("belief")) {
                const ojson& b = r.at("belief");
                if (!b.is_object()) r.fail("\"belief\" is not an object of task id -> probability");
                s.belief.assign(trace.layout.tasks.size(), 0.0);
                double sum = 0;
                for (const auto& [id, p] : b.items()) {
                    const TaskIndex task = r.task(id, "belief", false);
                    if (!p.is_number() || !(p.get<double>() >= 0 && p.get<double>() <= 1))
                        r.fail("belief of \"" + id + "\" is not a probability in [0, 1]");
                    s.belief[static_cast<std::size_t>(task)] = p.get<double>();
                    sum += p.get<double>();
                }
                if (!b.empty() && std::abs(sum - 1) > 1e-6)
                    r.fail("the belief sums to " + number(sum) + ", not 1");
            }
            trace.steps.push_back(std::move(s));
        } else if (type == "event") {
            TraceEvent e;
            e.line = line;
            e.t = t;
            e.kind = parse_event_kind(r, r.string("event"));
            e.task = r.task("task", false);
            if (r.has("by")) {
                // Written only for an actor: "" (none) is as wrong here as any other name.
                const std::string by = r.string("by");
                try {
                    e.by = parse_actor(by);
                } catch (const ParameterError&) {
                }
                if (e.by == Actor::none) r.fail("\"by\" is \"" + by + "\", not human, robot or both");
            }
            if ((e.kind == TraceEventKind::complete || e.kind == TraceEventKind::wait) && e.by == Actor::none)
                r.fail("a " + std::string(to_string(e.kind)) + " event has no \"by\"");
            e.human = r.point("human");
            e.robot = r.point("robot");
            trace.events.push_back(std::move(e));
        } else if (type == "replan") {
            TraceReplan p;
            p.line = line;
            p.t = t;
            p.counted = r.boolean("counted");
            p.reason = r.named("reason", parse_replan_reason);
            p.human_first = r.task("human_first", true);
            p.status = r.named("status", parse_solve_status);
            p.computed_at = r.has("computed_at") ? r.number("computed_at") : t;
            if (p.status != SolveStatus::infeasible) {
                p.human = r.tasks("human");
                p.robot = r.tasks("robot");
                p.makespan = r.number("makespan");
            }
            trace.replans.push_back(std::move(p));
        } else {
            r.fail("unknown record type \"" + type + "\"");
        }
    }
    trace.lines = line;
    if (line == 0) throw InputError(std::string(source) + ": empty: no header record");
    if (!have_result)
        throw InputError(std::string(source) + ":" + std::to_string(line) +
                         ": the trace ends here without its result record: it is truncated (the trial did not "
                         "finish writing it) or was not written by hrc simulate --trace");
    if (trace.steps.empty()) throw InputError(std::string(source) + ": no step record");
    return trace;
}

Trace load_trace(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": is a directory, not a trace");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open the trace file");
    return read_trace(in, path.string());
}

}  // namespace hrc
