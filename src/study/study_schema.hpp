#pragma once
// Private to src/study/: what the study store's files share (the schema, its
// migration, the reads the export and the migration's check both make, and
// the export's rows as text).

#include "hrc/study/study_store.hpp"

#include <iosfwd>
#include <string>
#include <vector>

namespace hrc::study {

/// The tables of schema study_schema_version, one statement each (CREATE ... IF NOT EXISTS).
const std::vector<const char*>& study_schema_statements();

/// Brings the connection's database to study_schema_version: creates a new
/// one, migrates an older one (after a backup beside it, said on `log`), or
/// throws StoreError for a later one. Returns the backup's path (empty: none made).
std::filesystem::path open_study_schema(Store& store, std::ostream* log);

/// A decision with the trial it belongs to.
struct DecisionOfTrial {
    ExportChoice choice;
    std::string participant;  // the id
    int seq = 0, attempt = 0;
};

/// The finished trials, participant (number) then seq; `main_only`: no practice.
std::vector<ExportTrial> read_trials(Store& store, bool main_only);
/// `exported_only`: the decisions of finished main trials' own attempts (the
/// export's); else every decision of a finished trial, whatever its attempt.
std::vector<DecisionOfTrial> read_decisions(Store& store, bool exported_only);

/// The trial CSV's fields of a trial (csv_row's; an empty avoid_penalty when not recorded).
std::vector<std::string> trial_fields(const ExportTrial& trial);
/// The choices CSV's line of a decision (write_choice_row's, without its line end).
std::string choice_line(const ChoiceRecord& choice);

}  // namespace hrc::study
