// The trial CSV of a run as a file: reading its rows back, writing it, and a
// run into it, fresh or resumed.

#include "hrc/io/trial_files.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/error.hpp"

#include <cerrno>
#include <fstream>
#include <map>
#include <set>

namespace hrc {

TrialCsv parse_trial_csv(std::string_view text, std::string_view source) {
    TrialCsv csv;
    std::size_t columns = 0;
    bool first = true;
    CsvOptions options;
    options.allow_torn_end = true;
    read_csv(text, source, [&](const CsvRecord& r) {
        if (!r.terminated) {  // a row cut off by an interruption
            csv.torn = true;
            return;
        }
        if (first) {
            csv.header = std::string(r.raw);
            columns = r.fields.size();
            first = false;
            return;
        }
        if (r.fields.size() != columns)
            throw InputError(std::string(source) + ":" + std::to_string(r.line) + ": " +
                             std::to_string(r.fields.size()) + " fields, the header has " + std::to_string(columns));
        csv.rows.emplace_back(r.raw);
        csv.lines.push_back(r.line);
    }, options);
    if (first) throw InputError(std::string(source) + ": no header line");
    return csv;
}

TrialCsv read_trial_csv(const std::filesystem::path& path) {
    return parse_trial_csv(read_file_text(path, "trial CSV"), path.string());
}

void check_trial_header(std::string_view header, std::string_view expected, std::string_view source) {
    if (header == expected) return;
    const auto have = split_csv_record(header, source), want = split_csv_record(expected, source);
    std::string what;
    for (std::size_t i = 0; i < want.size() && what.empty(); ++i)
        if (i >= have.size() || have[i] != want[i])
            what = "column " + std::to_string(i + 1) + " is " +
                   (i < have.size() ? quoted_excerpt(have[i]) : std::string("missing")) + ", expected \"" + want[i] +
                   "\"";
    if (what.empty()) what = "it has " + std::to_string(have.size()) + " columns, expected " + std::to_string(want.size());
    throw InputError(std::string(source) + ": its header differs from this hrc's (" + what +
                     "): written by another version of hrc or with other options; this hrc writes " +
                     std::string(expected));
}

std::string trial_key(std::string_view row) {
    const auto fields = split_csv_record(row, "trial row");
    std::string key;
    for (std::size_t i = 0; i < 4 && i < fields.size(); ++i) {
        if (i > 0) key += ',';
        key += csv_quote(fields[i]);
    }
    return key;
}

std::string trial_key(const TrialSpec& spec, std::string_view layout_name) {
    return std::to_string(spec.participant) + "," + csv_quote(spec.condition) + "," +
           std::string(to_string(spec.robot)) + "," + csv_quote(layout_name);
}

// ---------------------------------------------------------------------------
// Running into a file

namespace {

void write_rows_atomically(const std::filesystem::path& path, std::string_view header,
                           const std::vector<const std::string*>& rows) {
    const std::filesystem::path tmp = path.string() + ".tmp";
    {
        errno = 0;
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(tmp.string() + ": cannot open for writing (" + os_reason() + ")");
        out << header << '\n';
        for (const std::string* row : rows) out << *row << '\n';
        if (!out.flush()) throw InputError(tmp.string() + ": cannot write (" + os_reason() + ")");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw InputError(path.string() + ": cannot replace it (" + ec.message() + ")");
}

/// The first csv_header(false) fields of a row: what a re-run must reproduce
/// (allocator_ms, with --timings, is a wall time).
std::vector<std::string> deterministic_fields(std::string_view row) {
    auto f = split_csv_record(row, "trial row");
    const std::size_t n = split_csv_record(csv_header(false)).size();
    if (f.size() > n) f.resize(n);
    return f;
}

/// A row of the file being resumed: the line it is on, its text, its trial.
struct FileRow {
    std::size_t line = 0;
    const std::string* row = nullptr;
    std::size_t trial = 0;  // index into the run's trials
};

/// Re-runs the trials of `rows` and throws InputError naming the first one
/// that a re-run does not give.
void verify_by_rerun(const std::filesystem::path& path, const ExperimentSettings& settings,
                     const std::vector<NamedLayout>& layouts, const std::vector<TrialSpec>& trials,
                     const std::vector<FileRow>& rows, int jobs, const AllocatorFactory& make_allocator) {
    if (rows.empty()) return;
    std::vector<TrialSpec> specs;
    for (const FileRow& r : rows) specs.push_back(trials[r.trial]);
    std::vector<std::string> again(specs.size());
    RunCallbacks callbacks;
    callbacks.on_row = [&](std::size_t i, const TrialRow& r) { again[i] = csv_row(r, false); };
    run_trials(settings, layouts, specs, jobs, make_allocator, callbacks);
    const auto names = split_csv_record(csv_header(false));
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto have = deterministic_fields(*rows[i].row), want = deterministic_fields(again[i]);
        if (have == want) continue;
        std::string what;
        for (std::size_t c = 0; c < want.size() && what.empty(); ++c)
            if (c >= have.size() || have[c] != want[c])
                what = names[c] + " " + (c < have.size() ? quoted_excerpt(have[c]) : std::string("missing")) +
                       " in the file, \"" + want[c] + "\" from a re-run";
        throw InputError(path.string() + ":" + std::to_string(rows[i].line) + ": trial " + trial_key(*rows[i].row) +
                         " was changed after hrc wrote it (" + what +
                         "); restore the file, or start again with --force");
    }
}

}  // namespace

void write_trial_csv(const std::filesystem::path& path, std::string_view header, const std::vector<std::string>& rows) {
    std::vector<const std::string*> ptrs;
    ptrs.reserve(rows.size());
    for (const auto& row : rows) ptrs.push_back(&row);
    write_rows_atomically(path, header, ptrs);
}

RunPlan plan_run(const ExperimentSettings& settings, const std::vector<NamedLayout>& layouts, Shard shard,
                 bool timings) {
    const std::vector<TrialSpec> all = make_trials(settings, layouts);
    const auto [begin, end] = shard_range(all.size(), shard);
    RunPlan plan;
    plan.meta = RunMeta{settings_json(settings, layouts), shard, begin, end, all.size(), timings};
    plan.header = csv_header(timings);
    for (std::size_t i = begin; i < end; ++i) {
        plan.trials.push_back(all[i]);
        plan.keys.push_back(trial_key(all[i], layouts[static_cast<std::size_t>(all[i].layout)].name));
    }
    plan.todo = plan.trials;
    return plan;
}

void check_run_file(const std::filesystem::path& csv, RunFileMode mode) {
    // The file is rewritten and renamed on resume and gets a .meta.json
    // sibling: a device or a directory (say /dev/null) must not be.
    std::error_code ec;
    const bool exists = std::filesystem::exists(csv, ec);
    if (exists && !std::filesystem::is_regular_file(csv, ec))
        throw InputError(csv.string() + ": --out must be a regular file (or a new one), not a device or directory");
    if (mode != RunFileMode::create) return;
    if (exists) throw InputError(csv.string() + ": exists; add --resume to finish that run, or --force to replace it");
    if (std::filesystem::exists(meta_path(csv), ec))
        throw InputError(meta_path(csv).string() +
                         ": exists (the settings of an earlier run); add --force to replace it");
}

RunPlan plan_resume(const std::filesystem::path& csv, RunPlan fresh, const ExperimentSettings& settings,
                    const std::vector<NamedLayout>& layouts, int jobs, const AllocatorFactory& make_allocator) {
    std::error_code ec;
    if (!std::filesystem::exists(csv, ec)) return fresh;
    RunPlan plan = std::move(fresh);
    const std::string name = csv.string();
    TrialCsv file = read_trial_csv(csv);
    check_trial_header(file.header, plan.header, name);
    const RunMeta old = read_meta(csv);
    const RunMeta& now = plan.meta;
    const auto shard_of = [](const RunMeta& m) {
        return std::to_string(m.shard.index) + "/" + std::to_string(m.shard.count);
    };
    std::string diff = settings_difference(old.settings, now.settings);
    if (diff.empty() && (old.shard.index != now.shard.index || old.shard.count != now.shard.count))
        diff = "--shard: " + shard_of(old) + " in the file, " + shard_of(now) + " now";
    if (diff.empty() && old.timings != now.timings)
        diff = std::string("--timings: ") + (old.timings ? "on" : "off") + " in the file, " +
               (now.timings ? "on" : "off") + " now";
    if (!diff.empty())
        throw InputError(name + ": was written with other settings (" + diff + ", see " + meta_path(csv).string() +
                         "); resume with the same options, or choose another --out");
    std::map<std::string, std::size_t> index_of;  // key -> index into plan.trials
    for (std::size_t i = 0; i < plan.keys.size(); ++i) index_of[plan.keys[i]] = i;
    std::set<std::string> have;
    std::vector<FileRow> rows;  // each row with its trial, found once
    for (std::size_t r = 0; r < file.rows.size(); ++r) {
        const std::string key = trial_key(file.rows[r]);
        const std::string where = name + ":" + std::to_string(file.lines[r]);
        const auto it = index_of.find(key);
        if (it == index_of.end()) throw InputError(where + ": trial " + key + " is not in this run");
        if (!have.insert(key).second) throw InputError(where + ": trial " + key + " appears twice");
        rows.push_back({file.lines[r], &file.rows[r], it->second});
    }
    // Rows hrc wrote are unchanged: the checkpointed ones by their checksum
    // (or, when it differs, a re-run that finds the row), the few written
    // after the last checkpoint (a crash) by a re-run.
    if (old.rows > file.rows.size())
        throw InputError(name + ": has " + std::to_string(file.rows.size()) + " rows, but " + std::to_string(old.rows) +
                         " were written (see " + meta_path(csv).string() +
                         "); restore the file, or start again with --force");
    const bool intact = checkpoint_holds(old, file.rows);
    rows.erase(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(intact ? old.rows : 0));
    verify_by_rerun(csv, settings, layouts, plan.trials, rows, jobs, make_allocator);
    if (!intact && old.rows > 0)
        throw InputError(name + ": its rows were changed after hrc wrote them (their checksum differs from " +
                         meta_path(csv).string() + "); restore the file, or start again with --force");
    plan.kept = std::move(file.rows);
    RowsHash hash;
    for (const auto& row : plan.kept) hash.add(row);
    plan.meta.rows = plan.kept.size();
    plan.meta.rows_fnv1a = hash.hex();
    plan.resumed = true;
    plan.todo.clear();
    for (std::size_t i = 0; i < plan.trials.size(); ++i)
        if (!have.count(plan.keys[i])) plan.todo.push_back(plan.trials[i]);
    return plan;
}

RunFileWriter::RunFileWriter(std::filesystem::path csv, const RunPlan& plan)
    : csv_(std::move(csv)),
      meta_(plan.meta),
      header_(plan.header),
      keys_(plan.keys),
      kept_(plan.kept.size()),
      rows_(plan.kept) {
    for (const auto& row : rows_) hash_.add(row);
    meta_.rows = rows_.size();
    meta_.rows_fnv1a = hash_.hex();
    if (plan.resumed) {
        // Rewritten without a torn last row, then appended to.
        write_meta(csv_, meta_);
        write_trial_csv(csv_, header_, rows_);
        errno = 0;
        file_.open(csv_, std::ios::binary | std::ios::app);
        if (!file_) throw InputError(csv_.string() + ": cannot open for writing (" + os_reason() + ")");
    } else {
        // The settings first: when they cannot be written, no header-only CSV is left behind.
        write_meta(csv_, meta_);
        errno = 0;
        file_.open(csv_, std::ios::binary | std::ios::trunc);
        if (file_) file_ << header_ << '\n' << std::flush;
        if (!file_) {
            const std::string reason = os_reason();
            std::error_code ec;
            std::filesystem::remove(meta_path(csv_), ec);
            throw InputError(csv_.string() + ": cannot open for writing (" + reason + ")");
        }
    }
    last_checkpoint_ = std::chrono::steady_clock::now();
}

void RunFileWriter::append(std::string row) {
    rows_.push_back(std::move(row));
    file_ << rows_.back() << '\n';
    file_.flush();
    hash_.add(rows_.back());
    if (std::chrono::steady_clock::now() - last_checkpoint_ > std::chrono::seconds(1)) checkpoint();
}

void RunFileWriter::checkpoint() {
    meta_.rows = rows_.size();
    meta_.rows_fnv1a = hash_.hex();
    write_meta(csv_, meta_);
    last_checkpoint_ = std::chrono::steady_clock::now();
}

void RunFileWriter::check() const {
    if (!file_) throw InputError(csv_.string() + ": write error (" + os_reason() + ")");
}

void RunFileWriter::finish() {
    if (kept_ == 0) {
        checkpoint();
        return;
    }
    // A resumed run: its rows in trial order, as an uninterrupted run has them.
    std::map<std::string, const std::string*> by_key;
    for (const auto& row : rows_) by_key[trial_key(row)] = &row;
    std::vector<const std::string*> sorted;
    RowsHash sorted_hash;
    for (const auto& key : keys_) {
        const auto it = by_key.find(key);
        if (it == by_key.end())
            throw InputError(csv_.string() + ": trial " + key + " has no row: the run is not finished (resume it)");
        sorted.push_back(it->second);
        sorted_hash.add(*sorted.back());
    }
    file_.close();
    hash_ = sorted_hash;
    checkpoint();  // the checksum of the sorted rows, before they replace the file
    write_rows_atomically(csv_, header_, sorted);
}

}  // namespace hrc
