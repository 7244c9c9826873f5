#pragma once
// How hrc's definitions are compiled (header-mostly): used
// header-only, every impl/*_inl.hpp definition is `inline`; the compiled
// hrc::hrc target defines HRC_COMPILED (PUBLIC), compiles each once in
// src/core/ and its users only declare them.

#ifdef HRC_COMPILED
#define HRC_INLINE
#else
#define HRC_INLINE inline
#endif
