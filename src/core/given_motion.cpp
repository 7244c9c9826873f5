// The compiled form of hrc/given_motion.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/given_motion.hpp"

#include "hrc/impl/given_motion_inl.hpp"
