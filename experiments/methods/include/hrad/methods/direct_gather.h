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
// Among many emitters (more than kExactShareEmitters, as the facets of
// tessellated lamps) the shares of the distant ones, wholly above x's
// horizon with x in front of them, are by their centroid's point factor
// A cos cos / (pi r^2) rather than Lambert's: Lambert's factor, with an
// arc tangent per edge, is then evaluated only for the emitters drawn. The
// estimate is positive wherever the factor is, so the draw stays unbiased
// (the drawn emitter's estimate is its exact factor over the probability
// it was drawn with, whatever that was); it only moves the rays among the
// emitters, by the centroid form's error, O((R / r)^2) for an emitter of
// radius R at distance r >= kFarRadii R.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/sampling.h>
#include <hrad/core/scene.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/links.h>

#include <cstdint>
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
    std::uint64_t factors = 0;       ///< Lambert's factors to whole emitters evaluated

    DirectGatherCounts& operator+=(const DirectGatherCounts& o) {
        rays += o.rays;
        fullLinks += o.fullLinks;
        sampledLinks += o.sampledLinks;
        skippedLinks += o.skippedLinks;
        factors += o.factors;
        return *this;
    }
};

class DirectGather {
  public:
    /// With at most this many emitters every share is by Lambert's factor.
    static constexpr int kExactShareEmitters = 8;
    /// The centroid estimate of a share stands in from this many emitter
    /// radii away.
    static constexpr double kFarRadii = 4.0;

    /// `tree` and `links` are a solved hierarchy's (HierarchicalSolver::
    /// elements() and links(), links sorted by receiver); `rays` (>= 1) is
    /// the budget of shadow rays per point. With more than
    /// `exactShareEmitters` emitters the distant ones' shares are estimated
    /// (see the file comment).
    DirectGather(const Scene& scene, const Visibility& vis, const hierarchy::ElementTree& tree,
                 const hierarchy::LinkSet& links, int rays,
                 int exactShareEmitters = kExactShareEmitters);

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
    int exactShareEmitters_;
    int emitterCount_ = 0;
    std::vector<Color> exitance_;             ///< per patch; zero for non-emitters
    std::vector<std::uint8_t> emitter_;       ///< per patch
    std::vector<int> emitters_;               ///< the emitter patches, ascending
    std::vector<PolygonSampler> samplers_;    ///< per emitter of emitters_
    std::vector<Vec3> centroid_;              ///< per emitter of emitters_
    std::vector<double> radius_;              ///< per emitter: farthest vertex from the centroid
};

}  // namespace hrad::methods
