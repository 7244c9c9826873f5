#pragma once
// The settings file of an experiment run (FILE.csv.meta.json): the settings
// that decide its rows, its shard, and a checkpoint of the rows written so far.
// Part of hrc::io.

#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/text.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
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

/// Whether the first `meta.rows` of `rows` hash to `meta.rows_fnv1a` (false
/// when there are fewer rows than that): the check of a run's rows against
/// its checkpoint, on resume and on merge.
bool checkpoint_holds(const RunMeta& meta, const std::vector<std::string>& rows);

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

}  // namespace hrc
