// The compiled definitions of hrc/impl/search_heuristic_inl.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/detail/search_heuristic.hpp"
#include "hrc/impl/search_heuristic_inl.hpp"
