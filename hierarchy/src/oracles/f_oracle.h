// The F oracle (Hanrahan and Salzman 1990): refine while either element is
// large as seen from the other.
#pragma once

#include "oracle.h"

#include <algorithm>

namespace hrad::hierarchy {

struct FOracle : OracleDefaults {
    static constexpr Oracle kId = Oracle::F;
    static constexpr std::string_view kName = "f";
    static constexpr bool kSinglePass = true;

    static void check(const HierarchicalOptions& o) { requirePositive(o.fEpsilon, "F epsilon"); }
    /// F_pq or F_qp = F_pq A_p / A_q above fEpsilon.
    static bool refineOnEstimate(const LinkContext& c) {
        return std::max(c.Fest, c.Fest * c.Ap / c.Aq) > c.st.opts.fEpsilon;
    }
};

}  // namespace hrad::hierarchy
