#pragma once
// A trace's settings and result as JSON documents, for the files that hold
// them inside their own (the replay page's data): the objects themselves,
// not their text parsed again. Private to src/ (nlohmann_json is not part of
// hrc's public interface); trace.cpp's writers are these with the text around them.

#include "hrc/simulation.hpp"
#include "hrc/trial_record.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>

namespace hrc::detail {

/// trial_settings_json's object.
nlohmann::ordered_json trial_settings_document(const TrialSettings& settings,
                                               std::optional<std::size_t> trajectory_samples = {});

/// trial_record_json's object, its fields in for_each_field's order.
nlohmann::ordered_json trial_record_document(const TrialRecord& record);

}  // namespace hrc::detail
