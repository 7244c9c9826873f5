#pragma once
// hrc's core for a simulation program in one include: the domain, motion,
// goal inference, allocation, humans, robots and the Replanner, the trial
// engine, the experiment runner and stimulus selection. Header-only with
// nothing but Eigen and the standard library; with HRC_COMPILED (the CMake
// target hrc::hrc) the same headers only declare, and the library holds the
// definitions (hrc/config.hpp).
//
// Opt-in, not included here: the choice-model fit (hrc/fit.hpp), the
// calibration (hrc/calibration.hpp) and the front-ends' one trial setup
// (hrc/trial_setup.hpp: TrialSetup, the parameter table; 0.1 s of a
// header-only compile that example 03 does not need). They are part of hrc::hrc all the same,
// but header-only they are most of the compile time (Eigen/Dense and the
// fit's numerics) of a program that only simulates, so a program that fits
// includes them itself.
//
// Files (layout JSON, traces, CSV, run files, SVG) are hrc::io and the MILP
// allocator is hrc::glpk: both compiled libraries, included one by one
// (hrc/io/layout_json.hpp, hrc/io/trace.hpp, hrc/milp_allocator.hpp, ...).

#include "hrc/config.hpp"

#include "hrc/allocation.hpp"
#include "hrc/choice_record.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/humans.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/problem_builder.hpp"
#include "hrc/random.hpp"
#include "hrc/replanner.hpp"
#include "hrc/simulation.hpp"
#include "hrc/stimuli.hpp"
#include "hrc/trial_observer.hpp"
