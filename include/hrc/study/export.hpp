#pragma once
// `hrc study export` (docs/study.md "Data"): a study's database as the CSV
// files the analysis reads.

#include <filesystem>

namespace hrc::study {

/// Writes trials.csv (hrc experiment's format), choices.csv (hrc fit's),
/// preferences.csv, survey.csv and participants.csv into `out` (created), one
/// snapshot of the database even while the study runs; refuses to replace
/// files unless `force`. Throws InputError naming the file.
void export_study(const std::filesystem::path& db, const std::filesystem::path& out, bool force);

}  // namespace hrc::study
