#pragma once
// How hrc is used: header-only (the default: include <hrc/hrc.hpp>, build and
// link nothing but Eigen) or precompiled (the CMake target hrc::hrc, which
// defines HRC_COMPILED for itself and every user, so that the CLI and the
// tests compile the implementation once).
//
// A core header declares its API and, when HRC_COMPILED is not defined, ends
// by including its definitions from hrc/impl/X_inl.hpp. Those definitions are
// marked HRC_INLINE: `inline` in header-only use (so every translation unit
// may hold them), nothing when compiled (src/core/X.cpp holds the one copy).
// What runs per time step or per search node is plain `inline` in the header
// itself in both modes, so precompiling never costs a call in a hot loop.

#ifdef HRC_COMPILED
#define HRC_INLINE
#else
#define HRC_INLINE inline
#endif
