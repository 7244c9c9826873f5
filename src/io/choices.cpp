// The choices CSV (docs/fitting.md): writer and validating reader.

#include "hrc/io/choices.hpp"

#include "hrc/error.hpp"
#include "hrc/text.hpp"
#include "hrc/io/trajectory_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <istream>
#include <iterator>
#include <limits>
#include <ostream>
#include <set>
#include <string_view>

namespace hrc {
namespace {

constexpr std::size_t n_columns = std::size(choices_columns);

/// A field as RFC 4180 needs it: quoted (with "" for ") when it holds a
/// comma, a quote, CR or LF, or starts or ends with a space (so that readers
/// which trim keep it).
std::string csv_field(std::string_view s) {
    const bool edge_space = !s.empty() && (s.front() == ' ' || s.back() == ' ');
    if (!edge_space && s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
    std::string out = "\"";
    for (char c : s) {
        if (c == '"') out += '"';
        out += c;
    }
    return out + "\"";
}

// ---------------------------------------------------------------------------
// RFC 4180 records. Kept local on purpose: the reader is small, and its error
// messages must name the line and the column of the culprit.

struct RawField {
    std::string text;
    long line = 0;  // where the field starts
};

struct RawRecord {
    long line = 0;
    std::vector<RawField> fields;
};

class CsvReader {
public:
    CsvReader(std::string text, std::string source) : text_(std::move(text)), source_(std::move(source)) {
        if (std::string_view(text_).starts_with("\xEF\xBB\xBF")) pos_ = 3;  // UTF-8 BOM
    }

    /// The next record; false at the end of the text.
    bool next(RawRecord& record) {
        record.fields.clear();
        if (pos_ >= text_.size()) return false;
        record.line = line_;
        for (;;) {
            RawField field;
            field.line = line_;
            const bool more = read_field(field, record.fields.size() + 1);
            record.fields.push_back(std::move(field));
            if (!more) return true;
        }
    }

    /// "SOURCE:LINE: column N (NAME): WHAT"; column is 1-based.
    [[noreturn]] void fail(long line, std::size_t column, const std::string& what, std::string_view name = {}) const {
        throw InputError(source_ + ":" + std::to_string(line) + ": column " + std::to_string(column) +
                         (name.empty() ? std::string() : " (" + std::string(name) + ")") + ": " + what);
    }

private:
    /// Reads one field into `field`; true when another field of the same record follows.
    bool read_field(RawField& field, std::size_t column) {
        if (pos_ < text_.size() && text_[pos_] == '"') {
            const long opened = line_;
            ++pos_;
            for (;;) {
                if (pos_ >= text_.size())
                    fail(opened, column, "a quoted field opened on this line is not closed before the end of the file");
                const char c = text_[pos_++];
                if (c == '"') {
                    if (pos_ < text_.size() && text_[pos_] == '"') {
                        field.text += '"';
                        ++pos_;
                        continue;
                    }
                    break;
                }
                if (c == '\n') ++line_;
                field.text += c;
            }
            if (pos_ >= text_.size()) return false;
            const char c = text_[pos_];
            if (c == ',') {
                ++pos_;
                return true;
            }
            if (end_of_line()) return false;
            fail(line_, column,
                 "unexpected " + double_quoted(std::string(1, c)) +
                     " after a closing quote (a quote inside a quoted field is written \"\")");
        }
        for (;;) {
            if (pos_ >= text_.size()) return false;
            const char c = text_[pos_];
            if (c == ',') {
                ++pos_;
                return true;
            }
            if (end_of_line()) return false;
            if (c == '"')
                fail(line_, column,
                     "a quote inside an unquoted field (RFC 4180: quote the whole field and double the quote)");
            field.text += c;
            ++pos_;
        }
    }

    /// Consumes LF or CRLF at the current position; a lone CR is an error.
    bool end_of_line() {
        if (text_[pos_] == '\n') {
            ++pos_;
            ++line_;
            return true;
        }
        if (text_[pos_] == '\r') {
            if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') {
                pos_ += 2;
                ++line_;
                return true;
            }
            throw InputError(source_ + ":" + std::to_string(line_) +
                             ": a carriage return that is not followed by a line feed (line ends are LF or CRLF)");
        }
        return false;
    }

    std::string text_;
    std::string source_;
    std::size_t pos_ = 0;
    long line_ = 1;
};

// ---------------------------------------------------------------------------
// Field validation.

class RowParser {
public:
    RowParser(const CsvReader& reader, const RawRecord& record) : reader_(reader), record_(record) {}

    [[noreturn]] void fail(std::size_t column, const std::string& what) const {
        reader_.fail(record_.fields[column].line, column + 1, what, choices_columns[column]);
    }
    const std::string& text(std::size_t column) const { return record_.fields[column].text; }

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
    const CsvReader& reader_;
    const RawRecord& record_;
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

ChoiceRecord parse_row(const CsvReader& reader, const RawRecord& record) {
    const RowParser p(reader, record);
    ChoiceRecord r;
    r.line = record.line;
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
    CsvReader reader(std::move(text), source_name);
    RawRecord record;
    std::string expected;
    for (std::size_t c = 0; c < n_columns; ++c) {
        if (c) expected += ',';
        expected += choices_columns[c];
    }

    const auto blank = [](const RawRecord& r) { return r.fields.size() == 1 && r.fields[0].text.empty(); };
    bool have_header = false;
    std::vector<ChoiceRecord> out;
    while (reader.next(record)) {
        if (blank(record)) continue;
        if (!have_header) {
            for (std::size_t c = 0; c < std::max(record.fields.size(), n_columns); ++c) {
                const std::string got = c < record.fields.size() ? record.fields[c].text : std::string();
                if (c >= n_columns || got != choices_columns[c])
                    reader.fail(record.line, c + 1,
                                "the header has " +
                                    (c < record.fields.size() ? double_quoted(got) : std::string("nothing")) +
                                    " where " +
                                    (c < n_columns ? double_quoted(choices_columns[c]) : std::string("the line ends")) +
                                    " belongs; expected exactly " + expected);
            }
            have_header = true;
            continue;
        }
        if (record.fields.size() != n_columns)
            reader.fail(record.line, std::min(record.fields.size(), n_columns) + 1,
                        "expected " + std::to_string(n_columns) + " fields as in the header, got " +
                            std::to_string(record.fields.size()));
        out.push_back(parse_row(reader, record));
    }
    if (!have_header) throw InputError(source_name + ": empty: expected the header " + expected);
    return out;
}

}  // namespace hrc
