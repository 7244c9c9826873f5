// The compiled definitions of hrc/impl/problem_builder_inl.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/problem_builder.hpp"
#include "hrc/impl/problem_builder_inl.hpp"
