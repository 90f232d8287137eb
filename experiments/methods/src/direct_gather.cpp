#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/visibility.h>
#include <hrad/core/weighted_visibility.h>
#include <hrad/methods/direct_gather.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrad::methods {
using namespace hrad::hierarchy;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

DirectGather::DirectGather(const Scene& scene, const Visibility& vis, const ElementTree& tree,
                           const LinkSet& links, int rays, int exactShareEmitters)
    : scene_(scene), vis_(vis), tree_(tree), links_(links), rays_(rays),
      exactShareEmitters_(exactShareEmitters) {
    if (rays < 1) throw Error(fmt::format("direct gather: rays must be >= 1 (got {})", rays));
    const std::size_t n = scene.patches.size();
    exitance_.assign(n, Color(0.0));
    emitter_.assign(n, 0);
    for (std::size_t p = 0; p < n; ++p) {
        const Material& m = scene.material(scene.patches[p]);
        if (!m.isEmitter()) continue;
        exitance_[p] = m.exitance();
        emitter_[p] = 1;
        const std::vector<Vec3>& v = scene.patches[p].vertices;
        samplers_.emplace_back(v);
        Vec3 c(0.0);
        for (const Vec3& y : v) c += y;
        c /= double(v.size());
        double r2 = 0.0;
        for (const Vec3& y : v) r2 = std::max(r2, glm::dot(y - c, y - c));
        centroid_.push_back(c);
        radius_.push_back(std::sqrt(r2));
        emitters_.push_back(int(p));
        ++emitterCount_;
    }
}

Color DirectGather::at(int patch, Vec3 x, std::uint64_t seed, DirectGatherCounts& counts) const {
    struct Sampled {
        int patch;
        std::size_t index;  // in emitters_
        double factor;      // Lambert's, NaN until drawn where the weight is estimated
        double weight;      // luminance of the unoccluded contribution
    };
    const Vec3 n = scene_.patches[patch].normal();
    std::vector<Vec3> poly, pts;
    // Per emitter patch: the exact factors of its fully visible links, the
    // area they cover, and whether a link of another class was met.
    struct Seen {
        int patch;
        double exact = 0.0, area = 0.0;
        bool other = false;
        std::uint64_t links = 0;
    };
    // One entry per emitter link first, then folded per emitter patch: a
    // stable sort keeps each patch's links in link order, so every sum is
    // the running total over its links in that order. Looking each link's
    // patch up among those met so far costs the square of the emitters a
    // point's leaf and ancestors link to (a thousand facets of tessellated
    // lamps).
    std::vector<Seen> seen;
    for (int e = tree_.locate(patch, x); e >= 0; e = tree_.parent(e)) {
        if (e + 1 >= int(links_.offset.size())) continue;
        for (std::uint32_t l = links_.offset[e]; l < links_.offset[e + 1]; ++l) {
            const int s = links_.source[l], sp = tree_.patch(s);
            if (sp < 0 || sp == patch || !emitter_[sp]) continue;
            Seen& v = seen.emplace_back(Seen{sp});
            v.area = tree_.area(s);
            if (links_.visibility[l] != std::uint8_t(LinkVisibility::Full)) {
                v.other = true;
                continue;
            }
            tree_.polygon(s, poly);
            const Patch& P = scene_.patches[sp];
            const double F =
                pointPolygonFormFactor(x, n, poly, P.normal(), scene_.material(P).twoSided);
            if (F > 0.0) v.exact = F;
            v.links = 1;
        }
    }
    std::stable_sort(seen.begin(), seen.end(),
                     [](const Seen& a, const Seen& b) { return a.patch < b.patch; });
    std::size_t folded = 0;
    for (std::size_t i = 0; i < seen.size(); ++i) {
        if (folded > 0 && seen[folded - 1].patch == seen[i].patch) {
            Seen& t = seen[folded - 1];
            t.exact += seen[i].exact;
            t.area += seen[i].area;
            t.other = t.other || seen[i].other;
            t.links += seen[i].links;
        } else {
            seen[folded++] = seen[i];
        }
    }
    seen.resize(folded);
    // An emitter whose links to x's leaf are all fully visible and cover it
    // takes their exact factors; any other emitter that x faces (partly
    // visible or hidden links, or links dropped as hidden) is sampled whole.
    Color h(0.0);
    std::vector<Sampled> sampled;
    double total = 0.0;
    // The emitters in patch order, as `seen`: one merge walk over both.
    auto it = seen.cbegin();
    const bool estimate = emitterCount_ > exactShareEmitters_;
    for (std::size_t ei = 0; ei < emitters_.size(); ++ei) {
        const int sp = emitters_[ei];
        if (sp == patch) continue;
        while (it != seen.cend() && it->patch < sp) ++it;
        const Patch& P = scene_.patches[sp];
        if (it != seen.cend() && it->patch == sp && !it->other &&
            it->area >= (1.0 - 1e-9) * P.area) {
            h += exitance_[sp] * it->exact;
            counts.fullLinks += it->links;
            continue;
        }
        const bool twoSided = scene_.material(P).twoSided;
        double F = kNaN, share = kNaN;
        if (estimate) {
            // Far, wholly above x's horizon, x in front: the centroid form.
            const Vec3 d = centroid_[ei] - x;
            const double r2 = glm::dot(d, d), R = radius_[ei];
            const double up = glm::dot(d, n), front = -glm::dot(d, P.normal());
            if (r2 >= kFarRadii * kFarRadii * R * R && up > R &&
                (front > 0.0 || (twoSided && front < 0.0)))
                share = P.area * up * std::abs(front) / (kPi * r2 * r2);
        }
        if (std::isnan(share)) {
            share = F = pointPolygonFormFactor(x, n, P.vertices, P.normal(), twoSided);
            ++counts.factors;
        }
        const double w = luminance(exitance_[sp]) * share;
        if (!(share > 0.0) || !(w > 0.0)) continue;
        sampled.push_back({sp, ei, F, w});
        total += w;
    }
    std::vector<SegmentQuery> q;
    std::vector<std::uint8_t> blocked;
    for (const Sampled& c : sampled) {
        const Patch& P = scene_.patches[c.patch];
        const bool twoSided = scene_.material(P).twoSided;
        const double share = double(rays_) * c.weight / total;
        Rng rng(hashSeed(seed, std::uint64_t(c.patch)));
        int k = 1;
        double scale = 1.0;
        if (share >= 1.0) {
            k = int(std::ceil(share));
        } else {
            if (!(rng.uniform() < share)) {
                ++counts.skippedLinks;
                continue;
            }
            scale = 1.0 / share;
        }
        // An estimated share: Lambert's factor now that the emitter is drawn.
        double factor = c.factor;
        if (std::isnan(factor)) {
            factor = pointPolygonFormFactor(x, n, P.vertices, P.normal(), twoSided);
            ++counts.factors;
        }
        stratifiedPoints(samplers_[c.index], k, rng, pts);
        q.clear();
        for (const Vec3& y : pts) q.push_back({x, y, patch, c.patch});
        blocked.assign(q.size(), 0);
        vis_.occluded(q, blocked);
        counts.rays += q.size();
        ++counts.sampledLinks;
        // The unoccluded factor less the blocked rays' kernel: unbiased
        // before its clamp, where the ratio of kernel sums reads the far
        // part's visibility (the near part, where the kernel peaks, is the
        // least often blocked and the least often sampled) and darkens the
        // sides of boxes amid boxes (issue 11). No ray open: nothing, as a
        // link's peak ray decides (refinement.cpp); the difference would
        // leak light into an umbra by the rays' spread.
        const bool anyOpen = std::find(blocked.begin(), blocked.end(), 0) != blocked.end();
        const double visible =
            anyOpen ? visibleFractionByDifference(q, blocked, n, P.normal(), P.area, factor,
                                                  twoSided)
                    : 0.0;
        h += exitance_[c.patch] * (factor * visible * scale);
    }
    return h;
}

}  // namespace hrad::methods
