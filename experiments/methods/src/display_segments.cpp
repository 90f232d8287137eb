#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/display_segments.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hrad::methods {
using namespace hrad::hierarchy;
using namespace hrad::dm;

namespace {

/// Whether segment `s` of patch `P` (id p) stays: see selectDisplaySegments.
bool keepSegment(const HierarchicalSolver& solver, const Patch& P, int p,
                 const DiscontinuitySegment& s, double jump, double offset, double mean) {
    if (s.order == 0 || !(jump > 0.0)) return true;
    const Vec2 d = s.b - s.a;
    const double len = glm::length(d);
    if (!(len > 0.0)) return true;
    for (int k = 1; k <= 3; ++k) {
        const Vec2 m = s.a + (0.25 * k) * d;
        const Vec2 side = Vec2(-d.y, d.x) * (offset / len);
        const double l0 = luminance(solver.radiosityAt(p, P.frame.toWorld(m + side)));
        const double l1 = luminance(solver.radiosityAt(p, P.frame.toWorld(m - side)));
        if (std::abs(l0 - l1) > jump * std::max({l0, l1, 0.25 * mean})) return true;
    }
    return false;
}

}  // namespace

DiscontinuitySet selectDisplaySegments(const Scene& scene, const DiscontinuitySet& set,
                                       const HierarchicalSolver& solver, double jump,
                                       DisplaySegmentCounts& counts) {
    DiscontinuitySet out;
    out.stats = set.stats;
    out.perPatch.resize(set.perPatch.size());
    const ElementTree& tree = solver.elements();
    const auto B = solver.radiosity();
    // Far enough from the line to land in the leaf on each side, well
    // inside the smallest elements the refinement makes.
    const double offset = 1e-5 * scene.diameter();
    // In parallel over patches and, within a patch, over its segments (each
    // writes its own flag; the kept ones are then listed in their order): a
    // room of 10^5 polygons has 2.4M segments, most of them on the floor,
    // each up to six descents of its patch's tree, which took tens of
    // seconds on one core.
    const std::size_t np = set.perPatch.size();
    std::vector<DisplaySegmentCounts> perPatch(np);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, np, 16), [&](const auto& r) {
        std::vector<std::uint8_t> keep;
        for (std::size_t p = r.begin(); p != r.end(); ++p) {
            const auto& segs = set.perPatch[p];
            if (segs.empty()) continue;
            const Patch& P = scene.patches[p];
            double mean = 0.0, area = 0.0;
            for (const int e : tree.patchLeaves(int(p))) {
                mean += tree.area(e) * luminance(B[e]);
                area += tree.area(e);
            }
            mean = area > 0.0 ? mean / area : 0.0;
            keep.assign(segs.size(), 0);
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, segs.size(), 256),
                              [&](const auto& q) {
                                  for (std::size_t i = q.begin(); i != q.end(); ++i)
                                      keep[i] = keepSegment(solver, P, int(p), segs[i], jump,
                                                            offset, mean);
                              });
            for (std::size_t i = 0; i < segs.size(); ++i) {
                if (keep[i]) {
                    out.perPatch[p].push_back(segs[i]);
                    ++perPatch[p].kept;
                } else {
                    ++perPatch[p].dropped;
                }
            }
        }
    });
    for (const DisplaySegmentCounts& c : perPatch) {
        counts.kept += c.kept;
        counts.dropped += c.dropped;
    }
    return out;
}

}  // namespace hrad::methods
