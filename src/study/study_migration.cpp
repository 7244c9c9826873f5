// Opening a study database (docs/study.md "Data", "Databases of an earlier
// hrc"): a new one gets the schema; one of the schema before versions
// (version 0: the trial rows and decisions held as CSV text) is copied beside
// itself, then migrated in one transaction, which checks that every migrated
// row makes the very text it held before it drops that text.

#include "study_schema.hpp"

#include "hrc/io/csv.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/text.hpp"

#include <array>
#include <charconv>
#include <map>
#include <ostream>
#include <system_error>
#include <tuple>
#include <type_traits>

namespace hrc::study {
namespace {

bool has_table(Store& store, const std::string& table) {
    return store.integer("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?", {table}).value_or(0) >
           0;
}

/// A migration that cannot be done: the database stays as it was.
[[noreturn]] void cannot_migrate(const Store& store, const std::string& why) {
    throw StoreError(store.path().string() + ": cannot migrate the database from version 0 to " +
                     std::to_string(study_schema_version) + " (it is left as it was): " + why);
}

/// A number in the old rows' CSV text (an int or a double): `what` names it when it is not one.
template <class T>
T number_field(const Store& store, const std::string& text, const std::string& what) {
    T x = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (ec != std::errc() || end != text.data() + text.size())
        cannot_migrate(store,
                       what + ": \"" + text + "\" is not a " + (std::is_integral_v<T> ? "whole number" : "number"));
    return x;
}
double real_field(const Store& store, const std::string& text, const std::string& what) {
    return number_field<double>(store, text, what);
}
int csv_int_field(const Store& store, const std::string& text, const std::string& what) {
    return number_field<int>(store, text, what);
}
Value optional_real_field(const Store& store, const std::string& text, const std::string& what) {
    return text.empty() ? Value{} : Value{real_field(store, text, what)};
}

/// Columns added to version 0's tables over its life, in order: a database
/// of an earlier hrc may lack them (NULL in its rows: not recorded).
void add_version0_columns(Store::Transaction& tx, Store& store) {
    static const std::array<std::array<const char*, 3>, 6> added = {{
        {"attempts", "cause", "TEXT"},
        {"attempts", "speed", "REAL"},
        {"decisions", "response_ms", "REAL"},
        {"participants", "slot", "INTEGER"},
        {"participants", "ended", "REAL"},
        {"participants", "end_reason", "TEXT"},
    }};
    for (const auto& [table, column, type] : added)
        if (has_table(store, table) && !has_column(store, table, column))
            tx.run(std::string("ALTER TABLE ") + table + " ADD COLUMN " + column + " " + type);
}

/// The trial CSV's fields of a version 0 row, as many as today's: a row of an
/// hrc before avoid_penalty (docs/model.md §8.4) has one fewer, the eighth; one
/// before error_rate_belief (§7.1) too, the second to last, two fewer. The missing ones are empty.
std::vector<std::string> current_trial_fields(const std::string& row, std::size_t header_fields) {
    std::vector<std::string> fields = split_csv_record(row, "study trial row");
    const std::size_t missing = header_fields - std::min(header_fields, fields.size());
    if (missing == 0 || missing > 2) return fields;
    if (missing == 2) fields.insert(fields.end() - 1, std::string());  // error_rate_belief, before the status
    fields.insert(fields.begin() + 7, std::string());                  // avoid_penalty, after bezier_b
    return fields;
}

/// trials.csv_row into the trial CSV's own columns; checked against the row's text, then dropped.
void migrate_trials(Store::Transaction& tx, Store& store) {
    for (const char* column :
         {"beta_choice REAL", "bezier_b REAL", "avoid_penalty REAL", "single_tasks INTEGER", "robot_single INTEGER",
          "human_single INTEGER", "both_single INTEGER", "robot_contested INTEGER", "human_contested INTEGER",
          "contested INTEGER", "replans INTEGER", "error_rate REAL", "error_rate_belief REAL", "status TEXT"})
        tx.run(std::string("ALTER TABLE trials ADD COLUMN ") + column);
    const std::size_t width = split_csv_record(csv_header(false)).size();
    std::map<std::pair<std::string, int>, std::vector<std::string>> before;  // (participant, seq) -> fields
    store.query("SELECT participant, seq, csv_row FROM trials", {}, [&](Statement& s) {
        before[{s.text(0), static_cast<int>(s.integer(1))}] = current_trial_fields(s.text(2), width);
    });
    for (const auto& [key, f] : before) {
        const std::string what = "the trial row of participant " + key.first + ", trial " + std::to_string(key.second);
        if (f.size() != width)
            cannot_migrate(store, what + " has " + std::to_string(f.size()) + " fields, not " + std::to_string(width));
        const auto whole = [&](std::size_t i) {
            return csv_int_field(store, f[i], what + ", field " + std::to_string(i + 1));
        };
        const auto real = [&](std::size_t i) {
            return real_field(store, f[i], what + ", field " + std::to_string(i + 1));
        };
        const auto maybe = [&](std::size_t i) {
            return optional_real_field(store, f[i], what + ", field " + std::to_string(i + 1));
        };
        // The CSV has the uncontested counts; the columns, TrialResult's contested ones.
        tx.run(
            "UPDATE trials SET beta_choice = ?, bezier_b = ?, avoid_penalty = ?, single_tasks = ?, "
            "robot_single = ?, human_single = ?, both_single = ?, robot_contested = ?, human_contested = ?, "
            "contested = ?, replans = ?, error_rate = ?, error_rate_belief = ?, status = ? "
            "WHERE participant = ? AND seq = ?",
            {real(5), real(6), maybe(7), std::int64_t{whole(9)}, std::int64_t{whole(10)}, std::int64_t{whole(11)},
             std::int64_t{whole(12)}, std::int64_t{whole(10) - whole(13)}, std::int64_t{whole(11) - whole(14)},
             std::int64_t{whole(15)}, std::int64_t{whole(16)}, maybe(17), maybe(18), f[19], key.first,
             std::int64_t{key.second}});
    }
    // Every row makes its text again from the columns (and the participant's
    // number and condition, which it repeated), or nothing is migrated.
    std::size_t checked = 0;
    for (const ExportTrial& t : read_trials(store, false)) {
        const auto it = before.find({t.trial.participant, t.trial.seq});
        if (it == before.end()) continue;
        if (trial_fields(t) != it->second)
            cannot_migrate(store, "the trial row of participant " + t.trial.participant + ", trial " +
                                      std::to_string(t.trial.seq) + " does not read back as it was");
        ++checked;
    }
    if (checked != before.size())
        cannot_migrate(store, std::to_string(before.size() - checked) + " trial rows belong to no participant");
    tx.run("ALTER TABLE trials DROP COLUMN csv_row");
}

/// decisions.choice_row into the choices CSV's own columns (those of the
/// decision; the trial's are its row's); checked against the text, then dropped.
void migrate_decisions(Store::Transaction& tx, Store& store) {
    for (const char* column :
         {"human_x REAL", "human_y REAL", "remaining TEXT", "robot_target TEXT", "robot_target_visible INTEGER"})
        tx.run(std::string("ALTER TABLE decisions ADD COLUMN ") + column);
    using Key = std::tuple<std::string, int, int, int>;  // participant, seq, attempt, step
    std::map<Key, std::string> before;
    store.query("SELECT participant, seq, attempt, step, choice_row FROM decisions", {}, [&](Statement& s) {
        before[{s.text(0), static_cast<int>(s.integer(1)), static_cast<int>(s.integer(2)),
                static_cast<int>(s.integer(3))}] = s.text(4);
    });
    for (const auto& [key, row] : before) {
        const std::string what = "the decision of participant " + std::get<0>(key) + ", trial " +
                                 std::to_string(std::get<1>(key)) + ", attempt " + std::to_string(std::get<2>(key)) +
                                 ", step " + std::to_string(std::get<3>(key));
        const std::vector<std::string> f = split_csv_record(row, "study choice row");
        if (f.size() != std::size(choices_columns))
            cannot_migrate(store, what + " has " + std::to_string(f.size()) + " fields, not " +
                                      std::to_string(std::size(choices_columns)));
        if (f[11] != "0" && f[11] != "1") cannot_migrate(store, what + ": robot_target_visible is not 0 or 1");
        tx.run(
            "UPDATE decisions SET human_x = ?, human_y = ?, remaining = ?, robot_target = ?, "
            "robot_target_visible = ? WHERE participant = ? AND seq = ? AND attempt = ? AND step = ?",
            {real_field(store, f[7], what + ", human_x"), real_field(store, f[8], what + ", human_y"), f[9],
             f[10].empty() ? Value{} : Value{f[10]}, std::int64_t{f[11] == "1"}, std::get<0>(key),
             std::int64_t{std::get<1>(key)}, std::int64_t{std::get<2>(key)}, std::int64_t{std::get<3>(key)}});
    }
    // The decisions of finished trials (every one the export has) make their
    // text again; those of trials never finished keep their own columns only
    // (their trial's fields, never exported, are in the backup).
    for (const DecisionOfTrial& d : read_decisions(store, false)) {
        const auto it = before.find({d.participant, d.seq, d.attempt, d.choice.choice.decision});
        if (it != before.end() && choice_line(d.choice.choice) != it->second)
            cannot_migrate(store, "the decision of participant " + d.participant + ", trial " + std::to_string(d.seq) +
                                      ", attempt " + std::to_string(d.attempt) + ", step " +
                                      std::to_string(d.choice.choice.decision) + " does not read back as it was");
    }
    tx.run("ALTER TABLE decisions DROP COLUMN choice_row");
}

/// A file beside the database that does not exist yet: DB.v0.bak, else DB.v0.2.bak, ...
std::filesystem::path free_backup_path(const std::filesystem::path& db, int version) {
    const std::string stem = db.string() + ".v" + std::to_string(version);
    std::filesystem::path p = stem + ".bak";
    for (int k = 2; std::filesystem::exists(p); ++k) p = stem + "." + std::to_string(k) + ".bak";
    return p;
}

}  // namespace

std::filesystem::path open_study_schema(Store& store, std::ostream* log) {
    const int version = static_cast<int>(store.integer("PRAGMA user_version").value_or(0));
    if (version > study_schema_version)
        throw StoreError(store.path().string() + ": the database is of version " + std::to_string(version) +
                         ", made by a later hrc; this hrc reads versions 0 to " + std::to_string(study_schema_version) +
                         " (use the hrc that made it)");
    const bool empty = store.integer("SELECT count(*) FROM sqlite_master").value_or(0) == 0;
    // (A database of this version has all its tables: nothing written, so an
    // export beside a running server takes no write lock.)
    if (version == study_schema_version) return {};
    if (empty) {
        Store::Transaction tx(store);
        for (const char* statement : study_schema_statements()) tx.run(statement);
        tx.run("PRAGMA user_version = " + std::to_string(study_schema_version));
        tx.commit();
        return {};
    }
    // Version 0. Not under a running server's feet (it would go on writing the
    // old rows): the migration takes the file's writer lock, which an hrc
    // serve of any version holds while it runs (StoreError naming it if one does).
    store.claim_single_writer();
    // The copy first (VACUUM INTO: the whole database, what its
    // write-ahead log holds too, as one file), so the data is safe whatever follows.
    const std::filesystem::path backup = free_backup_path(store.path(), version);
    try {
        store.run("VACUUM INTO ?", {backup.string()});
    } catch (const StoreError& e) {
        throw StoreError(store.path().string() + ": a database of version " + std::to_string(version) +
                         ", which this hrc migrates to version " + std::to_string(study_schema_version) +
                         " after a copy beside it, but the copy " + backup.string() + " cannot be written (" +
                         e.what() + "); migrate a copy of the database in a folder you can write to");
    }
    if (log)
        *log << "hrc: " << store.path().string() << ": a database of version " << version << "; copied to "
             << backup.string() << ", migrating it to version " << study_schema_version << std::endl;
    Store::Transaction tx(store);
    add_version0_columns(tx, store);
    for (const char* statement : study_schema_statements()) tx.run(statement);  // the tables it lacks
    if (has_column(store, "trials", "csv_row")) migrate_trials(tx, store);
    if (has_column(store, "decisions", "choice_row")) migrate_decisions(tx, store);
    tx.run("PRAGMA user_version = " + std::to_string(study_schema_version));
    tx.commit();
    if (log) *log << "hrc: " << store.path().string() << ": migrated to version " << study_schema_version << std::endl;
    return backup;
}

}  // namespace hrc::study
