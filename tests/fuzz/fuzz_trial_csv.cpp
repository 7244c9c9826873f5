// Fuzz harness: the experiment-row reader of hrc merge and --resume
// (parse_trial_csv, trial_key, check_trial_header, summary_table) and the RFC
// 4180 reader below it (hrc/io/csv.hpp): every record re-quoted with csv_quote
// reads back as the same fields, and every accepted row splits into the
// header's field count.

#include "harness.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/merge.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/summary.hpp"
#include "hrc/io/trial_files.hpp"
#include "hrc/io/trial_csv.hpp"

#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using hrc::fuzz::require;
    const std::string_view text = hrc::fuzz::as_text(data, size);

    // The generic reader: quoting round-trip of every record.
    try {
        hrc::CsvOptions options;
        options.allow_torn_end = true;
        hrc::read_csv(
            text, "fuzz",
            [](const hrc::CsvRecord& r) {
                std::string line;
                for (std::size_t i = 0; i < r.fields.size(); ++i) {
                    if (i > 0) line += ',';
                    line += hrc::csv_quote(r.fields[i]);
                }
                const std::vector<std::string> again = hrc::split_csv_record(line, "round-trip");
                require(again == r.fields, "csv_quote -> split_csv_record changes the fields");
            },
            options);
    } catch (const hrc::Error&) {
    }

    hrc::TrialCsv csv;
    try {
        csv = hrc::parse_trial_csv(text, "fuzz");
    } catch (const hrc::Error&) {
        return 0;
    }
    const std::size_t columns = hrc::split_csv_record(csv.header, "header").size();
    require(csv.rows.size() == csv.lines.size(), "rows and lines differ in number");
    for (const auto& row : csv.rows) {
        require(hrc::split_csv_record(row, "row").size() == columns, "a kept row has another field count");
        (void)hrc::trial_key(row);
    }
    try {
        hrc::check_trial_header(csv.header, hrc::csv_header(false), "fuzz");
    } catch (const hrc::Error&) {
        return 0;  // merge and resume stop here
    }
    (void)hrc::summary_table(csv.header, csv.rows);
    return 0;
}
