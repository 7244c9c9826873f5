// The RFC 4180 CSV reader (hrc/io/csv.hpp).

#include "hrc/io/csv.hpp"

#include "hrc/error.hpp"

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <istream>
#include <sstream>

namespace hrc {
namespace {

[[noreturn]] void fail(std::string_view source, std::size_t line, std::size_t column, CsvSyntaxError::Kind kind,
                       const std::string& what, std::string text = {}) {
    throw CsvSyntaxError(std::string(source) + ":" + std::to_string(line) + ": " + what, kind, line, column,
                         std::move(text));
}

}  // namespace

std::size_t read_csv(std::string_view text, std::string_view source,
                     const std::function<void(const CsvRecord&)>& on_record, const CsvOptions& options) {
    using Kind = CsvSyntaxError::Kind;
    const std::size_t n = text.size();
    std::size_t pos = 0, line = 1, count = 0;
    if (text.starts_with("\xEF\xBB\xBF")) pos = 3;  // UTF-8 BOM (Excel, some R exports)
    std::vector<std::string> fields;
    std::vector<std::size_t> field_lines;
    std::string field;
    // A CR at `pos` that ends no line: an error with strict_line_ends.
    const auto check_lone_cr = [&] {
        if (options.strict_line_ends && pos < n && text[pos] == '\r' && !(pos + 1 < n && text[pos + 1] == '\n'))
            fail(source, line, fields.size() + 1, Kind::lone_carriage_return,
                 "a carriage return that is not followed by a line feed (line ends are LF or CRLF)");
    };
    while (pos < n) {
        const std::size_t start = pos, start_line = line;
        fields.clear();
        field_lines.clear();
        std::size_t end = n;  // end of the record's bytes (before its line break)
        bool terminated = false;
        for (;;) {  // one field per pass
            field.clear();
            field_lines.push_back(line);
            if (text[pos] == '"') {
                const std::size_t open_line = line;
                ++pos;
                bool closed = false;
                while (pos < n) {
                    const char c = text[pos];
                    if (c == '"') {
                        if (pos + 1 < n && text[pos + 1] == '"') {  // an escaped quote
                            field += '"';
                            pos += 2;
                            continue;
                        }
                        ++pos;
                        closed = true;
                        break;
                    }
                    if (c == '\n') ++line;
                    field += c;
                    ++pos;
                }
                if (!closed) {
                    if (!options.allow_torn_end)
                        fail(source, open_line, fields.size() + 1, Kind::unclosed_quote,
                             "a quoted field is not closed (a '\"' is missing) before the end");
                    fields.push_back(std::move(field));
                    end = n;
                    break;
                }
                // After the closing quote: a separator, a line break or the end.
                check_lone_cr();
                if (pos < n && text[pos] != ',' && text[pos] != '\n' &&
                    !(text[pos] == '\r' && pos + 1 < n && text[pos + 1] == '\n') &&
                    !(text[pos] == '\r' && pos + 1 == n)) {
                    const std::string_view after =
                        text.substr(pos, std::min<std::size_t>(20, text.find_first_of("\r\n", pos) - pos));
                    fail(source, line, fields.size() + 1, Kind::text_after_closing_quote,
                         "text " + quoted_excerpt(after) +
                             " after a closing quote (a quoted field must end at a comma or the line's end)",
                         std::string(after));
                }
            } else {
                while (pos < n) {
                    const char c = text[pos];
                    if (c == ',' || c == '\n') break;
                    check_lone_cr();
                    if (c == '\r' && (pos + 1 == n || text[pos + 1] == '\n')) break;
                    if (c == '"')
                        fail(source, line, fields.size() + 1, Kind::quote_in_unquoted_field,
                             "a quote inside the unquoted field " + quoted_excerpt(field + '"') +
                                 " (quote the whole field and double the quote: RFC 4180)",
                             field);
                    field += c;
                    ++pos;
                }
            }
            fields.push_back(std::move(field));
            if (pos < n && text[pos] == ',') {
                ++pos;
                if (pos == n) {  // "a,b," at the very end: a last empty field
                    fields.emplace_back();
                    field_lines.push_back(line);
                    end = n;
                    break;
                }
                continue;
            }
            end = pos;
            if (pos < n && text[pos] == '\r') ++pos;
            if (pos < n && text[pos] == '\n') {
                ++pos;
                ++line;
                terminated = true;
            }
            break;
        }
        const std::string_view raw = text.substr(start, end - start);
        if (options.skip_blank_lines && fields.size() == 1 && fields[0].empty() && raw.empty()) continue;
        on_record(CsvRecord{fields, start_line, raw, terminated, field_lines});
        ++count;
    }
    return count;
}

std::size_t read_csv(std::istream& in, std::string_view source, const std::function<void(const CsvRecord&)>& on_record,
                     const CsvOptions& options) {
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw InputError(std::string(source) + ": read error");
    return read_csv(text.str(), source, on_record, options);
}

std::string read_file_text(const std::filesystem::path& path, std::string_view what) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw InputError(path.string() + ": is a directory, not a " + std::string(what));
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open the " + std::string(what) + " (" + os_reason() + ")");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw InputError(path.string() + ": cannot read the " + std::string(what) + " (" + os_reason() + ")");
    return text.str();
}

std::size_t read_csv_file(const std::filesystem::path& path, const std::function<void(const CsvRecord&)>& on_record,
                          const CsvOptions& options) {
    return read_csv(read_file_text(path, "CSV file"), path.string(), on_record, options);
}

std::vector<std::string> split_csv_record(std::string_view record, std::string_view source) {
    std::vector<std::string> out;
    CsvOptions options;
    options.skip_blank_lines = false;
    std::size_t records = 0;
    read_csv(
        record, source,
        [&](const CsvRecord& r) {
            if (++records == 1) out = r.fields;
        },
        options);
    if (records > 1) throw InputError(std::string(source) + ": one record expected, found a line break");
    if (records == 0) out.emplace_back();
    return out;
}

InputError csv_field_error(std::string_view source, std::size_t line, std::size_t column, std::string_view name,
                           const std::string& what) {
    return InputError(std::string(source) + ":" + std::to_string(line) + ": column " + std::to_string(column) +
                      (name.empty() ? std::string() : " (" + std::string(name) + ")") + ": " + what);
}

std::string csv_quote(std::string_view field, CsvQuoting quoting) {
    const bool extra = quoting == CsvQuoting::bom
                           ? field.starts_with("\xEF\xBB\xBF")
                           : !field.empty() && (field.front() == ' ' || field.back() == ' ');
    if (!extra && field.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(field);
    std::string out = "\"";
    for (char c : field) {
        if (c == '"') out += '"';
        out += c;
    }
    return out + "\"";
}

}  // namespace hrc
