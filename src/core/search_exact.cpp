// The compiled definitions of hrc/impl/search_exact_inl.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/detail/search_exact.hpp"
#include "hrc/impl/search_exact_inl.hpp"
