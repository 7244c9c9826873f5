// The compiled form of hrc/humans.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/humans.hpp"

#include "hrc/impl/humans_inl.hpp"
