// The compiled form of hrc/calibration.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/calibration.hpp"

#include "hrc/impl/calibration_inl.hpp"
