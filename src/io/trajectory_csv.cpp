// Trajectory and belief CSV files (docs/inference.md).

#include "hrc/io/trajectory_csv.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"
#include "hrc/text.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <vector>

namespace hrc {
namespace {

[[noreturn]] void reject(std::string_view source, long line, const std::string& what) {
    throw InputError(std::string(source) + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) return {};
    const auto last = s.find_last_not_of(" \t\r");
    return s.substr(first, last - first + 1);
}

}  // namespace

Trajectory parse_trajectory_csv(std::string_view text, std::string_view source) {
    static constexpr std::array<std::string_view, 3> names = {"t", "x", "y"};
    std::array<std::size_t, 3> column{};
    std::size_t n_fields = 0;
    bool have_header = false;
    Trajectory out;
    read_csv(text, source, [&](const CsvRecord& record) {
        const long line = static_cast<long>(record.line);
        std::vector<std::string_view> fields;
        for (const auto& f : record.fields) fields.push_back(trim(f));
        if (fields.size() == 1 && fields[0].empty()) return;  // a blank line (spaces only)
        if (!have_header) {
            for (std::size_t c = 0; c < names.size(); ++c) {
                std::size_t found = fields.size();
                for (std::size_t f = 0; f < fields.size(); ++f) {
                    if (fields[f] != names[c]) continue;
                    if (found != fields.size())
                        reject(source, line, "header has column " + double_quoted(names[c]) + " twice");
                    found = f;
                }
                if (found == fields.size())
                    reject(source, line,
                           "header " + quoted_excerpt(trim(record.raw)) + " has no column " + double_quoted(names[c]) +
                               " (expected t,x,y)");
                column[c] = found;
            }
            n_fields = fields.size();
            have_header = true;
            return;
        }
        if (fields.size() != n_fields)
            reject(source, line,
                   "expected " + std::to_string(n_fields) + " fields as in the header, got " +
                       std::to_string(fields.size()));
        std::array<double, 3> v{};
        for (std::size_t c = 0; c < names.size(); ++c) {
            std::string_view f = fields[column[c]];
            const std::string_view shown = f;
            if (f.starts_with('+')) f.remove_prefix(1);
            const auto res = std::from_chars(f.data(), f.data() + f.size(), v[c]);
            if (res.ec == std::errc::result_out_of_range && res.ptr == f.data() + f.size())
                v[c] = std::strtod(std::string(f).c_str(), nullptr);  // overflow: inf; underflow: 0 or subnormal
            else if (f.empty() || res.ec != std::errc() || res.ptr != f.data() + f.size())
                reject(source, line,
                       "column " + std::string(names[c]) + ": " + quoted_excerpt(shown) + " is not a number");
            if (!std::isfinite(v[c]))
                reject(source, line,
                       "column " + std::string(names[c]) + ": " + quoted_excerpt(shown) + " is not finite");
        }
        if (!out.empty() && v[0] < out.back().t)
            reject(
                source, line,
                "t = " + format_number(v[0]) + " is less than the previous row's t = " + format_number(out.back().t));
        out.push_back({v[0], Vec2(v[1], v[2])});
    });
    if (!have_header) reject(source, 0, "empty: expected a header t,x,y and at least one row");
    if (out.empty()) reject(source, 0, "no data rows after the header (expected at least one t,x,y row)");
    return out;
}

Trajectory parse_trajectory_csv(std::istream& in, std::string_view source) {
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) reject(source, 0, "read error");
    return parse_trajectory_csv(text.str(), source);
}

Trajectory read_trajectory_csv(const std::filesystem::path& path) {
    return parse_trajectory_csv(read_file_text(path, "trajectory file"), path.string());
}

void write_trajectory_csv(std::ostream& out, const Trajectory& trajectory) {
    out << "t,x,y\n";
    for (const auto& p : trajectory)
        out << format_number(p.t) << ',' << format_number(p.pos.x()) << ',' << format_number(p.pos.y()) << '\n';
}

void write_belief_csv(std::ostream& out, const Layout& layout, const Trajectory& trajectory, const BeliefTrace& trace) {
    if (trace.goals != static_cast<int>(layout.tasks.size()) || trace.steps() != trajectory.size())
        throw ParameterError("write_belief_csv: the trace has " + std::to_string(trace.goals) + " goals and " +
                             std::to_string(trace.steps()) + " steps, the layout " +
                             std::to_string(layout.tasks.size()) + " tasks and the trajectory " +
                             std::to_string(trajectory.size()) + " points");
    out << "step,t,x,y";
    for (const auto& task : layout.tasks) out << ',' << csv_quote(task.id);
    out << ",map\n";
    for (std::size_t k = 0; k < trace.steps(); ++k) {
        const auto& p = trajectory[k];
        out << k << ',' << format_number(p.t) << ',' << format_number(p.pos.x()) << ',' << format_number(p.pos.y());
        for (double prob : trace.row(k)) out << ',' << format_number(prob);
        const int map = trace.map[k];
        out << ',' << (map >= 0 ? csv_quote(layout.tasks[static_cast<std::size_t>(map)].id) : std::string()) << '\n';
    }
}

}  // namespace hrc
