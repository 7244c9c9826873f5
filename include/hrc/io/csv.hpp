#pragma once
// One RFC 4180 CSV reader for every CSV file hrc reads (trajectories, trial
// rows for merge and resume, and later the choices of `hrc fit`): fields may
// be quoted, a quote inside a quoted field is doubled, quoted fields may hold
// commas and line breaks, records end in CRLF or LF, and a leading UTF-8 BOM
// is skipped. Files written by R's write.csv, pandas and spreadsheets read
// as they are. A small row-callback API: the caller sees one record at a
// time and decides what its fields mean.

#include "hrc/error.hpp"
#include <cstddef>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// One record as the callback sees it; valid only during the call.
struct CsvRecord {
    const std::vector<std::string>& fields;  // unquoted, unescaped
    std::size_t line;                        // 1-based physical line the record starts on
    std::string_view raw;                    // the record's bytes as in the file, without the line break
    bool terminated;                         // false: the last record of the text had no line break
};

struct CsvOptions {
    /// Records that are one empty field (blank lines) are not reported.
    bool skip_blank_lines = true;
    /// A quoted field still open at the end of the text is reported as an
    /// unterminated record instead of an error (a row cut off by a crash).
    bool allow_torn_end = false;
};

/// Calls `on_record` for every record of `text` in order, the header (if the
/// format has one) included. Throws InputError "SOURCE:LINE: what" on a quote
/// inside an unquoted field, text after a closing quote, or (without
/// allow_torn_end) an unterminated quoted field; exceptions from `on_record`
/// pass through. Returns the number of records reported.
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

/// A field as RFC 4180 writes it: quoted (quotes doubled) when it holds a
/// comma, a quote, CR or LF, or starts with a BOM; else unchanged.
std::string csv_quote(std::string_view field);

/// The whole contents of a file; throws InputError "PATH: cannot read (OS reason)".
std::string read_file_text(const std::filesystem::path& path, std::string_view what = "file");

}  // namespace hrc
