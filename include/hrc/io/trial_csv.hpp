#pragma once
// The trial CSV (docs/model.md §7.3): the header and one row per trial that
// `hrc experiment` writes. Part of hrc::io; resuming and merging such files
// is hrc/io/trial_files.hpp and hrc/io/merge.hpp.

#include "hrc/error.hpp"
#include "hrc/experiment.hpp"

#include <string>

namespace hrc {

/// CSV header and one row (docs/model.md §7.3); `timings` adds allocator_ms.
std::string csv_header(bool timings);
std::string csv_row(const TrialRow& row, bool timings);

}  // namespace hrc
