// The compiled form of hrc/trial_setup.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/trial_setup.hpp"

#include "hrc/impl/trial_setup_inl.hpp"
