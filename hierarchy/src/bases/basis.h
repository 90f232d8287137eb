// Internal: the basis of the hierarchy's radiosity and irradiance as a
// policy, chosen once per solve or refinement round (withBasis), with no
// virtual call per link or element. A basis says
//   - what a link keeps beyond F, its coupling (couple, when the link is
//     accepted; expand, when it becomes a directed link of the LinkSet);
//   - how a receiver gathers over its links (gather: H and the basis's
//     irradiance coefficients);
//   - its two-scale relations: how what an element receives is pushed to a
//     child (descend) and how a parent's coefficients are pulled from its
//     children (pull, after the parent's mean B is set);
//   - how the pushed irradiance is evaluated at a point of the element (at).
// Storage is generic: per element, HierarchyState::coefSize colours of
// radiosity and of irradiance coefficients beyond the means B and H
// (coefficients(opts)); per link, LinkSet::couplingSize floats beyond F
// (coupling(opts)).
// Bases: constant_basis.h, linear_push_basis.h. A Galerkin basis (Zatz
// 1993; Gortler, Schroder, Cohen and Hanrahan 1993) is another such type,
// with its coefficients beside B and its coupling beside F.
#pragma once

#include <hrad/hierarchy/hierarchy_state.h>

namespace hrad::hierarchy {

/// What couple() may read of an accepted interaction {p, q}: the gradients
/// of the point factor over p (to q) and over q (to p), in world space, and
/// the two elements' frames.
struct LinkGeometry {
    Vec3 gradientOverP{0.0}, gradientOverQ{0.0};
    const Frame& frameP;
    const Frame& frameQ;
};

/// Appends the directed link of `c` received by p (towardsP) or by q, with
/// coupling `block` (L.couplingSize floats, or none); apq = A_p / A_q.
inline void pushLink(LinkSet& L, const Interaction& c, bool towardsP, double apq,
                     const float* block = nullptr) {
    if (towardsP)
        L.push(c.p, c.q, c.F, c.loP, c.hiP, c.vis, block);
    else
        L.push(c.q, c.p, float(double(c.F) * apq), c.loQ, c.hiQ, c.vis, block);
}

}  // namespace hrad::hierarchy
