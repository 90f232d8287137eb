// Internal: the registry of refinement oracles. Register a new oracle here
// (its header and its entry in OracleList) and give it a value of the
// Oracle enum (hierarchical_options.h); names, option checks and dispatch
// follow from the list.
#pragma once

#include "bf_oracle.h"
#include "bounds_oracle.h"
#include "coefficient_oracle.h"
#include "f_oracle.h"

#include <utility>

namespace hrad::hierarchy {

template <class... Os>
struct OracleTypes {
    /// Calls fn(O{}) for the oracle whose kId is `id`; false if none is.
    template <class Fn>
    static bool with(Oracle id, Fn&& fn) {
        return ((Os::kId == id ? (fn(Os{}), true) : false) || ...);
    }
    template <class Fn>
    static void forEach(Fn&& fn) {
        (fn(Os{}), ...);
    }
};

using OracleList = OracleTypes<FOracle, BFOracle, BoundsOracle, CoefficientOracle>;

/// Calls fn(O{}) with the policy of oracle `id`, once, so that what fn
/// instantiates (the refinement loop) is specialised to it.
template <class Fn>
void withOracle(Oracle id, Fn&& fn) {
    const bool found = OracleList::with(id, std::forward<Fn>(fn));
    HRAD_ASSERT(found, "oracle {} is not registered", int(id));
}

}  // namespace hrad::hierarchy
