#pragma once
// Small pieces the CLI's subcommands share.

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

namespace hrc::cli {

/// The allocator named on the command line ("search" or "milp"); `option`
/// names the flag in the error for a milp request in a build without GLPK.
inline std::unique_ptr<Allocator> make_named_allocator(std::string_view name, AllocatorOptions options,
                                                       std::string_view option) {
    if (name == "search") return make_search_allocator(options);
#if HRC_HAS_GLPK
    if (name == "milp") return make_milp_allocator(options);
#endif
    if (name == "milp")
        throw ParameterError(std::string(option) +
                             " milp: this hrc was built without GLPK (HRC_WITH_GLPK=OFF); use search");
    throw ParameterError(std::string(option) + ": unknown allocator \"" + std::string(name) + "\"");
}

/// The longest allocator time limit accepted [s]: larger values would overflow
/// the allocators' clocks, and no solve takes a day.
inline constexpr double max_allocator_time_limit = 86400.0;

/// The allocator options of `--allocator-time-limit SECONDS` (per solve);
/// throws ParameterError naming `option` unless SECONDS is in (0, 86400].
inline AllocatorOptions allocator_options(double seconds, std::string_view option) {
    if (!(std::isfinite(seconds) && seconds > 0 && seconds <= max_allocator_time_limit)) {
        std::ostringstream text;
        text << seconds;
        throw ParameterError(std::string(option) + ": " + text.str() + " must be a number of seconds in (0, 86400]");
    }
    return {.time_limit = seconds};
}

}  // namespace hrc::cli
