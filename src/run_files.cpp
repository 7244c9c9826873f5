// Run files: settings beside the CSV, reading rows back, merging shards, summaries.

#include "hrc/run_files.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"
#include "hrc/text.hpp"
#include "io/settings_json.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace hrc {
namespace {

using ojson = nlohmann::ordered_json;

std::string hex64(std::uint64_t x) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(x));
    return buf;
}

/// A JSON value as it goes into a one-line message: short, printable.
std::string shown(const ojson& v) {
    const std::string text = v.dump(-1, ' ', false, ojson::error_handler_t::replace);
    return text.size() <= 80 ? text : text.substr(0, 77) + "...";
}

std::string difference(const ojson& file, const ojson& now, const std::string& where) {
    const std::string at = where.empty() ? "settings" : where;
    if (file.type() != now.type() || (!file.is_object() && !file.is_array())) {
        if (file == now) return "";
        return at + ": " + shown(file) + " in the file, " + shown(now) + " now";
    }
    if (file.is_array()) {
        for (std::size_t i = 0; i < file.size() && i < now.size(); ++i) {
            std::string d = difference(file[i], now[i], where + "[" + std::to_string(i) + "]");
            if (!d.empty()) return d;
        }
        if (file.size() != now.size())
            return at + ": " + std::to_string(file.size()) + " entries in the file, " + std::to_string(now.size()) +
                   " now";
        return "";
    }
    for (const auto& [key, value] : now.items()) {
        const std::string path = where.empty() ? key : where + "." + key;
        if (!file.contains(key)) return path + ": missing in the file, " + shown(value) + " now";
        std::string d = difference(file[key], value, path);
        if (!d.empty()) return d;
    }
    for (const auto& [key, value] : file.items())
        if (!now.contains(key))
            return (where.empty() ? key : where + "." + key) + ": " + shown(value) + " in the file, not a setting now";
    return "";
}

}  // namespace

void RowsHash::add(std::string_view row) { value = fnv1a("\n", fnv1a(row, value)); }

std::string RowsHash::hex() const { return hex64(value); }

std::string settings_difference(std::string_view file, std::string_view now) {
    if (file == now) return "";
    try {
        const std::string d = difference(ojson::parse(file), ojson::parse(now), "");
        return d.empty() ? "settings: formatted differently" : d;
    } catch (const ojson::exception&) {
        return "settings: not valid JSON in the file";
    }
}

std::string settings_json(const ExperimentSettings& s, const std::vector<NamedLayout>& layouts) {
    ojson j;
    j["design"] = to_string(s.design);
    j["participants"] = s.participants;
    j["seed"] = s.seed;
    j["allocator"] = to_string(s.allocator);
    j["allocator_time_limit"] = s.allocator_options.time_limit;
    j["dt"] = s.trial.dt;
    j["time_limit"] = s.trial.time_limit;
    j["human"] = detail::human_model_json(s.human);
    ojson spread;
    spread["beta_choice"] = s.spread.beta_choice;
    spread["bezier_b"] = s.spread.bezier_b;
    j["participant_spread"] = spread;
    j["common_random_numbers"] = s.common_random_numbers;
    j["inference"] = detail::inference_json(s.inference);
    ojson ls = ojson::array();
    for (const auto& l : layouts) {
        ojson e;
        e["name"] = l.name;
        e["fnv1a"] = hex64(fnv1a(layout_to_json(l.layout)));
        ls.push_back(e);
    }
    j["layouts"] = ls;
    return j.dump();
}

std::filesystem::path meta_path(const std::filesystem::path& csv) { return csv.string() + ".meta.json"; }

void write_meta(const std::filesystem::path& csv, const RunMeta& meta) {
    ojson j;
    j["settings"] = ojson::parse(meta.settings);
    j["shard"] = std::to_string(meta.shard.index) + "/" + std::to_string(meta.shard.count);
    j["begin"] = meta.begin;
    j["end"] = meta.end;
    j["total"] = meta.total;
    j["timings"] = meta.timings;
    j["rows"] = meta.rows;
    j["rows_fnv1a"] = meta.rows_fnv1a;
    const auto path = meta_path(csv);
    const std::filesystem::path tmp = path.string() + ".tmp";
    {
        errno = 0;
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(tmp.string() + ": cannot open for writing (" + os_reason() + ")");
        out << j.dump(2) << "\n";
        if (!out.flush()) throw InputError(tmp.string() + ": cannot write (" + os_reason() + ")");
    }
    // A rename replaces the old settings at once: an interruption never leaves half a file.
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw InputError(path.string() + ": cannot write (" + ec.message() + ")");
    }
}

RunMeta parse_meta(std::string_view text, std::string_view source) {
    const std::string name(source);
    const auto bad = [&](const std::string& why) {
        return InputError(name + ": not a valid run settings file (" + why + ")");
    };
    ojson j;
    try {
        j = ojson::parse(text);
    } catch (const ojson::parse_error& e) {
        throw bad("not valid JSON at byte " + std::to_string(e.byte));
    } catch (const ojson::exception&) {
        throw bad("not valid JSON: a number out of range");  // 1e999; the library's text is not for users
    }
    if (!j.is_object()) throw bad("the top level is not a JSON object");
    const auto need = [&](const char* key, bool (ojson::*is)() const noexcept, const char* what) -> const ojson& {
        if (!j.contains(key)) throw bad("no \"" + std::string(key) + "\"");
        const ojson& v = j[key];
        if (!(v.*is)()) throw bad("\"" + std::string(key) + "\" is not " + what);
        return v;
    };
    RunMeta m;
    if (!need("settings", &ojson::is_object, "an object").is_object()) throw bad("settings");
    m.settings = j["settings"].dump();
    try {
        m.shard = parse_shard(need("shard", &ojson::is_string, "a string").get<std::string>());
    } catch (const ParameterError&) {
        throw bad("\"shard\" " + shown(j["shard"]) + " is not K/N");
    }
    m.begin = need("begin", &ojson::is_number_unsigned, "a non-negative integer").get<std::size_t>();
    m.end = need("end", &ojson::is_number_unsigned, "a non-negative integer").get<std::size_t>();
    m.total = need("total", &ojson::is_number_unsigned, "a non-negative integer").get<std::size_t>();
    m.timings = need("timings", &ojson::is_boolean, "true or false").get<bool>();
    if (j.contains("rows") || j.contains("rows_fnv1a")) {
        m.rows = need("rows", &ojson::is_number_unsigned, "a non-negative integer").get<std::size_t>();
        m.rows_fnv1a = need("rows_fnv1a", &ojson::is_string, "a string").get<std::string>();
    }
    if (m.begin > m.end || m.end > m.total) throw InputError(name + ": begin/end/total are inconsistent");
    if (m.rows > m.end - m.begin) throw InputError(name + ": rows is more than the shard's trials");
    return m;
}

RunMeta read_meta(const std::filesystem::path& csv) {
    const auto path = meta_path(csv);
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path.string() + ": cannot open the run's settings file (" + os_reason() +
                         "; hrc experiment --out writes it beside the CSV)");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw InputError(path.string() + ": cannot read (" + os_reason() + ")");
    return parse_meta(text.str(), path.string());
}

TrialCsv parse_trial_csv(std::string_view text, std::string_view source) {
    TrialCsv csv;
    std::size_t columns = 0;
    bool first = true;
    CsvOptions options;
    options.allow_torn_end = true;
    read_csv(text, source, [&](const CsvRecord& r) {
        if (!r.terminated) {  // a row cut off by an interruption
            csv.torn = true;
            return;
        }
        if (first) {
            csv.header = std::string(r.raw);
            columns = r.fields.size();
            first = false;
            return;
        }
        if (r.fields.size() != columns)
            throw InputError(std::string(source) + ":" + std::to_string(r.line) + ": " +
                             std::to_string(r.fields.size()) + " fields, the header has " + std::to_string(columns));
        csv.rows.emplace_back(r.raw);
        csv.lines.push_back(r.line);
    }, options);
    if (first) throw InputError(std::string(source) + ": no header line");
    return csv;
}

TrialCsv read_trial_csv(const std::filesystem::path& path) {
    return parse_trial_csv(read_file_text(path, "trial CSV"), path.string());
}

void check_trial_header(std::string_view header, std::string_view expected, std::string_view source) {
    if (header == expected) return;
    const auto have = split_csv_record(header, source), want = split_csv_record(expected, source);
    std::string what;
    for (std::size_t i = 0; i < want.size() && what.empty(); ++i)
        if (i >= have.size() || have[i] != want[i])
            what = "column " + std::to_string(i + 1) + " is " +
                   (i < have.size() ? quoted_excerpt(have[i]) : std::string("missing")) + ", expected \"" + want[i] +
                   "\"";
    if (what.empty()) what = "it has " + std::to_string(have.size()) + " columns, expected " + std::to_string(want.size());
    throw InputError(std::string(source) + ": its header differs from this hrc's (" + what +
                     "): written by another version of hrc or with other options; this hrc writes " +
                     std::string(expected));
}

std::string trial_key(std::string_view row) {
    const auto fields = split_csv_record(row, "trial row");
    std::string key;
    for (std::size_t i = 0; i < 4 && i < fields.size(); ++i) {
        if (i > 0) key += ',';
        key += csv_quote(fields[i]);
    }
    return key;
}

std::string trial_key(const TrialSpec& spec, std::string_view layout_name) {
    return std::to_string(spec.participant) + "," + csv_quote(spec.condition) + "," +
           std::string(to_string(spec.robot)) + "," + csv_quote(layout_name);
}

RunMeta merge_shards(const std::vector<std::filesystem::path>& shards, std::ostream& out) {
    if (shards.empty()) throw InputError("merge: no shard files given");
    std::vector<RunMeta> metas;
    for (const auto& s : shards) {
        errno = 0;
        if (!std::ifstream(s, std::ios::binary))  // the shard itself first, then its settings
            throw InputError(s.string() + ": cannot open the shard (" + os_reason() + ")");
        metas.push_back(read_meta(s));
    }
    const RunMeta& first = metas.front();
    std::map<int, std::size_t> by_index;  // shard K -> position in `shards`
    for (std::size_t i = 0; i < shards.size(); ++i) {
        const RunMeta& m = metas[i];
        const std::string name = shards[i].string();
        if (m.settings != first.settings)
            throw InputError(name + ": its settings differ from " + shards.front().string() + "'s");
        if (m.shard.count != first.shard.count || m.total != first.total || m.timings != first.timings)
            throw InputError(name + ": shard " + std::to_string(m.shard.index) + "/" + std::to_string(m.shard.count) +
                             " is not from the same split as " + shards.front().string());
        if (!by_index.emplace(m.shard.index, i).second)
            throw InputError(name + ": shard " + std::to_string(m.shard.index) + " is given twice");
    }
    for (int k = 1; k <= first.shard.count; ++k)
        if (!by_index.count(k))
            throw InputError("merge: shard " + std::to_string(k) + "/" + std::to_string(first.shard.count) +
                             " is missing");
    std::set<std::string> seen;
    std::string header;
    std::vector<const std::vector<std::string>*> parts;
    std::vector<TrialCsv> files;
    files.reserve(shards.size());
    std::size_t expected_begin = 0;
    for (const auto& [k, i] : by_index) {
        const RunMeta& m = metas[i];
        const std::string name = shards[i].string();
        if (m.begin != expected_begin) throw InputError(name + ": its trials do not follow the previous shard's");
        expected_begin = m.end;
        files.push_back(read_trial_csv(shards[i]));
        const TrialCsv& csv = files.back();
        check_trial_header(csv.header, csv_header(m.timings), name);
        if (header.empty()) header = csv.header;
        if (csv.torn || csv.rows.size() != m.end - m.begin)
            throw InputError(name + ": has " + std::to_string(csv.rows.size()) + " complete rows, expected " +
                             std::to_string(m.end - m.begin) + " (an interrupted shard: run it again with --resume)");
        RowsHash hash;
        for (std::size_t r = 0; r < m.rows; ++r) hash.add(csv.rows[r]);
        if (hash.hex() != m.rows_fnv1a)
            throw InputError(name + ": its rows were changed after hrc wrote them (their checksum differs from " +
                             meta_path(shards[i]).string() + ")");
        for (const auto& row : csv.rows)
            if (!seen.insert(trial_key(row)).second)
                throw InputError(name + ": trial " + trial_key(row) + " appears twice");
    }
    if (expected_begin != first.total) throw InputError("merge: the shards do not cover every trial");
    out << header << '\n';
    RowsHash hash;
    for (const auto& csv : files)
        for (const auto& row : csv.rows) {
            out << row << '\n';
            hash.add(row);
        }
    RunMeta merged = first;
    merged.shard = {1, 1};
    merged.begin = 0;
    merged.end = first.total;
    merged.rows = first.total;
    merged.rows_fnv1a = hash.hex();
    return merged;
}

std::string summary_table(const std::string& header, const std::vector<std::string>& rows) {
    // Columns by name from the file's own header (checked against csv_header
    // on resume), so a reordered or extended header still sums the right ones.
    const auto names = split_csv_record(header, "trial header");
    auto column = [&](std::string_view name) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) throw InputError("summary: the CSV header has no column " + std::string(name));
        return static_cast<std::size_t>(it - names.begin());
    };
    const std::size_t c_robot = column("robot"), c_status = column("status"), c_time = column("completion_time"),
                      c_single = column("robot_uncontested"), c_contested = column("contested"),
                      c_singles = column("single_tasks"), c_error = column("error_rate");
    struct Acc {
        int trials = 0, failed = 0;
        double sum = 0, sum2 = 0;
        long robot_single = 0, contested = 0, single_tasks = 0;
        double error_sum = 0;
        int error_n = 0;
    };
    std::map<std::string, Acc> acc;
    std::vector<std::string> order = {"fixed", "reactive", "oracle", "bayesian"};
    // Rows come from this hrc (fresh or checked on resume); a field that is
    // not a number counts as 0 rather than aborting the summary.
    const auto num = [](const std::string& s) { return std::strtod(s.c_str(), nullptr); };
    const auto count = [](const std::string& s) {  // an integer column; not a number: 0
        long v = 0;
        std::from_chars(s.data(), s.data() + s.size(), v);
        return std::clamp(v, -1000000000L, 1000000000L);  // sums of them cannot overflow
    };
    for (const auto& row : rows) {
        const auto f = split_csv_record(row, "trial row");
        if (f.size() != names.size()) continue;
        Acc& a = acc[f[c_robot]];
        ++a.trials;
        if (f[c_status] != "ok") {
            ++a.failed;
            continue;
        }
        const double t = num(f[c_time]);
        a.sum += t;
        a.sum2 += t * t;
        a.robot_single += count(f[c_single]);
        a.contested += count(f[c_contested]);
        a.single_tasks += count(f[c_singles]);
        if (!f[c_error].empty()) {
            a.error_sum += num(f[c_error]);
            ++a.error_n;
        }
    }
    std::ostringstream out;
    char line[256];
    std::snprintf(line, sizeof line, "%-9s %7s %7s %22s %13s %11s %10s\n", "robot", "trials", "failed",
                  "completion [s] (95% CI)", "robot single*", "competition", "error rate");
    out << line;
    for (const auto& name : order) {
        const auto it = acc.find(name);
        if (it == acc.end()) continue;
        const Acc& a = it->second;
        const int n = a.trials - a.failed;
        const double mean = n > 0 ? a.sum / n : NAN;
        const double var = n > 1 ? (a.sum2 - n * mean * mean) / (n - 1) : 0.0;
        const double half = n > 1 ? 1.96 * std::sqrt(std::max(var, 0.0) / n) : 0.0;
        char ci[64], err[32];
        std::snprintf(ci, sizeof ci, "%.3f +/- %.3f", mean, half);
        if (a.error_n > 0)
            std::snprintf(err, sizeof err, "%.1f%%", 100.0 * a.error_sum / a.error_n);
        else
            std::snprintf(err, sizeof err, "-");
        std::snprintf(line, sizeof line, "%-9s %7d %7d %22s %13.3f %10.1f%% %10s\n", name.c_str(), a.trials, a.failed,
                      ci, n > 0 ? static_cast<double>(a.robot_single) / n : 0.0,
                      a.single_tasks > 0 ? 100.0 * static_cast<double>(a.contested) / static_cast<double>(a.single_tasks) : 0.0,
                      err);
        out << line;
    }
    out << "* one-agent tasks per trial the robot completed while the human was not moving toward them "
           "(docs/model.md §7.1)\n";
    return out.str();
}

// ---------------------------------------------------------------------------
// Running into a file

namespace {

void write_rows_atomically(const std::filesystem::path& path, std::string_view header,
                           const std::vector<const std::string*>& rows) {
    const std::filesystem::path tmp = path.string() + ".tmp";
    {
        errno = 0;
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(tmp.string() + ": cannot open for writing (" + os_reason() + ")");
        out << header << '\n';
        for (const std::string* row : rows) out << *row << '\n';
        if (!out.flush()) throw InputError(tmp.string() + ": cannot write (" + os_reason() + ")");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw InputError(path.string() + ": cannot replace it (" + ec.message() + ")");
}

/// The first csv_header(false) fields of a row: what a re-run must reproduce
/// (allocator_ms, with --timings, is a wall time).
std::vector<std::string> deterministic_fields(std::string_view row) {
    auto f = split_csv_record(row, "trial row");
    const std::size_t n = split_csv_record(csv_header(false)).size();
    if (f.size() > n) f.resize(n);
    return f;
}

/// Re-runs the trials of `rows` (CSV rows of this run, with the lines they are
/// on) and throws InputError naming the first one that a re-run does not give.
void verify_by_rerun(const std::filesystem::path& path, const ExperimentSettings& settings,
                     const std::vector<NamedLayout>& layouts, const std::vector<TrialSpec>& trials,
                     const std::map<std::string, std::size_t>& index_of,
                     const std::vector<std::pair<std::size_t, const std::string*>>& rows, int jobs,
                     const AllocatorFactory& make_allocator) {
    if (rows.empty()) return;
    std::vector<TrialSpec> specs;
    for (const auto& [line, row] : rows) specs.push_back(trials[index_of.at(trial_key(*row))]);
    std::vector<std::string> again(specs.size());
    RunCallbacks callbacks;
    callbacks.on_row = [&](std::size_t i, const TrialRow& r) { again[i] = csv_row(r, false); };
    run_trials(settings, layouts, specs, jobs, make_allocator, callbacks);
    const auto names = split_csv_record(csv_header(false));
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto have = deterministic_fields(*rows[i].second), want = deterministic_fields(again[i]);
        if (have == want) continue;
        std::string what;
        for (std::size_t c = 0; c < want.size() && what.empty(); ++c)
            if (c >= have.size() || have[c] != want[c])
                what = names[c] + " " + (c < have.size() ? quoted_excerpt(have[c]) : std::string("missing")) +
                       " in the file, \"" + want[c] + "\" from a re-run";
        throw InputError(path.string() + ":" + std::to_string(rows[i].first) + ": trial " + trial_key(*rows[i].second) +
                         " was changed after hrc wrote it (" + what +
                         "); restore the file, or start again with --force");
    }
}

}  // namespace

void write_trial_csv(const std::filesystem::path& path, std::string_view header, const std::vector<std::string>& rows) {
    std::vector<const std::string*> ptrs;
    ptrs.reserve(rows.size());
    for (const auto& row : rows) ptrs.push_back(&row);
    write_rows_atomically(path, header, ptrs);
}

RunPlan plan_run(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts, Shard shard,
                 bool timings) {
    const std::vector<TrialSpec> all = make_trials(settings, layouts);
    const auto [begin, end] = shard_range(all.size(), shard);
    RunPlan plan;
    plan.meta = RunMeta{settings_json(settings, layouts), shard, begin, end, all.size(), timings};
    plan.header = csv_header(timings);
    for (std::size_t i = begin; i < end; ++i) {
        plan.trials.push_back(all[i]);
        plan.keys.push_back(trial_key(all[i], layouts[static_cast<std::size_t>(all[i].layout)].name));
    }
    plan.todo = plan.trials;
    return plan;
}

void check_run_file(const std::filesystem::path& csv, RunFileMode mode) {
    // The file is rewritten and renamed on resume and gets a .meta.json
    // sibling: a device or a directory (say /dev/null) must not be.
    std::error_code ec;
    const bool exists = std::filesystem::exists(csv, ec);
    if (exists && !std::filesystem::is_regular_file(csv, ec))
        throw InputError(csv.string() + ": --out must be a regular file (or a new one), not a device or directory");
    if (mode != RunFileMode::create) return;
    if (exists) throw InputError(csv.string() + ": exists; add --resume to finish that run, or --force to replace it");
    if (std::filesystem::exists(meta_path(csv), ec))
        throw InputError(meta_path(csv).string() +
                         ": exists (the settings of an earlier run); add --force to replace it");
}

RunPlan plan_resume(const std::filesystem::path& csv, RunPlan fresh, const ExperimentSettings& settings,
                    const std::vector<NamedLayout>& layouts, int jobs, const AllocatorFactory& make_allocator) {
    std::error_code ec;
    if (!std::filesystem::exists(csv, ec)) return fresh;
    RunPlan plan = std::move(fresh);
    const std::string name = csv.string();
    TrialCsv file = read_trial_csv(csv);
    check_trial_header(file.header, plan.header, name);
    const RunMeta old = read_meta(csv);
    const RunMeta& now = plan.meta;
    const auto shard_of = [](const RunMeta& m) {
        return std::to_string(m.shard.index) + "/" + std::to_string(m.shard.count);
    };
    std::string diff = settings_difference(old.settings, now.settings);
    if (diff.empty() && (old.shard.index != now.shard.index || old.shard.count != now.shard.count))
        diff = "--shard: " + shard_of(old) + " in the file, " + shard_of(now) + " now";
    if (diff.empty() && old.timings != now.timings)
        diff = std::string("--timings: ") + (old.timings ? "on" : "off") + " in the file, " +
               (now.timings ? "on" : "off") + " now";
    if (!diff.empty())
        throw InputError(name + ": was written with other settings (" + diff + ", see " + meta_path(csv).string() +
                         "); resume with the same options, or choose another --out");
    std::map<std::string, std::size_t> index_of;  // key -> index into plan.trials
    for (std::size_t i = 0; i < plan.keys.size(); ++i) index_of[plan.keys[i]] = i;
    std::set<std::string> have;
    for (std::size_t r = 0; r < file.rows.size(); ++r) {
        const std::string key = trial_key(file.rows[r]);
        const std::string where = name + ":" + std::to_string(file.lines[r]);
        if (!index_of.count(key)) throw InputError(where + ": trial " + key + " is not in this run");
        if (!have.insert(key).second) throw InputError(where + ": trial " + key + " appears twice");
    }
    // Rows hrc wrote are unchanged: the checkpointed ones by their checksum
    // (or, when it differs, a re-run that finds the row), the few written
    // after the last checkpoint (a crash) by a re-run.
    if (old.rows > file.rows.size())
        throw InputError(name + ": has " + std::to_string(file.rows.size()) + " rows, but " + std::to_string(old.rows) +
                         " were written (see " + meta_path(csv).string() +
                         "); restore the file, or start again with --force");
    RowsHash check;
    for (std::size_t r = 0; r < old.rows; ++r) check.add(file.rows[r]);
    std::vector<std::pair<std::size_t, const std::string*>> rerun;
    const std::size_t from = check.hex() == old.rows_fnv1a ? old.rows : 0;
    for (std::size_t r = from; r < file.rows.size(); ++r) rerun.emplace_back(file.lines[r], &file.rows[r]);
    verify_by_rerun(csv, settings, layouts, plan.trials, index_of, rerun, jobs, make_allocator);
    if (from == 0 && old.rows > 0 && check.hex() != old.rows_fnv1a)
        throw InputError(name + ": its rows were changed after hrc wrote them (their checksum differs from " +
                         meta_path(csv).string() + "); restore the file, or start again with --force");
    plan.kept = std::move(file.rows);
    RowsHash hash;
    for (const auto& row : plan.kept) hash.add(row);
    plan.meta.rows = plan.kept.size();
    plan.meta.rows_fnv1a = hash.hex();
    plan.resumed = true;
    plan.todo.clear();
    for (std::size_t i = 0; i < plan.trials.size(); ++i)
        if (!have.count(plan.keys[i])) plan.todo.push_back(plan.trials[i]);
    return plan;
}

RunFileWriter::RunFileWriter(std::filesystem::path csv, const RunPlan& plan)
    : csv_(std::move(csv)),
      meta_(plan.meta),
      header_(plan.header),
      keys_(plan.keys),
      kept_(plan.kept.size()),
      rows_(plan.kept) {
    for (const auto& row : rows_) hash_.add(row);
    meta_.rows = rows_.size();
    meta_.rows_fnv1a = hash_.hex();
    if (plan.resumed) {
        // Rewritten without a torn last row, then appended to.
        write_meta(csv_, meta_);
        write_trial_csv(csv_, header_, rows_);
        errno = 0;
        file_.open(csv_, std::ios::binary | std::ios::app);
    } else {
        // The settings first: when they cannot be written, no header-only CSV is left behind.
        write_meta(csv_, meta_);
        errno = 0;
        file_.open(csv_, std::ios::binary | std::ios::trunc);
        if (file_) file_ << header_ << '\n' << std::flush;
        if (!file_) {
            const std::string reason = os_reason();
            std::error_code ec;
            std::filesystem::remove(meta_path(csv_), ec);
            throw InputError(csv_.string() + ": cannot open for writing (" + reason + ")");
        }
    }
    if (!file_) throw InputError(csv_.string() + ": cannot open for writing (" + os_reason() + ")");
    last_checkpoint_ = std::chrono::steady_clock::now();
}

void RunFileWriter::append(std::string row) {
    rows_.push_back(std::move(row));
    file_ << rows_.back() << '\n';
    file_.flush();
    hash_.add(rows_.back());
    if (std::chrono::steady_clock::now() - last_checkpoint_ > std::chrono::seconds(1)) checkpoint();
}

void RunFileWriter::checkpoint() {
    meta_.rows = rows_.size();
    meta_.rows_fnv1a = hash_.hex();
    write_meta(csv_, meta_);
    last_checkpoint_ = std::chrono::steady_clock::now();
}

void RunFileWriter::check() const {
    if (!file_) throw InputError(csv_.string() + ": write error (" + os_reason() + ")");
}

void RunFileWriter::finish() {
    if (kept_ == 0) {
        checkpoint();
        return;
    }
    // A resumed run: its rows in trial order, as an uninterrupted run has them.
    std::map<std::string, const std::string*> by_key;
    for (const auto& row : rows_) by_key[trial_key(row)] = &row;
    std::vector<const std::string*> sorted;
    RowsHash sorted_hash;
    for (const auto& key : keys_) {
        const auto it = by_key.find(key);
        if (it == by_key.end())
            throw InputError(csv_.string() + ": trial " + key + " has no row: the run is not finished (resume it)");
        sorted.push_back(it->second);
        sorted_hash.add(*sorted.back());
    }
    file_.close();
    hash_ = sorted_hash;
    checkpoint();  // the checksum of the sorted rows, before they replace the file
    write_rows_atomically(csv_, header_, sorted);
}

RunMeta merge_shard_files(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& out) {
    // Into a temporary file first: the shards are read before anything is replaced.
    const std::filesystem::path tmp = out.string() + ".tmp";
    std::error_code ec;
    RunMeta merged;
    {
        errno = 0;
        std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
        if (!file) throw InputError(tmp.string() + ": cannot open for writing (" + os_reason() + ")");
        try {
            merged = merge_shards(shards, file);
        } catch (...) {
            file.close();
            std::filesystem::remove(tmp, ec);
            throw;
        }
        if (!file.flush()) throw InputError(tmp.string() + ": write error (" + os_reason() + ")");
    }
    try {
        write_meta(out, merged);
    } catch (...) {
        std::filesystem::remove(tmp, ec);
        throw;
    }
    std::filesystem::rename(tmp, out, ec);
    if (ec) throw InputError(out.string() + ": cannot write (" + ec.message() + ")");
    return merged;
}

}  // namespace hrc
