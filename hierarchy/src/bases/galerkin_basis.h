// Galerkin radiosity in the hierarchy (Zatz 1993; Gortler, Schroder, Cohen
// and Hanrahan 1993): radiosity and irradiance are polynomials of degree k
// on every element, in its orthonormal basis phi_0 = 1, phi_1, ... of
// polynomial_basis.h (n = (k+1)^2 slots; HierarchicalOptions::basis).
//   - Per element: coefficients 1..n-1 of its radiosity (coefB) and of its
//     gathered irradiance (coefH) beyond the means B and H; its
//     orthonormalisation G and its two-scale relation T to its parent
//     (HierarchyState::basisG, basisT).
//   - Per link r <- s: the n x n coupling block K_ij = (1/A_r) int_r phi_i^r
//     int_s k V phi_j^s dA dA, K_00 = F; each interaction's block is
//     computed once per pass (couplePairs, galerkin.cpp) on the smaller
//     element's rule and the reverse link gets A_p/A_q times its transpose,
//     so reciprocity holds exactly; a near pair (elements closer than twice
//     their radii: adjacent, contacts) has both sides' blocks, each on the
//     receiver's own rule (galerkin.cpp, isNear).
//   - Gather: h_i = sum over links sum_j K_ij b_j. Push: the parent's
//     irradiance coefficients through T plus the element's own (exact: the
//     parent's polynomial restricted to the child). Pull: the children's
//     radiosity projected onto the parent's basis through T^T. A leaf's
//     radiosity is E + rho h, coefficient by coefficient.
#pragma once

#include "basis.h"

#include <hrad/hierarchy/polynomial_basis.h>

#include <cmath>
#include <span>

namespace hrad::hierarchy {

struct GalerkinBasis {
    /// Irradiance coefficients pushed down to an element, in its basis.
    struct Down {
        Color h{0.0};
        Color c[kMaxBasisSize - 1];
        Down() {
            for (Color& x : c) x = Color(0.0);
        }
    };

    static int coefficients(const HierarchicalOptions& o) { return basisSize(int(o.basis)) - 1; }
    static int coupling(const HierarchicalOptions& o) {
        const int n = basisSize(int(o.basis));
        return n * n;
    }
    static int size(const HierarchyState& st) { return st.coefSize + 1; }

    static void couple(Interaction&, const LinkGeometry&) {}
    /// Every interaction's block K (p receiving from q), n x n each, and
    /// after it, for a near pair, q's block (q receiving from p).
    static void couplePairs(const HierarchyState& st, std::span<const Interaction> pairs,
                            HierarchyState::CouplingBlocks& out);
    /// The coefficient oracle's coupling errors of accepted interaction c
    /// (F and vis set): for p receiving (out[0], out[1]) and q receiving
    /// (out[2], out[3]; 0 for a side that does not gather), E_0 and
    /// max_j>0 E_j, E_j the RMS over the receiver r of
    ///   g_j(x) - sum_i K_ij phi_i^r(x),   g_j(x) = int_s k V phi_j^s dA,
    /// K the block couplePairs gives the link and g_j a higher-order
    /// estimate: at the receiver's (k+3) x (k+3) rule instead of (k+2)^2
    /// (the source's (k+1) x (k+1) cells as for K: finer cells changed the
    /// Cornell box's refinement and error by under 1%, at 25% more time),
    /// one shadow ray per point and cell on a partly visible link. By
    /// orthogonality E_j^2 is the squared change of the block's column j
    /// plus the part of g_j the receiver's degree-k basis cannot hold.
    /// `stop`, if given, is asked after p's errors whether q's are needed
    /// (not when p's already decide the link); if not, out[2], out[3] stay 0.
    using StopAfterP = bool (*)(const HierarchyState&, int r, int s, const float* e);
    static void couplingErrors(const HierarchyState& st, const Interaction& c, float* out,
                               StopAfterP stop = nullptr);
    /// The link of `c` towards p (p's block, the first of `blocks`) or q
    /// (q's own block where `blocks` holds two, else apq times the
    /// transpose of p's).
    static void expand(LinkSet& L, const Interaction& c, bool towardsP, double apq,
                       std::span<const float> blocks) {
        const std::size_t nn = std::size_t(L.couplingSize);
        const float* k = blocks.empty() ? nullptr : blocks.data();
        if (towardsP || !k || blocks.size() == 2 * nn) {
            pushLink(L, c, towardsP, apq, k && !towardsP ? k + nn : k);
            return;
        }
        const int n = int(std::lround(std::sqrt(double(L.couplingSize))));
        float t[kMaxBasisSize * kMaxBasisSize];
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) t[j * n + i] = float(double(k[i * n + j]) * apq);
        pushLink(L, c, false, apq, t);
    }

    static void gather(HierarchyState& st, int e) {
        const LinkSet& L = st.links;
        const int n = size(st);
        Color acc[kMaxBasisSize];
        for (int i = 0; i < n; ++i) acc[i] = Color(0.0);
        for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) {
            const int s = L.source[l];
            const float* k = L.couplingOf(l);
            const Color* b = st.bCoef(s);
            acc[0] += double(L.formFactor[l]) * st.B[s];
            for (int j = 1; j < n; ++j) acc[0] += double(k[j]) * b[j - 1];
            for (int i = 1; i < n; ++i) {
                Color a = double(k[i * n]) * st.B[s];
                for (int j = 1; j < n; ++j) a += double(k[i * n + j]) * b[j - 1];
                acc[i] += a;
            }
        }
        st.H[e] = acc[0];
        for (int i = 1; i < n; ++i) st.hCoef(e)[i - 1] = acc[i];
    }
    static Down own(const HierarchyState& st, int e) {
        Down d;
        d.h = st.H[e];
        for (int i = 1; i < size(st); ++i) d.c[i - 1] = st.hCoef(e)[i - 1];
        return d;
    }
    /// The parent's push restricted to e (through T) plus e's own.
    static Down inherit(const HierarchyState& st, int e, const Down& own, const Down& parent,
                        Vec2) {
        const int n = size(st);
        const double* T = st.basisT.data() + std::size_t(e) * std::size_t(n * n);
        Down d = own;
        for (int i = 0; i < n; ++i) {
            Color a = T[i * n] * parent.h;
            for (int j = 1; j < n; ++j) a += T[i * n + j] * parent.c[j - 1];
            if (i == 0)
                d.h += a;
            else
                d.c[i - 1] += a;
        }
        return d;
    }
    static Down descend(const HierarchyState& st, int e, const Down& down, int parent) {
        return parent >= 0 ? inherit(st, e, own(st, e), down, Vec2(0.0)) : own(st, e);
    }
    /// Leaf e's radiosity coefficients beyond the mean: rho h_i.
    static void setLeaf(HierarchyState& st, int e, const Down& d) {
        const Color& rho = st.reflectance(e);
        for (int i = 1; i < size(st); ++i) st.bCoef(e)[i - 1] = rho * d.c[i - 1];
    }
    /// Inner element e's coefficients beyond B[e]: the children's radiosity
    /// projected onto e's basis.
    static void pull(HierarchyState& st, int e) {
        const ElementTree& t = st.tree;
        const int n = size(st);
        Color* out = st.bCoef(e);
        for (int j = 1; j < n; ++j) out[j - 1] = Color(0.0);
        for (int c = t.firstChild(e); c < t.firstChild(e) + t.childCount(e); ++c) {
            const double* T = st.basisT.data() + std::size_t(c) * std::size_t(n * n);
            const double w = t.area(c) / t.area(e);
            const Color* b = st.bCoef(c);
            for (int j = 1; j < n; ++j) {
                Color a = T[j] * st.B[c];
                for (int i = 1; i < n; ++i) a += T[i * n + j] * b[i - 1];
                out[j - 1] += w * a;
            }
        }
    }
    /// The pushed irradiance at point x (patch frame) of element e.
    static Color atPoint(const HierarchyState& st, int e, const Down& d, Vec2 x) {
        const int n = size(st);
        const std::span<const Vec2> poly = st.tree.polygon2d(e);
        const BasisShape shape = st.basisShape[std::size_t(e)];
        double phi[kMaxBasisSize];
        evaluateBasis(shape, int(st.opts.basis),
                      st.basisG.data() + std::size_t(e) * std::size_t(n * n),
                      pointToParam(shape, poly, x), phi);
        Color h = d.h;
        for (int i = 1; i < n; ++i) h += phi[i] * d.c[i - 1];
        return h;
    }
};

}  // namespace hrad::hierarchy
