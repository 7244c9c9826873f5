#pragma once
// Small pieces the CLI's subcommands share.

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include <memory>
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

}  // namespace hrc::cli
