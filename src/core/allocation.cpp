// The compiled definitions of hrc/allocation.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/allocation.hpp"
#include "hrc/impl/allocation_inl.hpp"
