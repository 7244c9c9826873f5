#pragma once
// The stimulus records (docs/layouts.md): generation.json, selection.json and
// folders of candidate layouts. Part of hrc::io; generating, evaluating and
// selecting the layouts is hrc/stimuli.hpp (the core).

#include "hrc/error.hpp"
#include "hrc/stimuli.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hrc {

/// The settings as the JSON text of generation.json (what `hrc layouts
/// generate` writes beside the layouts and `hrc layouts select` copies).
std::string generation_record(const GenerationSettings& settings);

/// The candidates of a folder: every *.json but generation.json and
/// selection.json, sorted by file name, named by file stem. Throws InputError
/// for a missing folder, no candidates, or an invalid layout (naming the file).
std::vector<NamedLayout> load_candidate_dir(const std::filesystem::path& dir);

/// selection.json: the generation record (JSON text of generation.json, if
/// any), the selection and tree settings, every candidate's expected times,
/// ranks, leaves and ratio, and the selected layouts.
std::string selection_record(const std::vector<CandidateEvaluation>& evaluations, const Selection& selection,
                             const SelectionSettings& settings, const DecisionTreeOptions& options,
                             const std::optional<std::string>& generation_json);

}  // namespace hrc
