// The linear push: the constant basis for what a source sends, with its
// first moments, and a linear function for the irradiance gathered by a
// receiver (HierarchicalOptions::linearPush).
//   - Per element, beyond B: the gathered irradiance's gradient (Gu, Gv) in
//     the element's frame, and the first moments of its radiosity about its
//     centroid, (Mu, Mv) = (1/A) int (B - B_mean)(x - c) dA.
//   - Per link, beyond F: the gradient of the point factor over the
//     receiver (gradU, gradV), and that of the source's point factor to the
//     receiver over the source times A_s / A_r (srcGradU, srcGradV), which
//     with the source's moments gives what a varying source sends. Kept for
//     fully visible links only (elsewhere zero).
//   - Push (two-scale relation of a linear function): the parent's linear
//     irradiance moved to the child's centroid, plus the child's own.
//   - Pull: the moments about the parent's centroid from the children's
//     moments and means.
#pragma once

#include "basis.h"

namespace hrad {

struct LinearPushBasis {
    /// Irradiance pushed down to an element: value `h` at its centroid,
    /// gradient (gu, gv) in its frame.
    struct Down {
        Color h{0.0}, gu{0.0}, gv{0.0};
    };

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
    static void expand(LinkSet& L, const Interaction& c, bool towardsP, double apq) {
        if (towardsP)
            pushLink(L, c, true, apq, c.gPu, c.gPv, float(c.gQu / apq), float(c.gQv / apq));
        else
            pushLink(L, c, false, apq, c.gQu, c.gQv, float(c.gPu * apq), float(c.gPv * apq));
    }

    static void gather(HierarchyState& st, int e) {
        const LinkSet& L = st.links;
        Color h(0.0), gu(0.0), gv(0.0);
        for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) {
            const int s = L.source[l];
            const Color& b = st.B[s];
            h += double(L.formFactor[l]) * b + double(L.srcGradU[l]) * st.Mu[s] +
                 double(L.srcGradV[l]) * st.Mv[s];
            gu += double(L.gradU[l]) * b;
            gv += double(L.gradV[l]) * b;
        }
        st.H[e] = h;
        st.Gu[e] = gu;
        st.Gv[e] = gv;
    }
    /// `down` is given at the parent's centroid: move it to e's and add e's own.
    static Down descend(const HierarchyState& st, int e, const Down& down, int parent) {
        Down d = down;
        if (parent >= 0) {
            const Vec2 dx = st.local[e] - st.local[parent];
            d.h += dx.x * down.gu + dx.y * down.gv;
        }
        d.h += st.H[e];
        d.gu += st.Gu[e];
        d.gv += st.Gv[e];
        return d;
    }
    /// First moment about e's centroid, from the children's (same frame).
    static void pull(HierarchyState& st, int e) {
        const ElementTree& t = st.tree;
        Color mu(0.0), mv(0.0);
        double area = 0.0;
        for (int c = t.firstChild(e); c < t.firstChild(e) + t.childCount(e); ++c) {
            const Vec2 d = st.local[c] - st.local[e];
            mu += t.area(c) * (st.Mu[c] + d.x * st.B[c]);
            mv += t.area(c) * (st.Mv[c] + d.y * st.B[c]);
            area += t.area(c);
        }
        st.Mu[e] = mu / area;
        st.Mv[e] = mv / area;
    }
    static Color at(const Down& d, Vec2 dx) { return d.h + dx.x * d.gu + dx.y * d.gv; }
    static Down own(const HierarchyState& st, int e) { return {st.H[e], st.Gu[e], st.Gv[e]}; }
    static Down inherit(const Down& own, const Down& parent, Vec2 dx) {
        return {own.h + at(parent, dx), own.gu + parent.gu, own.gv + parent.gv};
    }
};

}  // namespace hrad
