// The compiled form of hrc/layout.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/layout.hpp"

#include "hrc/impl/layout_inl.hpp"
