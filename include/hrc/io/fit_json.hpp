#pragma once
// The choice-model fits as `hrc fit` prints them (docs/fitting.md): one JSON
// object per set of choices. Part of hrc::io (compiled; nlohmann_json is
// private to it).

#include "hrc/calibration.hpp"
#include "hrc/fit.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// {"choices": SOURCE, "records": N, "models": [...], "lr_test": {...}} on one
/// line (no "lr_test" without a test). JSON has no infinity: +inf is the
/// string "inf", NaN (no value) is null.
std::string fit_json(const FitReport& report, std::string_view choices);

/// The same with {"participant": N, ...} first instead of "choices": one line
/// of `hrc fit --by participant`.
std::string participant_fit_json(const FitReport& report, int participant);

/// {"choices": SOURCE, "records": N, "random_effects": true, "models": [...],
/// "lr_test": {...}, "lr_test_mixture": {...}} on one line (each test only
/// when made), numbers as in fit_json.
std::string population_fit_json(const PopulationFitReport& report, std::string_view choices);

/// One calibration (`hrc calibrate`, docs/model.md §8.4) on one line: the
/// pilot ("pilot_robot": a robot or "all", participants, layouts, trials,
/// spread, human, seed), the target, the calibrated "median", the pooled blind
/// fit at it ("estimate", "estimate_se", "estimate_se_clustered", "decisions"),
/// "slope", "median_se", and every pilot run made ("evaluations": [{"median",
/// "estimate"}, ...]), numbers as in fit_json.
std::string calibration_json(const CalibrationResult& result, const PilotDesign& pilot,
                             const CalibrationOptions& options, int layouts);

}  // namespace hrc
