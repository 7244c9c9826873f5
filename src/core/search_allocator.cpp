// The compiled definitions of hrc/impl/search_allocator_inl.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/allocation.hpp"
#include "hrc/impl/search_allocator_inl.hpp"
