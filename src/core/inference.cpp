// The compiled form of hrc/inference.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/inference.hpp"

#include "hrc/impl/inference_inl.hpp"
