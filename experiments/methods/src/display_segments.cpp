#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/display_segments.h>

#include <algorithm>
#include <cmath>

namespace hrad::methods {
using namespace hrad::hierarchy;
using namespace hrad::dm;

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
    for (std::size_t p = 0; p < set.perPatch.size(); ++p) {
        const auto& segs = set.perPatch[p];
        if (segs.empty()) continue;
        const Patch& P = scene.patches[p];
        double mean = 0.0, area = 0.0;
        for (const int e : tree.patchLeaves(int(p))) {
            mean += tree.area(e) * luminance(B[e]);
            area += tree.area(e);
        }
        mean = area > 0.0 ? mean / area : 0.0;
        for (const DiscontinuitySegment& s : segs) {
            bool keep = s.order == 0 || !(jump > 0.0);
            const Vec2 d = s.b - s.a;
            const double len = glm::length(d);
            if (!(len > 0.0)) keep = true;
            for (int k = 1; k <= 3 && !keep; ++k) {
                const Vec2 m = s.a + (0.25 * k) * d;
                const Vec2 side = Vec2(-d.y, d.x) * (offset / len);
                const double l0 = luminance(solver.radiosityAt(int(p), P.frame.toWorld(m + side)));
                const double l1 = luminance(solver.radiosityAt(int(p), P.frame.toWorld(m - side)));
                keep = std::abs(l0 - l1) > jump * std::max({l0, l1, 0.25 * mean});
            }
            if (keep) {
                out.perPatch[p].push_back(s);
                ++counts.kept;
            } else {
                ++counts.dropped;
            }
        }
    }
    return out;
}

}  // namespace hrad::methods
