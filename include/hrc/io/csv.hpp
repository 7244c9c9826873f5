#pragma once
// One RFC 4180 CSV reader for every CSV file hrc reads (trajectories, trial
// rows for merge and resume, the choices of `hrc fit`): fields may
// be quoted, a quote inside a quoted field is doubled, quoted fields may hold
// commas and line breaks, records end in CRLF or LF, and a leading UTF-8 BOM
// is skipped. Files written by R's write.csv, pandas and spreadsheets read
// as they are. A small row-callback API: the caller sees one record at a
// time and decides what its fields mean. The one quoting rule for writing
// (csv_quote) is here too.

#include "hrc/error.hpp"
#include <cstddef>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hrc {

/// One record as the callback sees it; valid only during the call.
struct CsvRecord {
    const std::vector<std::string>& fields;  // unquoted, unescaped
    std::size_t line;                        // 1-based physical line the record starts on
    std::string_view raw;                    // the record's bytes as in the file, without the line break
    bool terminated;                         // false: the last record of the text had no line break
    const std::vector<std::size_t>& field_lines;  // per field: the 1-based line it starts on
};

struct CsvOptions {
    /// Records that are one empty field (blank lines) are not reported.
    bool skip_blank_lines = true;
    /// A quoted field still open at the end of the text is reported as an
    /// unterminated record instead of an error (a row cut off by a crash).
    bool allow_torn_end = false;
    /// A carriage return outside quotes that no line feed follows is an error
    /// (CsvSyntaxError::Kind::lone_carriage_return) instead of text of its
    /// field (or, as the text's last byte, the end of the last record).
    bool strict_line_ends = false;
};

/// What read_csv throws for text that is not RFC 4180: an InputError whose
/// message is "SOURCE:LINE: what", carrying the culprit's place so that a
/// reader can word its own message (the choices CSV names the column).
class CsvSyntaxError : public InputError {
public:
    enum class Kind {
        quote_in_unquoted_field,   ///< `text`: the field up to and without the quote
        text_after_closing_quote,  ///< `text`: what follows the quote, at most 20 bytes, up to the line's end
        unclosed_quote,            ///< `line`: the line the quoted field opens on
        lone_carriage_return,      ///< only with CsvOptions::strict_line_ends
    };
    CsvSyntaxError(const std::string& message, Kind k, std::size_t at_line, std::size_t at_column, std::string t)
        : InputError(message), kind(k), line(at_line), column(at_column), text(std::move(t)) {}
    Kind kind;
    std::size_t line;    ///< 1-based
    std::size_t column;  ///< 1-based number of the field in its record
    std::string text;
};

/// Calls `on_record` for every record of `text` in order, the header (if the
/// format has one) included. Throws CsvSyntaxError "SOURCE:LINE: what" on a
/// quote inside an unquoted field, text after a closing quote, (without
/// allow_torn_end) an unterminated quoted field, or (with strict_line_ends) a
/// lone carriage return; exceptions from `on_record` pass through. Returns
/// the number of records reported.
std::size_t read_csv(std::string_view text, std::string_view source,
                     const std::function<void(const CsvRecord&)>& on_record, const CsvOptions& options = {});

/// The same for a whole stream or file (read fully first). read_csv_file
/// throws InputError with the OS's reason when the file cannot be read.
std::size_t read_csv(std::istream& in, std::string_view source, const std::function<void(const CsvRecord&)>& on_record,
                     const CsvOptions& options = {});
std::size_t read_csv_file(const std::filesystem::path& path, const std::function<void(const CsvRecord&)>& on_record,
                          const CsvOptions& options = {});

/// The fields of one record given as text (no line break inside unquoted
/// text); throws InputError naming `source` as read_csv does.
std::vector<std::string> split_csv_record(std::string_view record, std::string_view source = "CSV");

/// "SOURCE:LINE: column N (NAME): what", or without " (NAME)" when `name` is
/// empty: the message of a reader that names the field of the culprit.
InputError csv_field_error(std::string_view source, std::size_t line, std::size_t column, std::string_view name,
                           const std::string& what);

/// Which fields csv_quote quotes beyond those RFC 4180 requires (a comma, a
/// quote, CR or LF). Two rules because two formats shipped with different
/// ones and each file's bytes stay as they were: they differ only for a field
/// that starts with a UTF-8 BOM (quoted by `bom`) or starts or ends with a
/// space (quoted by `edge_spaces`).
enum class CsvQuoting {
    bom,          ///< also a field that starts with a BOM, which a reader could take for the file's (trial and trajectory CSV)
    edge_spaces,  ///< also a field that starts or ends with a space, for readers that trim (choices CSV)
};

/// A field as RFC 4180 writes it: between quotes (quotes doubled) when it
/// holds a comma, a quote, CR or LF, or `quoting` says so; else unchanged.
std::string csv_quote(std::string_view field, CsvQuoting quoting = CsvQuoting::bom);

/// The whole contents of a file; throws InputError "PATH: cannot read (OS reason)".
std::string read_file_text(const std::filesystem::path& path, std::string_view what = "file");

}  // namespace hrc
