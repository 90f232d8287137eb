// The constant basis (Hanrahan, Salzman and Aupperle 1991): one coefficient
// per element, its mean radiosity B; a link couples by its form factor F
// alone; irradiance gathered at an element is pushed to its children
// unchanged, radiosity pulled up as the area-weighted mean.
#pragma once

#include "basis.h"

#include <span>
#include <vector>

namespace hrad::hierarchy {

struct ConstantBasis {
    /// Irradiance pushed down to an element: constant over it.
    struct Down {
        Color h{0.0};
    };

    /// No coefficients beyond the means, no coupling beyond F.
    static int coefficients(const HierarchicalOptions&) { return 0; }
    static int coupling(const HierarchicalOptions&) { return 0; }
    static void couple(Interaction&, const LinkGeometry&) {}
    static void couplePairs(const HierarchyState&, std::span<const Interaction>,
                            HierarchyState::CouplingBlocks&) {}
    static void expand(LinkSet& L, const Interaction& c, bool towardsP, double apq,
                       std::span<const float>) {
        pushLink(L, c, towardsP, apq);
    }

    /// H[e] = sum over e's links of F_es B_s.
    static void gather(HierarchyState& st, int e) {
        const LinkSet& L = st.links;
        Color h(0.0);
        for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l)
            h += double(L.formFactor[l]) * st.B[L.source[l]];
        st.H[e] = h;
    }
    /// What element e receives: its parent's push (`down`) plus its own.
    static Down descend(const HierarchyState& st, int e, const Down& down, int) {
        Down d = down;
        d.h += st.H[e];
        return d;
    }
    /// A leaf's coefficients beyond B from what it received (none).
    static void setLeaf(HierarchyState&, int, const Down&) {}
    /// Coefficients of inner element e from its children's (B[e] is set).
    static void pull(HierarchyState&, int) {}
    /// The pushed irradiance at offset dx from the element's centroid.
    static Color at(const Down& d, Vec2) { return d.h; }
    /// What e gathered itself, and that plus its parent's push (dx from the
    /// parent's centroid to e's): descend in the summation order of the
    /// vertex reconstruction.
    static Down own(const HierarchyState& st, int e) { return {st.H[e]}; }
    static Down inherit(const HierarchyState&, int, const Down& own, const Down& parent, Vec2) {
        return {own.h + parent.h};
    }
    /// The pushed irradiance at point x (patch frame) of element e.
    static Color atPoint(const HierarchyState& st, int e, const Down& d, Vec2 x) {
        return at(d, x - st.local[e]);
    }
};

}  // namespace hrad::hierarchy
