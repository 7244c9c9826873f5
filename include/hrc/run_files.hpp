#pragma once
// The files of an experiment run: the trial CSV, the settings stored beside it
// (FILE.csv.meta.json), resuming an interrupted run and merging shards.
// Everything here keeps the promise that a finished run's CSV is byte-identical
// whatever the thread count, the sharding and the interruptions were.

#include "hrc/experiment.hpp"
#include "hrc/text.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// FNV-1a over the data rows of a trial CSV, each followed by '\n'.
struct RowsHash {
    std::uint64_t value = fnv1a_offset;
    void add(std::string_view row);
    std::string hex() const;  // 16 lowercase hex digits
};

/// What is stored beside a trial CSV.
struct RunMeta {
    std::string settings;  // JSON text of the settings (settings_json); equal for all shards of a run
    Shard shard;
    std::size_t begin = 0, end = 0;  // the shard's trials [begin, end) of
    std::size_t total = 0;           // all trials of the run
    bool timings = false;
    /// A checkpoint of the CSV: its first `rows` data rows, in file order,
    /// hash to `rows_fnv1a` (RowsHash). Updated as rows are written, so that
    /// --resume detects a row changed after it was written.
    std::size_t rows = 0;
    std::string rows_fnv1a = RowsHash{}.hex();
};

/// The settings that decide a run's rows, as canonical JSON text: design,
/// participants, seed, allocator, models, and every layout's name and content hash.
std::string settings_json(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts);

/// The first setting where two settings_json texts differ, as
/// "seed: 5 in the file, 6 now" ("" when they are equal).
std::string settings_difference(std::string_view file, std::string_view now);

std::filesystem::path meta_path(const std::filesystem::path& csv);
/// Writes FILE.meta.json atomically (a temporary file renamed over it);
/// throws InputError with the OS's reason.
void write_meta(const std::filesystem::path& csv, const RunMeta& meta);
RunMeta read_meta(const std::filesystem::path& csv);  // throws InputError naming the file
/// Parses the text of a .meta.json; throws InputError naming `source`.
RunMeta parse_meta(std::string_view text, std::string_view source);

/// A trial CSV's header and its complete rows, as they are in the file
/// (RFC 4180, read by hrc/csv.hpp; CRLF and a BOM are dropped). A torn last
/// row, one without its line break, is left out and reported in `torn`.
struct TrialCsv {
    std::string header;
    std::vector<std::string> rows;
    std::vector<std::size_t> lines;  // the line each row starts on
    bool torn = false;
};
/// Throws InputError "SOURCE:LINE: ..." for malformed CSV or a row whose
/// field count differs from the header's.
TrialCsv parse_trial_csv(std::string_view text, std::string_view source);
TrialCsv read_trial_csv(const std::filesystem::path& path);

/// Throws InputError naming `source` when `header` is not `expected`, with
/// what differs (an older hrc's file has no single_tasks column).
void check_trial_header(std::string_view header, std::string_view expected, std::string_view source);

/// The fields that name a trial: participant, condition, robot, layout (as
/// CSV, quoted where needed).
std::string trial_key(std::string_view row);
std::string trial_key(const TrialSpec& spec, std::string_view layout_name);

/// Checks that shard files form one complete run (same settings, shards 1..N
/// each once, every trial once) and writes the merged CSV. Returns the merged
/// run's meta (shard 1/1). Throws InputError naming the file at fault.
RunMeta merge_shards(const std::vector<std::filesystem::path>& shards, std::ostream& out);

/// Per robot: trials, mean completion time with a 95% CI, the robot's
/// uncontested single tasks per trial (the paper's count, docs/model.md §7.1),
/// competition rate (contested / single tasks), error rate. `rows` are CSV
/// rows under `header`; columns are found by name.
std::string summary_table(const std::string& header, const std::vector<std::string>& rows);

}  // namespace hrc
