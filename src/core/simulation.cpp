// The compiled form of hrc/simulation.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/simulation.hpp"

#include "hrc/impl/simulation_inl.hpp"
