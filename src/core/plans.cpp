// The compiled definitions of hrc/impl/plans_inl.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/detail/plans.hpp"
#include "hrc/impl/plans_inl.hpp"
