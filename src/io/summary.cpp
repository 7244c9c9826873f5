// The summary of a run that hrc experiment prints at its end.

#include "hrc/io/summary.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

namespace hrc {

SummaryRow summary_row(const TrialRow& row) {
    const TrialResult& r = row.result;
    SummaryRow s;
    s.robot = row.robot.empty() ? std::string(to_string(row.spec.robot)) : row.robot;  // as csv_row writes it
    s.ok = r.status == TrialStatus::ok;
    s.completion_time = r.completion_time;
    s.robot_uncontested = robot_uncontested(r);
    s.contested = r.contested;
    s.single_tasks = r.single_tasks;
    s.error_rate = r.error_rate;
    s.error_rate_belief = r.error_rate_belief;
    return s;
}

std::vector<SummaryRow> summary_rows(const std::string& header, const std::vector<std::string>& rows) {
    // Columns by name from the file's own header (checked against csv_header
    // on resume), so a reordered or extended header still reads the right ones.
    const auto names = split_csv_record(header, "trial header");
    // A column's index; names.size() when the header lacks it.
    auto find_column = [&](std::string_view name) {
        return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
    };
    auto column = [&](std::string_view name) {
        const std::size_t c = find_column(name);
        if (c == names.size()) throw InputError("summary: the CSV header has no column " + std::string(name));
        return c;
    };
    const std::size_t c_robot = column("robot"), c_status = column("status"), c_time = column("completion_time"),
                      c_single = column("robot_uncontested"), c_contested = column("contested"),
                      c_singles = column("single_tasks"), c_error = column("error_rate");
    const std::size_t c_belief = find_column("error_rate_belief");  // a file of an hrc before it has none
    // Rows come from this hrc (fresh or checked on resume); a field that is
    // not a number counts as 0 rather than aborting the summary.
    const auto num = [](const std::string& s) { return std::strtod(s.c_str(), nullptr); };
    const auto count = [](const std::string& s) {  // an integer column; not a number: 0
        long v = 0;
        std::from_chars(s.data(), s.data() + s.size(), v);
        return std::clamp(v, -1000000000L, 1000000000L);  // sums of them cannot overflow
    };
    std::vector<SummaryRow> out;
    out.reserve(rows.size());
    for (const auto& row : rows) {
        const auto f = split_csv_record(row, "trial row");
        if (f.size() != names.size()) continue;
        SummaryRow s;
        s.robot = f[c_robot];
        s.ok = f[c_status] == "ok";
        s.completion_time = num(f[c_time]);
        s.robot_uncontested = count(f[c_single]);
        s.contested = count(f[c_contested]);
        s.single_tasks = count(f[c_singles]);
        if (!f[c_error].empty()) s.error_rate = num(f[c_error]);
        if (c_belief < f.size() && !f[c_belief].empty()) s.error_rate_belief = num(f[c_belief]);
        out.push_back(std::move(s));
    }
    return out;
}

std::string summary_table(const std::vector<SummaryRow>& rows) {
    struct Acc {
        int trials = 0, failed = 0;
        double sum = 0, sum2 = 0;
        long robot_single = 0, contested = 0, single_tasks = 0;
        double error_sum = 0, belief_sum = 0;
        int error_n = 0, belief_n = 0;
    };
    std::map<std::string, Acc> acc;
    std::vector<std::string> order = {"fixed", "reactive", "oracle", "bayesian"};
    for (const SummaryRow& r : rows) {
        Acc& a = acc[r.robot];
        ++a.trials;
        if (!r.ok) {
            ++a.failed;
            continue;
        }
        const double t = r.completion_time;
        a.sum += t;
        a.sum2 += t * t;
        a.robot_single += r.robot_uncontested;
        a.contested += r.contested;
        a.single_tasks += r.single_tasks;
        if (r.error_rate) {
            a.error_sum += *r.error_rate;
            ++a.error_n;
        }
        if (r.error_rate_belief) {
            a.belief_sum += *r.error_rate_belief;
            ++a.belief_n;
        }
    }
    std::ostringstream out;
    char line[256];
    std::snprintf(line, sizeof line, "%-9s %7s %7s %22s %13s %11s %10s %12s\n", "robot", "trials", "failed",
                  "completion [s] (95% CI)", "robot single*", "competition", "error rate", "belief err**");
    out << line;
    for (const auto& name : order) {
        const auto it = acc.find(name);
        if (it == acc.end()) continue;
        const Acc& a = it->second;
        const int n = a.trials - a.failed;
        const double mean = n > 0 ? a.sum / n : NAN;
        const double var = n > 1 ? (a.sum2 - n * mean * mean) / (n - 1) : 0.0;
        const double half = n > 1 ? 1.96 * std::sqrt(std::max(var, 0.0) / n) : 0.0;
        char ci[64], err[32], belief[32];
        std::snprintf(ci, sizeof ci, "%.3f +/- %.3f", mean, half);
        const auto percent = [](char* text, std::size_t size, double sum, int count) {
            if (count > 0)
                std::snprintf(text, size, "%.1f%%", 100.0 * sum / count);
            else
                std::snprintf(text, size, "-");
        };
        percent(err, sizeof err, a.error_sum, a.error_n);
        percent(belief, sizeof belief, a.belief_sum, a.belief_n);
        std::snprintf(line, sizeof line, "%-9s %7d %7d %22s %13.3f %10.1f%% %10s %12s\n", name.c_str(), a.trials,
                      a.failed, ci, n > 0 ? static_cast<double>(a.robot_single) / n : 0.0,
                      a.single_tasks > 0 ? 100.0 * static_cast<double>(a.contested) / static_cast<double>(a.single_tasks) : 0.0,
                      err, belief);
        out << line;
    }
    out << "* one-agent tasks per trial the robot completed while the human was not moving toward them "
           "(docs/model.md §7.1)\n"
           "** the error rate read as the steps at which the target's posterior probability was below 0.5 (§7.1)\n";
    return out.str();
}

std::string summary_table(const std::string& header, const std::vector<std::string>& rows) {
    return summary_table(summary_rows(header, rows));
}

}  // namespace hrc
