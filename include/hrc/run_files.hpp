#pragma once
// The files of an experiment run: the trial CSV, the settings stored beside it
// (FILE.csv.meta.json), resuming an interrupted run and merging shards.
// Everything here keeps the promise that a finished run's CSV is byte-identical
// whatever the thread count, the sharding and the interruptions were.

#include "hrc/experiment.hpp"

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace hrc {

/// What is stored beside a trial CSV.
struct RunMeta {
    std::string settings;  // JSON text of the settings (settings_json); equal for all shards of a run
    Shard shard;
    std::size_t begin = 0, end = 0;  // the shard's trials [begin, end) of
    std::size_t total = 0;           // all trials of the run
    bool timings = false;
};

/// The settings that decide a run's rows, as canonical JSON text: design,
/// participants, seed, allocator, models, and every layout's name and content hash.
std::string settings_json(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts);

std::filesystem::path meta_path(const std::filesystem::path& csv);
void write_meta(const std::filesystem::path& csv, const RunMeta& meta);
RunMeta read_meta(const std::filesystem::path& csv);  // throws InputError naming the file

/// A trial CSV's header and its complete rows (a torn last line, one without
/// its newline, is left out and reported in `torn`).
struct TrialCsv {
    std::string header;
    std::vector<std::string> rows;
    bool torn = false;
};
TrialCsv read_trial_csv(const std::filesystem::path& path);

/// The fields that name a trial: participant, condition, robot, layout.
std::string trial_key(std::string_view row);
std::string trial_key(const TrialSpec& spec, std::string_view layout_name);

/// Checks that shard files form one complete run (same settings, shards 1..N
/// each once, every trial once) and writes the merged CSV. Returns the merged
/// run's meta (shard 1/1). Throws InputError naming the file at fault.
RunMeta merge_shards(const std::vector<std::filesystem::path>& shards, std::ostream& out);

/// Per robot: trials, mean completion time with a 95% CI, the robot's
/// uncontested single tasks per trial (the paper's count, docs/model.md §7.1),
/// competition rate (contested / single tasks), error rate. `rows` are CSV
/// rows under `header`; `layouts` give each layout's single-task count.
std::string summary_table(const std::string& header, const std::vector<std::string>& rows,
                          const std::vector<NamedLayout>& layouts);

}  // namespace hrc
