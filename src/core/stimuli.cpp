// The compiled form of hrc/stimuli.hpp (hrc::hrc defines HRC_COMPILED).
#include "hrc/stimuli.hpp"

#include "hrc/impl/stimuli_inl.hpp"
