#pragma once
// The trial CSV of an experiment run as a file: reading its rows back,
// writing it, and running into it (a fresh run, or resuming an interrupted
// one). Everything here keeps the promise that a finished run's CSV is
// byte-identical whatever the thread count, the sharding and the
// interruptions were. Part of hrc::io.

#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/io/trial_csv.hpp"

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// A trial CSV's header and its complete rows, as they are in the file
/// (RFC 4180, read by hrc/io/csv.hpp; CRLF and a BOM are dropped). A torn last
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

/// Writes a trial CSV (`header`, then `rows`) through a temporary file
/// renamed over `path`, so that an interruption leaves either the old file or
/// the new one. Throws InputError with the OS's reason.
void write_trial_csv(const std::filesystem::path& path, std::string_view header, const std::vector<std::string>& rows);

// ---------------------------------------------------------------------------
// Running into a file: what a run (fresh or resumed) has to do, and the file
// it writes. hrc experiment --out/--resume/--force is a thin caller of these.

/// How a run treats an existing CSV (and its .meta.json).
enum class RunFileMode {
    create,   // refuse when either exists
    replace,  // overwrite them
    resume,   // finish the run they hold (a missing CSV starts a fresh one)
};

/// A run of one shard: its trials, the rows its file already has, what remains.
struct RunPlan {
    RunMeta meta;                   // settings, shard; rows/rows_fnv1a: the checkpoint of `kept`
    std::string header;             // csv_header(meta.timings)
    std::vector<TrialSpec> trials;  // the shard's trials, in trial order
    std::vector<std::string> keys;  // trial_key of each of `trials`
    std::vector<std::string> kept;  // rows already in the file (resume), in file order
    std::vector<TrialSpec> todo;    // the trials not in `kept`, in trial order
    bool resumed = false;           // the file exists and is being finished (plan_resume)
};

/// The plan of a fresh run of `shard`: every trial to do. Throws
/// ParameterError (make_trials) for settings the layouts cannot run.
RunPlan plan_run(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts, Shard shard,
                 bool timings);

/// Checks that a run in `mode` may write `csv`: it is a regular file (or
/// new), and with RunFileMode::create neither it nor its .meta.json exists.
/// Throws InputError naming the file (the hints name hrc experiment's flags).
void check_run_file(const std::filesystem::path& csv, RunFileMode mode);

/// Resuming the run in `csv`: `fresh` (plan_run with the same arguments) with
/// the rows the file has moved to `kept` and its remaining trials in `todo`.
/// Checks that the file has this hrc's header and was written with the same
/// settings, shard and timings (its .meta.json), that each row is a trial of
/// this run, once, and that rows hrc wrote are unchanged: the checkpointed ones
/// by their checksum, the rest by re-running them (`jobs` threads, allocators
/// from `make_allocator`; a changed row is named by file, line and column).
/// A torn last row is dropped. A missing `csv` gives `fresh` unchanged.
/// Throws InputError naming the file, line, column or setting at fault.
RunPlan plan_resume(const std::filesystem::path& csv, RunPlan fresh, const ExperimentSettings& settings,
                    const std::vector<NamedLayout>& layouts, int jobs, const AllocatorFactory& make_allocator);

/// The CSV of a run being written, with its .meta.json kept up to date: the
/// checkpoint follows the rows about once a second, so that a resume after a
/// crash re-runs only the rows written since.
class RunFileWriter {
public:
    /// Starts the file of `plan`. Without kept rows: the .meta.json first (so
    /// that no header-only CSV is left when it cannot be written), then the
    /// header. With kept rows (a resume): the file rewritten with them (a torn
    /// row dropped), to be appended to. Throws InputError with the OS's reason.
    RunFileWriter(std::filesystem::path csv, const RunPlan& plan);
    /// Appends a finished trial's row and flushes it: a finished trial is never lost.
    void append(std::string row);
    /// Records the rows written so far in the .meta.json.
    void checkpoint();
    /// Throws InputError when a write failed.
    void check() const;
    /// After the last trial: a resumed run's rows rewritten in trial order, as
    /// an uninterrupted run has them, and the final checkpoint.
    void finish();
    /// The kept rows, then the appended ones.
    const std::vector<std::string>& rows() const { return rows_; }

private:
    std::filesystem::path csv_;
    RunMeta meta_;
    std::string header_;
    std::vector<std::string> keys_;
    std::size_t kept_ = 0;
    std::vector<std::string> rows_;
    RowsHash hash_;
    std::ofstream file_;
    std::chrono::steady_clock::time_point last_checkpoint_;
};

}  // namespace hrc
