// The linear push: the constant basis for what a source sends, with its
// first moments, and a linear function for the irradiance gathered by a
// receiver (HierarchicalOptions::linearPush).
//   - Per element, beyond B and H (coefB, coefH; two each): the first
//     moments of its radiosity about its centroid, (Mu, Mv) = (1/A) int
//     (B - B_mean)(x - c) dA, and the gathered irradiance's gradient (Gu, Gv)
//     in the element's frame.
//   - Per link, beyond F (coupling, four): the gradient of the point factor
//     over the receiver (gradU, gradV), and that of the source's point factor
//     to the receiver over the source times A_s / A_r (srcGradU, srcGradV), which
//     with the source's moments gives what a varying source sends. Kept for
//     fully visible links only (elsewhere zero).
//   - Push (two-scale relation of a linear function): the parent's linear
//     irradiance moved to the child's centroid, plus the child's own.
//   - Pull: the moments about the parent's centroid from the children's
//     moments and means.
#pragma once

#include "basis.h"

#include <span>
#include <vector>

namespace hrad::hierarchy {

struct LinearPushBasis {
    /// Irradiance pushed down to an element: value `h` at its centroid,
    /// gradient (gu, gv) in its frame.
    struct Down {
        Color h{0.0}, gu{0.0}, gv{0.0};
    };

    static int coefficients(const HierarchicalOptions&) { return 2; }
    static int coupling(const HierarchicalOptions&) { return 4; }

    /// The kernel's linear part over each receiver (visibility is 1).
    static void couple(Interaction& c, const LinkGeometry& g) {
        if (c.vis != std::uint8_t(LinkVisibility::Full)) return;
        c.gPu = float(glm::dot(g.gradientOverP, g.frameP.u));
        c.gPv = float(glm::dot(g.gradientOverP, g.frameP.v));
        c.gQu = float(glm::dot(g.gradientOverQ, g.frameQ.u));
        c.gQv = float(glm::dot(g.gradientOverQ, g.frameQ.v));
    }
    /// The directed link of `c` received by p (towardsP) or by q, with its
    /// coupling; apq = A_p / A_q.
    static void couplePairs(const HierarchyState&, std::span<const Interaction>,
                            HierarchyState::CouplingBlocks&) {}
    static void expand(LinkSet& L, const Interaction& c, bool towardsP, double apq,
                       std::span<const float>) {
        if (towardsP) {
            const float k[4] = {c.gPu, c.gPv, float(c.gQu / apq), float(c.gQv / apq)};
            pushLink(L, c, true, apq, k);
        } else {
            const float k[4] = {c.gQu, c.gQv, float(c.gPu * apq), float(c.gPv * apq)};
            pushLink(L, c, false, apq, k);
        }
    }

    static void gather(HierarchyState& st, int e) {
        const LinkSet& L = st.links;
        Color h(0.0), gu(0.0), gv(0.0);
        for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) {
            const int s = L.source[l];
            const Color& b = st.B[s];
            const float* k = L.couplingOf(l);  // gradU, gradV, srcGradU, srcGradV
            const Color* m = st.bCoef(s);      // Mu, Mv
            h += double(L.formFactor[l]) * b + double(k[2]) * m[0] + double(k[3]) * m[1];
            gu += double(k[0]) * b;
            gv += double(k[1]) * b;
        }
        st.H[e] = h;
        st.hCoef(e)[0] = gu;
        st.hCoef(e)[1] = gv;
    }
    /// `down` is given at the parent's centroid: move it to e's and add e's own.
    static Down descend(const HierarchyState& st, int e, const Down& down, int parent) {
        Down d = down;
        if (parent >= 0) {
            const Vec2 dx = st.local[e] - st.local[parent];
            d.h += dx.x * down.gu + dx.y * down.gv;
        }
        d.h += st.H[e];
        d.gu += st.hCoef(e)[0];
        d.gv += st.hCoef(e)[1];
        return d;
    }
    /// First moment about e's centroid, from the children's (same frame).
    static void pull(HierarchyState& st, int e) {
        const ElementTree& t = st.tree;
        Color mu(0.0), mv(0.0);
        double area = 0.0;
        for (int c = t.firstChild(e); c < t.firstChild(e) + t.childCount(e); ++c) {
            const Vec2 d = st.local[c] - st.local[e];
            mu += t.area(c) * (st.bCoef(c)[0] + d.x * st.B[c]);
            mv += t.area(c) * (st.bCoef(c)[1] + d.y * st.B[c]);
            area += t.area(c);
        }
        st.bCoef(e)[0] = mu / area;
        st.bCoef(e)[1] = mv / area;
    }
    static Color at(const Down& d, Vec2 dx) { return d.h + dx.x * d.gu + dx.y * d.gv; }
    static Down own(const HierarchyState& st, int e) {
        return {st.H[e], st.hCoef(e)[0], st.hCoef(e)[1]};
    }
    static void setLeaf(HierarchyState&, int, const Down&) {}
    static Color atPoint(const HierarchyState& st, int e, const Down& d, Vec2 x) {
        return at(d, x - st.local[e]);
    }
    static Down inherit(const HierarchyState&, int, const Down& own, const Down& parent, Vec2 dx) {
        return {own.h + at(parent, dx), own.gu + parent.gu, own.gv + parent.gv};
    }
};

}  // namespace hrad::hierarchy
