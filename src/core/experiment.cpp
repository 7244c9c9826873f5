// The compiled form of hrc/experiment.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/experiment.hpp"

#include "hrc/impl/experiment_inl.hpp"
