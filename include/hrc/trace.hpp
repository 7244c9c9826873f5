#pragma once
// Kept for one release (hrc 0.1 -> 0.2): this header moved to hrc/io/trace.hpp
// with the rest of hrc::io. Include that instead.
#include "hrc/io/trace.hpp"
