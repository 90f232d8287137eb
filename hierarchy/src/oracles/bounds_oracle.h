// The error-bounds oracle (Lischinski, Smits and Greenberg 1994, sec. 4):
// refine while the error a link's kernel range and its source's variation
// allow, as power, exceeds boundsEpsilon times the emitted power. See
// Oracle::Bounds for the formula.
#pragma once

#include "oracle.h"

#include <algorithm>

namespace hrad::hierarchy {

struct BoundsOracle : OracleDefaults {
    static constexpr Oracle kId = Oracle::Bounds;
    static constexpr std::string_view kName = "bounds";
    static constexpr bool kSolvesBounds = true;

    static void check(const HierarchicalOptions& o) {
        requirePositive(o.boundsEpsilon, "bounds epsilon");
    }
    static bool readsBoundsBetweenPasses(const HierarchicalOptions& o) {
        return o.oracleUsesUpperBound;
    }

    /// Radiosity of a source as the oracle sees it: B, or B_hi once solved
    /// with oracleUsesUpperBound.
    static const Color& sourceRadiosity(const HierarchyState& st, int s) {
        return (st.boundsSolved && st.opts.oracleUsesUpperBound) ? st.Bhi[s] : st.B[s];
    }
    /// The error of receiver r gathering from s with range [lo, hi] and form
    /// factor F, as power:
    ///   max_c rho_r,c A_r ((hi - lo) B_s,c + F (B_s,c^max - B_s,c^min)),
    /// the second term the error of gathering the source's average where its
    /// radiosity varies.
    static double error(const HierarchyState& st, int r, int s, double lo, double hi, double F) {
        const Color& rh = st.reflectance(r);
        const Color total =
            rh * (sourceRadiosity(st, s) * (hi - lo) + (st.Bmax[s] - st.Bmin[s]) * F);
        return maxComponent(total) * st.tree.area(r);
    }
    /// The larger error of the two directions of {p, q}; F is F_pq.
    static double pairError(const HierarchyState& st, int p, int q, bool gp, bool gq, double Ap,
                            double Aq, double lp, double hp, double lq, double hq, double F) {
        const double ep = gp ? error(st, p, q, lp, hp, F) : 0.0;
        const double eq = gq ? error(st, q, p, lq, hq, F * Ap / Aq) : 0.0;
        return std::max(ep, eq);
    }
    static double epsilon(const HierarchyState& st) {
        return st.opts.boundsEpsilon * st.powerScale;
    }

    /// Too coarse even if unoccluded.
    static bool refineBeforeVisibility(const LinkContext& c) {
        return pairError(c.st, c.p, c.q, c.gp, c.gq, c.Ap, c.Aq, c.ploLo, c.ploHi, c.qloLo, c.qloHi,
                         0.0) > epsilon(c.st);
    }
    static bool refineAfterVisibility(const LinkContext& c) {
        return pairError(c.st, c.p, c.q, c.gp, c.gq, c.Ap, c.Aq, c.loP, c.hiP, c.loQ, c.hiQ,
                         c.Fest * c.frac) > epsilon(c.st);
    }
    static bool refineEvaluated(const HierarchyState& st, const Interaction& c) {
        const double Ap = st.tree.area(c.p), Aq = st.tree.area(c.q);
        return pairError(st, c.p, c.q, st.gathers(c.p), st.gathers(c.q), Ap, Aq, c.loP, c.hiP,
                         c.loQ, c.hiQ, c.F) > epsilon(st);
    }
};

}  // namespace hrad::hierarchy
