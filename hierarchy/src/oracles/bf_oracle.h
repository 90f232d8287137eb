// The BF oracle (Hanrahan, Salzman and Aupperle 1991, sec. 3): refine while
// the power a link carries, the larger direction F_pq A_p max(B_p, B_q),
// exceeds bfEpsilon times the emitted power.
#pragma once

#include "oracle.h"

#include <algorithm>

namespace hrad::hierarchy {

struct BFOracle : OracleDefaults {
    static constexpr Oracle kId = Oracle::BF;
    static constexpr std::string_view kName = "bf";

    static void check(const HierarchicalOptions& o) { requirePositive(o.bfEpsilon, "BF epsilon"); }
    /// The larger radiosity a gathering side receives from the other.
    static double sourceRadiosity(const HierarchyState& st, int p, int q, bool gp, bool gq) {
        return std::max(gp ? maxComponent(st.B[q]) : 0.0, gq ? maxComponent(st.B[p]) : 0.0);
    }
    static bool refineAfterVisibility(const LinkContext& c) {
        const double b = sourceRadiosity(c.st, c.p, c.q, c.gp, c.gq);
        return b * c.Fest * c.frac * c.Ap > c.st.opts.bfEpsilon * c.st.powerScale;
    }
    static bool refineEvaluated(const HierarchyState& st, const Interaction& c) {
        const double b = sourceRadiosity(st, c.p, c.q, st.gathers(c.p), st.gathers(c.q));
        return b * double(c.F) * st.tree.area(c.p) > st.opts.bfEpsilon * st.powerScale;
    }
};

}  // namespace hrad::hierarchy
