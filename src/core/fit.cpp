// The compiled form of hrc/fit.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/fit.hpp"

#include "hrc/impl/fit_inl.hpp"
