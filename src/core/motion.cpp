// The compiled form of hrc/motion.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/motion.hpp"

#include "hrc/impl/motion_inl.hpp"
