// The coefficient oracle, for a Galerkin basis (after the link error
// estimate of RenderPark's hierarchical Galerkin radiosity, Bekaert and
// Willems 1996, "Error Control for Radiosity", Eurographics Rendering
// Workshop; RenderPark takes the largest residual over the receiver's
// nodes of the source's whole radiance, relative to its mean, where E_j is
// an RMS per source function, with the receiver's corners added, see
// HierarchicalOptions::coefficientCornerWeight): refine while the power error of the irradiance a link
// delivers, its coupling block against a higher-order estimate weighted by
// the source's coefficients,
//   max_c rho_r,c A_r (E_0 |B_s,c| + max_j>0 E_j sum_j>0 |b_s,j,c|),
// exceeds coefficientEpsilon times the emitted power, for either direction
// that gathers (E_j: GalerkinBasis::couplingErrors). By the triangle
// inequality this bounds A_r rho_r times the RMS over the receiver of the
// irradiance change. The E_j are computed once, when the link is accepted,
// and kept in the interaction; later passes weigh them by the source's
// current coefficients. A link with a cluster end (coupled by F alone)
// refines while the power it carries, max_c B_s,c F A_r, exceeds the
// threshold.
#pragma once

#include "oracle.h"

#include <algorithm>
#include <cmath>

namespace hrad::hierarchy {

struct CoefficientOracle : OracleDefaults {
    static constexpr Oracle kId = Oracle::Coefficient;
    static constexpr std::string_view kName = "coefficient";
    /// evaluateNew asks refineOnCoupling once F and the visibility are known.
    static constexpr bool kJudgesCoupling = true;

    static void check(const HierarchicalOptions& o) {
        requirePositive(o.coefficientEpsilon, "coefficient epsilon");
        if (o.oracle == kId && o.basis == ElementBasis::Constant)
            throw Error(
                "hierarchical radiosity: --oracle coefficient needs a Galerkin basis (--basis "
                "linear, quadratic or cubic); a constant element's only coefficient is F, whose "
                "quadrature error --quadrature-tolerance already controls");
    }
    static double epsilon(const HierarchyState& st) {
        return st.opts.coefficientEpsilon * st.powerScale;
    }
    static bool isCluster(const HierarchyState& st, int e) {
        return st.tree.kind(e) == ElementTree::Kind::Cluster;
    }
    /// max_c B F A of the gathering directions of {p, q} (F = F_pq).
    static double carried(const HierarchyState& st, int p, int q, bool gp, bool gq, double F,
                          double Ap) {
        const double bp = gp ? maxComponent(st.B[q]) : 0.0;
        const double bq = gq ? maxComponent(st.B[p]) : 0.0;
        return std::max(bp, bq) * F * Ap;
    }
    /// Receiver r's error gathering from s with errors e = {E_0, E_>0}.
    static double error(const HierarchyState& st, int r, int s, const float* e) {
        Color v = double(e[0]) * glm::abs(st.B[s]);
        if (e[1] > 0.f) {
            Color sum(0.0);
            const Color* b = st.bCoef(s);
            for (int j = 0; j < st.coefSize; ++j) sum += glm::abs(b[j]);
            v += double(e[1]) * sum;
        }
        return maxComponent(st.reflectance(r) * v) * st.tree.area(r);
    }
    static double pairError(const HierarchyState& st, const Interaction& c) {
        const float ep[2] = {c.gPu, c.gPv}, eq[2] = {c.gQu, c.gQv};
        const double a = st.gathers(c.p) ? error(st, c.p, c.q, ep) : 0.0;
        const double b = st.gathers(c.q) ? error(st, c.q, c.p, eq) : 0.0;
        return std::max(a, b);
    }

    /// After p's errors (couplingErrors): p's error alone refines the link,
    /// so q's need not be computed.
    static bool decidedByOneSide(const HierarchyState& st, int r, int s, const float* e) {
        return error(st, r, s, e) > epsilon(st);
    }
    /// Cluster links only; a surface link waits for its coupling.
    static bool refineAfterVisibility(const LinkContext& c) {
        if (!isCluster(c.st, c.p) && !isCluster(c.st, c.q) && c.p != c.q) return false;
        return carried(c.st, c.p, c.q, c.gp, c.gq, c.Fest * c.frac, c.Ap) > epsilon(c.st);
    }
    /// A surface link with its errors in c (GalerkinBasis::couplingErrors).
    static bool refineOnCoupling(const HierarchyState& st, const Interaction& c) {
        return pairError(st, c) > epsilon(st);
    }
    static bool refineEvaluated(const HierarchyState& st, const Interaction& c) {
        if (c.p == c.q || isCluster(st, c.p) || isCluster(st, c.q))
            return carried(st, c.p, c.q, st.gathers(c.p), st.gathers(c.q), double(c.F),
                           st.tree.area(c.p)) > epsilon(st);
        return refineOnCoupling(st, c);
    }
};

}  // namespace hrad::hierarchy
