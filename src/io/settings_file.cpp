// The settings file of a run (FILE.csv.meta.json): its settings as canonical
// JSON, how two of them differ, and reading and writing the file.

#include "hrc/io/settings_file.hpp"

#include "hrc/error.hpp"
#include "hrc/text.hpp"
#include "settings_json.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstdio>
#include <fstream>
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

bool checkpoint_holds(const RunMeta& meta, const std::vector<std::string>& rows) {
    if (meta.rows > rows.size()) return false;
    RowsHash hash;
    for (std::size_t r = 0; r < meta.rows; ++r) hash.add(rows[r]);
    return hash.hex() == meta.rows_fnv1a;
}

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
    detail::add_trial_model_json(j, s.allocator, s.allocator_options, s.trial, s.human);
    ojson spread;
    spread["beta_choice"] = s.spread.beta_choice;
    spread["bezier_b"] = s.spread.bezier_b;
    spread["avoiders"] = s.spread.avoiders;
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
    m.settings = need("settings", &ojson::is_object, "an object").dump();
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

}  // namespace hrc
