// Internal: the refinement oracle as a policy (pbrt-v4 style static
// dispatch, no virtual call per link). An oracle is a stateless type with
// the hooks below; the refinement loop is instantiated once per oracle and
// the one the options name is chosen once per pass, outside the parallel
// loop (withOracle in oracles.h). A new oracle is one header in this folder
// plus a line in oracles.h and a value of the Oracle enum.
#pragma once

#include <hrad/core/error.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include <string_view>

namespace hrad::hierarchy {

/// What an oracle may read about the interaction {p, q} being evaluated.
/// Filled in stages: each hook sees the fields of its stage and the earlier
/// ones.
struct LinkContext {
    const HierarchyState& st;
    int p = -1, q = -1;
    double Ap = 0.0, Aq = 0.0;    ///< element areas
    bool gp = false, gq = false;  ///< does p (q) gather
    /// Stage estimate: F_pq from the five-sample rule on the smaller side.
    double Fest = 0.0;
    /// Stage beforeVisibility: range of the unoccluded point factor to q
    /// over p, and to p over q (widened to the conservative range for that
    /// bound variant).
    double ploLo = 0.0, ploHi = 0.0, qloLo = 0.0, qloHi = 0.0;
    /// Stage afterVisibility: the visible fraction from the shadow rays, and
    /// (when the state keeps link ranges) the ranges with visibility.
    double frac = 0.0;
    double loP = 0.0, hiP = 0.0, loQ = 0.0, hiQ = 0.0;
};

/// For an oracle's check(): throws Error unless `value` is positive.
inline void requirePositive(double value, std::string_view what) {
    if (!(value > 0.0))
        throw Error(
            fmt::format("hierarchical radiosity: {} must be positive (got {})", what, value));
}

/// Defaults of every hook; an oracle derives from it and hides what it
/// needs. A `refine*` hook returns true when the link is too coarse, and the
/// refinement then splits the larger splittable side (or accepts when
/// neither may split).
struct OracleDefaults {
    /// Geometry only: one refine-solve pass suffices (nothing the solve
    /// changes is read).
    static constexpr bool kSinglePass = false;
    /// Radiosity bounds B_lo <= B <= B_hi are part of the solve.
    static constexpr bool kSolvesBounds = false;
    /// A Galerkin basis's accepted surface link is judged by its coupling
    /// (refineOnCoupling), after its F and visibility are known; such an
    /// oracle also has decidedByOneSide (GalerkinBasis::StopAfterP).
    static constexpr bool kJudgesCoupling = false;
    /// Throws Error on bad values of the oracle's own options.
    static void check(const HierarchicalOptions&) {}
    /// Does the oracle read radiosity bounds between passes (so that they
    /// must be solved after every pass)?
    static bool readsBoundsBetweenPasses(const HierarchicalOptions&) { return false; }

    /// After the five-sample estimate of the form factor, before anything
    /// else is computed.
    static bool refineOnEstimate(const LinkContext&) { return false; }
    /// With the unoccluded ranges, before any shadow ray.
    static bool refineBeforeVisibility(const LinkContext&) { return false; }
    /// With the visible fraction and the link ranges.
    static bool refineAfterVisibility(const LinkContext&) { return false; }
    /// On an interaction evaluated in an earlier pass, with the current
    /// solution (the stored F and ranges, no geometry).
    static bool refineEvaluated(const HierarchyState&, const Interaction&) { return false; }
    /// With kJudgesCoupling: on a new surface link whose F, vis and
    /// coupling errors (GalerkinBasis::couplingErrors, in gPu..gQv) are set.
    static bool refineOnCoupling(const HierarchyState&, const Interaction&) { return false; }
};

}  // namespace hrad::hierarchy
