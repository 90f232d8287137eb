// Direct light at a surface point for the final gather of hierarchical-dm,
// with shadow rays only where the hierarchy says the point sees an emitter
// partly (Lischinski, Tampieri and Greenberg 1993, sec. 5, gather over the
// links of the point's leaf and its ancestors).
//
// The links of a leaf and of its ancestors whose sources lie on an emitter
// patch cover that emitter once when none was dropped (Hanrahan et al.
// 1991: refinement splits an initial patch pair's link on either side).
// Per emitter, with E its exitance:
//   - all its links fully visible (the shaft is empty, or all the link's
//     rays arrived) and covering it: E times the sum of Lambert's exact
//     point-to-polygon factors from x to the links' sources, no ray;
//   - otherwise (a link partly visible or hidden, or links dropped as
//     hidden): E times Lambert's factor to the whole emitter times the
//     visible fraction of stratified rays to it by the difference estimator
//     (core/weighted_visibility.h; 0 where no ray is open). A budget of
//     `rays` rays per point is shared among these emitters in proportion to
//     their unoccluded contribution luminance(E) F (importance sampling of
//     the emitters): an emitter whose
//     share m is at least one ray gets ceil(m) rays; one whose share is
//     below one ray gets one ray with probability m and its estimate
//     divided by m (unbiased). So the rays per point stay below 2 * rays
//     however many emitters the point sees partly.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/sampling.h>
#include <hrad/core/scene.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/links.h>

#include <cstdint>
#include <map>
#include <vector>

namespace hrad {
class Visibility;
}

namespace hrad::methods {

/// What a gather spent: rays cast, and the emitter links met by class.
struct DirectGatherCounts {
    std::uint64_t rays = 0;
    std::uint64_t fullLinks = 0;     ///< fully visible emitter links: exact factor, no ray
    std::uint64_t sampledLinks = 0;  ///< emitters sampled with rays
    std::uint64_t skippedLinks = 0;  ///< emitters below one ray's share and not drawn

    DirectGatherCounts& operator+=(const DirectGatherCounts& o) {
        rays += o.rays;
        fullLinks += o.fullLinks;
        sampledLinks += o.sampledLinks;
        skippedLinks += o.skippedLinks;
        return *this;
    }
};

class DirectGather {
  public:
    /// `tree` and `links` are a solved hierarchy's (HierarchicalSolver::
    /// elements() and links(), links sorted by receiver); `rays` (>= 1) is
    /// the budget of shadow rays per point.
    DirectGather(const Scene& scene, const Visibility& vis, const hierarchy::ElementTree& tree,
                 const hierarchy::LinkSet& links, int rays);

    /// Direct irradiance at surface point x of `patch` from every emitter
    /// linked to x's leaf or its ancestors (B = E + rho H takes it as part of
    /// H). Rays are seeded by `seed` and the source element, so the result
    /// does not depend on the thread that computes it.
    Color at(int patch, Vec3 x, std::uint64_t seed, DirectGatherCounts& counts) const;

    /// Emitter patches of the scene.
    int emitterCount() const { return emitterCount_; }

  private:
    const Scene& scene_;
    const Visibility& vis_;
    const hierarchy::ElementTree& tree_;
    const hierarchy::LinkSet& links_;
    int rays_;
    int emitterCount_ = 0;
    std::vector<Color> exitance_;             ///< per patch; zero for non-emitters
    std::vector<std::uint8_t> emitter_;       ///< per patch
    std::vector<int> emitters_;               ///< the emitter patches, ascending
    std::map<int, PolygonSampler> samplers_;  ///< per emitter patch
};

}  // namespace hrad::methods
