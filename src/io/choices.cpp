// The choices CSV (docs/fitting.md): writer and validating reader.

#include "hrc/io/choices.hpp"

#include "hrc/error.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/io/trajectory_csv.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <iterator>
#include <limits>
#include <ostream>
#include <set>
#include <string_view>

namespace hrc {
namespace {

constexpr std::size_t n_columns = std::size(choices_columns);

/// A choices cell: csv_quote with edge spaces quoted, so that readers which trim keep them.
std::string csv_field(std::string_view s) { return csv_quote(s, CsvQuoting::edge_spaces); }

/// The choices CSV's wording of the reader's syntax errors, which names the
/// column (tests/test_choices.cpp and tests/cli/fit.sh check these texts).
InputError syntax_error(const CsvSyntaxError& e, std::string_view source) {
    using Kind = CsvSyntaxError::Kind;
    const auto at = [&](const std::string& what) { return csv_field_error(source, e.line, e.column, {}, what); };
    switch (e.kind) {
        case Kind::quote_in_unquoted_field:
            return at("a quote inside an unquoted field (RFC 4180: quote the whole field and double the quote)");
        case Kind::text_after_closing_quote:
            return at("unexpected " + double_quoted(e.text.substr(0, 1)) +
                      " after a closing quote (a quote inside a quoted field is written \"\")");
        case Kind::unclosed_quote:
            return at("a quoted field opened on this line is not closed before the end of the file");
        case Kind::lone_carriage_return: break;
    }
    return InputError(e.what());  // worded as the reader words it
}

// ---------------------------------------------------------------------------
// Field validation.

class RowParser {
public:
    RowParser(std::string_view source, const CsvRecord& record) : source_(source), record_(record) {}

    [[noreturn]] void fail(std::size_t column, const std::string& what) const {
        throw csv_field_error(source_, record_.field_lines[column], column + 1, choices_columns[column], what);
    }
    const std::string& text(std::size_t column) const { return record_.fields[column]; }

    long long integer(std::size_t column, long long lo, long long hi) const {
        const std::string& s = text(column);
        long long v = 0;
        const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size() || v < lo || v > hi)
            fail(column,
                 double_quoted(s) + " is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return v;
    }

    std::uint64_t unsigned_integer(std::size_t column) const {
        const std::string& s = text(column);
        std::uint64_t v = 0;
        const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size())
            fail(column, double_quoted(s) + " is not an unsigned 64-bit integer");
        return v;
    }

    double number(std::size_t column) const {
        const std::string& s = text(column);
        std::string_view f = s;
        if (f.starts_with('+')) f.remove_prefix(1);
        double v = 0;
        const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
        if (res.ec == std::errc::result_out_of_range && res.ptr == f.data() + f.size())
            v = std::strtod(std::string(f).c_str(), nullptr);  // overflow: inf (rejected below); underflow: tiny
        else if (f.empty() || res.ec != std::errc() || res.ptr != f.data() + f.size())
            fail(column, double_quoted(s) + " is not a number");
        if (!std::isfinite(v)) fail(column, double_quoted(s) + " is not finite");
        return v;
    }

    const std::string& non_empty(std::size_t column) const {
        if (text(column).empty()) fail(column, "is empty");
        return text(column);
    }

private:
    std::string_view source_;
    const CsvRecord& record_;
};

enum Column : std::size_t {
    c_participant,
    c_condition,
    c_robot,
    c_layout,
    c_seed,
    c_decision,
    c_t,
    c_human_x,
    c_human_y,
    c_remaining,
    c_robot_target,
    c_visible,
    c_chosen
};

ChoiceRecord parse_row(std::string_view source, const CsvRecord& record) {
    const RowParser p(source, record);
    ChoiceRecord r;
    r.line = static_cast<long>(record.line);
    r.participant =
        static_cast<int>(p.integer(c_participant, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
    r.condition = p.text(c_condition);
    r.robot = p.non_empty(c_robot);
    r.layout = p.non_empty(c_layout);
    r.seed = p.unsigned_integer(c_seed);
    r.decision = static_cast<int>(p.integer(c_decision, 0, std::numeric_limits<int>::max()));
    r.t = p.number(c_t);
    if (r.t < 0) p.fail(c_t, double_quoted(p.text(c_t)) + " is negative");
    r.human = Eigen::Vector2d(p.number(c_human_x), p.number(c_human_y));

    const std::string& remaining = p.non_empty(c_remaining);
    std::set<std::string_view> seen;
    for (std::size_t start = 0;;) {
        const auto semi = remaining.find(';', start);
        const std::string id = remaining.substr(start, semi == std::string::npos ? std::string::npos : semi - start);
        if (id.empty()) p.fail(c_remaining, double_quoted(remaining) + " has an empty task id (ids are joined by ';')");
        r.remaining.push_back(id);
        if (semi == std::string::npos) break;
        start = semi + 1;
    }
    for (const auto& id : r.remaining)
        if (!seen.insert(id).second)
            p.fail(c_remaining, double_quoted(remaining) + " lists task " + double_quoted(id) + " twice");

    r.robot_target = p.text(c_robot_target);
    const std::string& visible = p.text(c_visible);
    if (visible != "0" && visible != "1") p.fail(c_visible, double_quoted(visible) + " is not 0 or 1");
    r.robot_target_visible = visible == "1";
    if (r.robot_target_visible && r.robot_target.empty())
        p.fail(c_visible, "is 1 but robot_target is empty (a robot without a target has nothing to see)");

    r.chosen = p.non_empty(c_chosen);
    if (!seen.count(r.chosen))
        p.fail(c_chosen, double_quoted(r.chosen) + " is not one of the remaining tasks " + double_quoted(remaining));
    return r;
}

}  // namespace

void write_choices_header(std::ostream& out) {
    for (std::size_t c = 0; c < n_columns; ++c) out << (c ? "," : "") << choices_columns[c];
    out << '\n';
}

void write_choice_row(std::ostream& out, const ChoiceRecord& r) {
    const auto bad = [&](const std::string& what) {
        return InputError("choices row (participant " + std::to_string(r.participant) + ", layout " +
                          double_quoted(r.layout) + ", decision " + std::to_string(r.decision) + "): " + what);
    };
    if (!std::isfinite(r.t) || !std::isfinite(r.human.x()) || !std::isfinite(r.human.y()))
        throw bad("t and the human's position must be finite");
    if (r.remaining.empty()) throw bad("no remaining task (a decision chooses among at least one)");
    std::string remaining;
    for (const auto& id : r.remaining) {
        if (id.empty() || id.find(';') != std::string::npos)
            throw bad("task id " + double_quoted(id) + " is empty or contains ';', which joins the remaining ids");
        if (!remaining.empty()) remaining += ';';
        remaining += id;
    }
    out << r.participant << ',' << csv_field(r.condition) << ',' << csv_field(r.robot) << ',' << csv_field(r.layout)
        << ',' << r.seed << ',' << r.decision << ',' << format_number(r.t) << ',' << format_number(r.human.x()) << ','
        << format_number(r.human.y()) << ',' << csv_field(remaining) << ',' << csv_field(r.robot_target) << ','
        << (r.robot_target_visible ? '1' : '0') << ',' << csv_field(r.chosen) << '\n';
}

std::vector<ChoiceRecord> read_choices(std::istream& in, const std::string& source_name) {
    std::string text(std::istreambuf_iterator<char>(in), {});
    if (in.bad()) throw InputError(source_name + ": read error");
    std::string expected;
    for (std::size_t c = 0; c < n_columns; ++c) {
        if (c) expected += ',';
        expected += choices_columns[c];
    }

    const auto fail = [&](std::size_t line, std::size_t column, const std::string& what) {
        return csv_field_error(source_name, line, column, {}, what);
    };
    bool have_header = false;
    std::size_t width = n_columns;  // + 1 with hrc study export's response_ms
    std::vector<ChoiceRecord> out;
    CsvOptions options;
    options.skip_blank_lines = false;  // below: a record of one empty field is blank, quoted ("") or not
    options.strict_line_ends = true;
    const auto on_record = [&](const CsvRecord& record) {
        const auto& fields = record.fields;
        if (fields.size() == 1 && fields[0].empty()) return;
        if (!have_header) {
            // hrc study export adds the page's response time of each decision: read, checked, not used.
            if (fields.size() == n_columns + 1 && fields.back() == choices_response_column) width = n_columns + 1;
            for (std::size_t c = 0; c < std::max(fields.size(), width); ++c) {
                if (c == n_columns && width > n_columns) continue;
                const std::string got = c < fields.size() ? fields[c] : std::string();
                if (c >= n_columns || got != choices_columns[c])
                    throw fail(record.line, c + 1,
                               "the header has " + (c < fields.size() ? double_quoted(got) : std::string("nothing")) +
                                   " where " +
                                   (c < n_columns ? double_quoted(choices_columns[c]) : std::string("the line ends")) +
                                   " belongs; expected exactly " + expected);
            }
            have_header = true;
            return;
        }
        if (fields.size() != width)
            throw fail(record.line, std::min(fields.size(), width) + 1,
                       "expected " + std::to_string(width) + " fields as in the header, got " +
                           std::to_string(fields.size()));
        if (width > n_columns && !fields.back().empty()) {
            const std::string& v = fields.back();
            double ms = -1;
            const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), ms);
            if (ec != std::errc() || ptr != v.data() + v.size() || !(ms >= 0) || !std::isfinite(ms))
                throw csv_field_error(source_name, record.field_lines[n_columns], n_columns + 1,
                                      choices_response_column,
                                      double_quoted(v) + " is not a number of milliseconds >= 0 (or empty)");
        }
        out.push_back(parse_row(source_name, record));
    };
    try {
        read_csv(text, source_name, on_record, options);
    } catch (const CsvSyntaxError& e) {
        throw syntax_error(e, source_name);
    }
    if (!have_header) throw InputError(source_name + ": empty: expected the header " + expected);
    return out;
}

std::vector<ChoiceRecord> read_choices_file(const std::filesystem::path& path) {
    const std::string source = path.string();
    std::ifstream in(path, std::ios::binary);
    if (!in || std::filesystem::is_directory(path)) throw InputError(source + ": cannot open the choices file");
    std::vector<ChoiceRecord> records = read_choices(in, source);
    if (records.empty()) throw InputError(source + ": no decisions after the header");
    return records;
}

std::vector<Layout> load_choice_layouts(const std::filesystem::path& dir) {
    std::vector<Layout> layouts;
    for (auto& named : load_layout_dir(dir)) {
        named.layout.name = named.name;
        layouts.push_back(std::move(named.layout));
    }
    return layouts;
}

}  // namespace hrc
