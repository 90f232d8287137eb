// Internal: the bases the hierarchy can solve in (see basis.h).
#pragma once

#include "constant_basis.h"
#include "galerkin_basis.h"
#include "linear_push_basis.h"

#include <utility>

namespace hrad::hierarchy {

/// Calls fn(B{}) with the basis the options choose: a Galerkin basis
/// (HierarchicalOptions::basis not constant), the linear push
/// (HierarchicalOptions::linearPush) or the constant basis.
template <class Fn>
void withBasis(const HierarchicalOptions& o, Fn&& fn) {
    if (o.basis != ElementBasis::Constant)
        std::forward<Fn>(fn)(GalerkinBasis{});
    else if (o.linearPush)
        std::forward<Fn>(fn)(LinearPushBasis{});
    else
        std::forward<Fn>(fn)(ConstantBasis{});
}

}  // namespace hrad::hierarchy
