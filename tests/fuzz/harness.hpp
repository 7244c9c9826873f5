#pragma once
// Shared by the fuzz harnesses (tests/fuzz/fuzz_*.cpp, docs/fuzzing.md): each
// defines LLVMFuzzerTestOneInput, which libFuzzer drives (scripts/fuzz, clang)
// and replay_main.cpp replays over the committed corpus (ctest, any compiler).
// A harness fails by aborting: an exception other than hrc::Error escaping,
// a sanitizer report, or a broken round-trip property (require).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace hrc::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

/// Aborts (a crash libFuzzer records) when a property does not hold.
inline void require(bool ok, const char* what) {
    if (ok) return;
    std::fprintf(stderr, "fuzz property broken: %s\n", what);
    std::abort();
}

}  // namespace hrc::fuzz
