// The compiled form of hrc/replanner.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/replanner.hpp"

#include "hrc/impl/replanner_inl.hpp"
