#pragma once
// The files of an experiment run: kept for one release; include hrc/io/...
// instead (hrc/io/settings_file.hpp, hrc/io/trial_files.hpp,
// hrc/io/merge.hpp, hrc/io/summary.hpp).

#include "hrc/io/merge.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/summary.hpp"
#include "hrc/io/trial_files.hpp"
