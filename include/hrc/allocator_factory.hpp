#pragma once
// The allocator of a kind (AllocatorKind): the one place that knows whether
// the MILP allocator is built. It is defined in this header, in the user's
// translation unit, because that is where it can know: the target hrc::glpk
// defines HRC_HAS_GLPK=1 for every target that links it (the compiled core is
// built without GLPK and never calls this). A program must see the same
// HRC_HAS_GLPK in all its translation units, as CMake's targets make it.

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include <memory>

namespace hrc {

/// Whether make_allocator can make this kind in this build.
inline bool allocator_available(AllocatorKind kind) {
#if HRC_HAS_GLPK
    (void)kind;
    return true;
#else
    return kind != AllocatorKind::milp;
#endif
}

/// The allocator of `kind` with `options` (validated). Throws ParameterError
/// (parameter "allocator time limit") for bad options and InputError
/// (parameter "allocator") for the MILP in a build without GLPK.
inline std::unique_ptr<Allocator> make_allocator(AllocatorKind kind, AllocatorOptions options = {}) {
    validate(options);
    switch (kind) {
        case AllocatorKind::search: return make_search_allocator(options);
        case AllocatorKind::milp:
#if HRC_HAS_GLPK
            return make_milp_allocator(options);
#else
            throw InputError("allocator",
                             "allocator milp: this hrc was built without GLPK (HRC_WITH_GLPK=OFF); use search");
#endif
    }
    throw LogicError("make_allocator: unknown allocator kind");
}

}  // namespace hrc
