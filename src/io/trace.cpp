// Trial traces (docs/trace.md): the header and result records, and reading a
// trace back with errors that name the line.

#include "hrc/io/trace.hpp"
#include "hrc/error.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/text.hpp"
#include "layout_doc.hpp"
#include "settings_json.hpp"
#include "trace_doc.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <istream>
#include <limits>
#include <optional>
#include <sstream>
#include <type_traits>
#include <utility>

namespace hrc {
namespace {

using ojson = nlohmann::ordered_json;

// Reads one record's fields; every failure names the trace and the line.
class TraceRecord {
public:
    /// `within`: where `j` is in its record ("settings: human: "), said
    /// before every failure; empty for a whole record.
    TraceRecord(const ojson& j, std::string_view source, int line, const Layout* layout, std::string within = "")
        : j_(j), source_(source), line_(line), layout_(layout), within_(std::move(within)) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(std::string(source_) + ":" + std::to_string(line_) + ": " + within_ + what);
    }
    const ojson& at(const char* key) const {
        const auto it = j_.find(key);
        if (it == j_.end()) fail(within_.empty() ? type() + " record has no \"" + key + "\"" : "no \"" + std::string(key) + "\"");
        return *it;
    }
    const ojson& object(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_object()) fail(std::string("\"") + key + "\" is not an object");
        return v;
    }
    /// The object at `key`, read with the same source, line and layout.
    TraceRecord nested(const char* key) const {
        return TraceRecord(object(key), source_, line_, layout_, within_ + key + ": ");
    }
    std::uint64_t unsigned_integer(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_number_unsigned()) fail(std::string("\"") + key + "\" is not an unsigned integer");
        return v.get<std::uint64_t>();
    }
    int integer(const char* key) const {
        const ojson& v = at(key);
        if (!v.is_number_integer() || v.get<long long>() < std::numeric_limits<int>::min() ||
            v.get<long long>() > std::numeric_limits<int>::max())
            fail(std::string("\"") + key + "\" is not an integer");
        return static_cast<int>(v.get<long long>());
    }
    /// A number, or null for none.
    std::optional<double> number_or_null(const char* key) const {
        return at(key).is_null() ? std::nullopt : std::optional<double>(number(key));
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
    std::string within_;
};

TraceEventKind parse_event_kind(const TraceRecord& r, const std::string& text) {
    try {
        return parse_trial_event_kind(text);
    } catch (const ParameterError&) {
        r.fail("unknown event \"" + text + "\"");
    }
}

// The header's settings, every field trial_settings_json writes (the ones
// written only for some humans, or only when set, read when present).
void read_settings(const TraceRecord& s, Trace& trace) {
    TrialSettings& out = trace.settings;
    out.robot = s.named("robot", parse_robot_kind);
    out.seed = s.unsigned_integer("seed");
    out.allocator = s.named("allocator", parse_allocator_kind);
    out.allocator_options.time_limit = s.number("allocator_time_limit");
    out.trial.dt = s.number("dt");
    if (!(out.trial.dt > 0)) s.fail("\"dt\" must be > 0");
    out.trial.time_limit = s.number("time_limit");
    if (s.has("replan_latency")) out.trial.replan_latency = s.number("replan_latency");

    const TraceRecord h = s.nested("human");
    HumanModel& human = out.human;
    human.kind = h.named("model", parse_human_kind);
    human.beta_choice = h.number("beta_choice");
    const ojson& penalty = h.at("avoid_penalty");
    if (penalty.is_string() && penalty.get<std::string>() == "inf")
        human.avoid_penalty = std::numeric_limits<double>::infinity();
    else
        human.avoid_penalty = h.number("avoid_penalty");
    human.alpha = h.number("alpha");
    const ojson& script = h.at("script");
    if (!script.is_array()) h.fail("\"script\" is not an array of task indices");
    for (const ojson& task : script) {
        if (!task.is_number_integer() || task.get<long long>() < 0 ||
            task.get<long long>() >= static_cast<long long>(trace.layout.tasks.size()))
            h.fail("\"script\" is not an array of the layout's task indices");
        human.script.push_back(static_cast<TaskIndex>(task.get<long long>()));
    }
    human.motion.a = h.number("a");
    human.motion.b = h.number("b");
    if (h.has("reach_radius")) human.reach_radius = h.number("reach_radius");
    if (h.has("step_beta")) human.steering.beta = h.number("step_beta");
    if (h.has("change_rate")) human.steering.change_rate = h.number("change_rate");
    if (h.has("step_headings")) human.steering.headings = h.integer("step_headings");
    if (h.has("trajectory_samples")) {
        const std::uint64_t n = h.unsigned_integer("trajectory_samples");
        trace.trajectory_samples = static_cast<std::size_t>(n);
    }

    const TraceRecord i = s.nested("inference");
    out.inference.beta = i.number("beta");
    out.inference.gamma = i.number("gamma");
    out.inference.utility = i.number("utility");
    out.inference.cost = i.number("cost");
    out.inference.headings = i.integer("headings");
}

// The result record's object: every field of a TrialRecord, by its names
// (error_rate_belief may be absent: traces of format 1 written before it).
TrialRecord read_result(const TraceRecord& r) {
    TrialRecord out;
    for_each_field(out, [&r](const char* name, auto& field) {
        using T = std::remove_cvref_t<decltype(field)>;
        if constexpr (std::is_same_v<T, std::string>) {
            field = r.string(name);
        } else if constexpr (std::is_same_v<T, HumanKind>) {
            field = r.named(name, parse_human_kind);
        } else if constexpr (std::is_same_v<T, TrialStatus>) {
            field = r.named(name, parse_trial_status);
        } else if constexpr (std::is_same_v<T, std::uint64_t>) {
            field = r.unsigned_integer(name);
        } else if constexpr (std::is_same_v<T, int>) {
            field = r.integer(name);
        } else if constexpr (std::is_same_v<T, double>) {
            field = r.number(name);
        } else {
            static_assert(std::is_same_v<T, std::optional<double>>);
            if (r.has(name) || std::string_view(name) != "error_rate_belief") field = r.number_or_null(name);
        }
    });
    return out;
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
    read_settings(TraceRecord(r.object("settings"), source, 1, &trace.layout, "settings: "), trace);
}

}  // namespace

ojson detail::trial_settings_document(const TrialSettings& s, std::optional<std::size_t> trajectory_samples) {
    ojson j;
    j["robot"] = to_string(s.robot);
    j["seed"] = s.seed;
    detail::add_trial_model_json(j, s.allocator, s.allocator_options, s.trial, s.human, trajectory_samples);
    j["inference"] = detail::inference_json(s.inference);
    return j;
}

ojson detail::trial_record_document(const TrialRecord& record) {
    ojson out;
    for_each_field(record, [&out](const char* name, const auto& field) {
        using T = std::remove_cvref_t<decltype(field)>;
        if constexpr (std::is_same_v<T, HumanKind> || std::is_same_v<T, TrialStatus>)
            out[name] = to_string(field);
        else if constexpr (std::is_same_v<T, std::optional<double>>)
            out[name] = field ? ojson(*field) : ojson(nullptr);
        else
            out[name] = field;
    });
    return out;
}

namespace {
// On one line; a file stem need not be UTF-8.
std::string one_line(const ojson& j) { return j.dump(-1, ' ', false, ojson::error_handler_t::replace); }
}  // namespace

std::string trial_settings_json(const TrialSettings& s, std::optional<std::size_t> trajectory_samples) {
    return detail::trial_settings_document(s, trajectory_samples).dump();
}

std::string trace_header_record(const Layout& layout, const TrialSettings& settings, std::string_view hrc_version) {
    ojson j;
    j["type"] = "header";
    j["format"] = "hrc-trace";
    j["version"] = trace_format_version;
    j["hrc"] = hrc_version;
    j["layout"] = detail::layout_document(layout);
    j["settings"] = detail::trial_settings_document(settings);
    return j.dump();
}

std::string trial_record_json(const TrialRecord& record) { return one_line(detail::trial_record_document(record)); }

std::string trace_result_record(const TrialRecord& record) {
    ojson j;
    j["type"] = "result";
    j["result"] = detail::trial_record_document(record);
    return one_line(j);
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
            trace.result = read_result(r.nested("result"));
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
