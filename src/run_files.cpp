// Run files: settings beside the CSV, reading rows back, merging shards, summaries.

#include "hrc/error.hpp"
#include "hrc/run_files.hpp"
#include "settings_json.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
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

std::uint64_t fnv1a(std::string_view s) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

std::vector<std::string_view> split(std::string_view row) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    for (;;) {
        const auto comma = row.find(',', start);
        out.push_back(row.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    return out;
}

}  // namespace

std::string settings_json(const ExperimentSettings& s, const std::vector<NamedLayout>& layouts) {
    ojson j;
    j["design"] = to_string(s.design);
    j["participants"] = s.participants;
    j["seed"] = s.seed;
    j["allocator"] = to_string(s.allocator);
    j["allocator_time_limit"] = s.allocator_time_limit;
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
    const auto path = meta_path(csv);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << j.dump(2) << "\n";
    if (!out) throw InputError(path.string() + ": cannot write");
}

RunMeta read_meta(const std::filesystem::path& csv) {
    const auto path = meta_path(csv);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open the run's settings file (written beside the CSV by --out)");
    RunMeta m;
    try {
        const ojson j = ojson::parse(in);
        m.settings = j.at("settings").dump();
        m.shard = parse_shard(j.at("shard").get<std::string>());
        m.begin = j.at("begin").get<std::size_t>();
        m.end = j.at("end").get<std::size_t>();
        m.total = j.at("total").get<std::size_t>();
        m.timings = j.at("timings").get<bool>();
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path.string() + ": not a valid run settings file: " + e.what());
    }
    if (m.begin > m.end || m.end > m.total) throw InputError(path.string() + ": begin/end/total are inconsistent");
    return m;
}

TrialCsv read_trial_csv(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open");
    std::stringstream buf;
    buf << in.rdbuf();
    const std::string text = buf.str();
    TrialCsv csv;
    std::size_t start = 0;
    bool first = true;
    while (start < text.size()) {
        const auto nl = text.find('\n', start);
        if (nl == std::string::npos) {
            csv.torn = true;  // a row cut off by an interruption
            break;
        }
        std::string line = text.substr(start, nl - start);
        start = nl + 1;
        if (first) {
            csv.header = std::move(line);
            first = false;
        } else {
            csv.rows.push_back(std::move(line));
        }
    }
    if (csv.header.empty()) throw InputError(path.string() + ": no header line");
    return csv;
}

std::string trial_key(std::string_view row) {
    std::size_t pos = 0;
    for (int field = 0; field < 4; ++field) {
        pos = row.find(',', pos);
        if (pos == std::string_view::npos) return std::string(row);
        ++pos;
    }
    return std::string(row.substr(0, pos - 1));
}

std::string trial_key(const TrialSpec& spec, std::string_view layout_name) {
    return std::to_string(spec.participant) + "," + std::string(spec.condition) + "," +
           std::string(to_string(spec.robot)) + "," + std::string(layout_name);
}

RunMeta merge_shards(const std::vector<std::filesystem::path>& shards, std::ostream& out) {
    if (shards.empty()) throw InputError("merge: no shard files given");
    std::vector<RunMeta> metas;
    for (const auto& s : shards) metas.push_back(read_meta(s));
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
        if (header.empty()) header = csv.header;
        if (csv.header != header) throw InputError(name + ": its header differs from the other shards'");
        if (csv.torn || csv.rows.size() != m.end - m.begin)
            throw InputError(name + ": has " + std::to_string(csv.rows.size()) + " complete rows, expected " +
                             std::to_string(m.end - m.begin) + " (an interrupted shard: run it again with --resume)");
        for (const auto& row : csv.rows)
            if (!seen.insert(trial_key(row)).second)
                throw InputError(name + ": trial " + trial_key(row) + " appears twice");
    }
    if (expected_begin != first.total) throw InputError("merge: the shards do not cover every trial");
    out << header << '\n';
    for (const auto& csv : files)
        for (const auto& row : csv.rows) out << row << '\n';
    RunMeta merged = first;
    merged.shard = {1, 1};
    merged.begin = 0;
    merged.end = first.total;
    return merged;
}

std::string summary_table(const std::string& header, const std::vector<std::string>& rows,
                          const std::vector<NamedLayout>& layouts) {
    std::map<std::string, int> singles;
    for (const auto& l : layouts) {
        int s = 0;
        for (const auto& t : l.layout.tasks) s += is_joint(t) ? 0 : 1;
        singles[l.name] = s;
    }
    const auto names = split(header);
    auto column = [&](std::string_view name) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) throw InputError("summary: the CSV header has no column " + std::string(name));
        return static_cast<std::size_t>(it - names.begin());
    };
    const std::size_t c_robot = column("robot"), c_layout = column("layout"), c_status = column("status"),
                      c_time = column("completion_time"), c_single = column("robot_uncontested"),
                      c_contested = column("contested"), c_error = column("error_rate");
    struct Acc {
        int trials = 0, failed = 0;
        double sum = 0, sum2 = 0;
        long robot_single = 0, contested = 0, single_tasks = 0;
        double error_sum = 0;
        int error_n = 0;
    };
    std::map<std::string, Acc> acc;
    std::vector<std::string> order = {"fixed", "reactive", "oracle", "bayesian"};
    for (const auto& row : rows) {
        const auto f = split(row);
        if (f.size() != names.size()) continue;
        Acc& a = acc[std::string(f[c_robot])];
        ++a.trials;
        if (f[c_status] != "ok") {
            ++a.failed;
            continue;
        }
        const double t = std::stod(std::string(f[c_time]));
        a.sum += t;
        a.sum2 += t * t;
        a.robot_single += std::stol(std::string(f[c_single]));
        a.contested += std::stol(std::string(f[c_contested]));
        a.single_tasks += singles[std::string(f[c_layout])];
        if (!f[c_error].empty()) {
            a.error_sum += std::stod(std::string(f[c_error]));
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

}  // namespace hrc
