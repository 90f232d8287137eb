// Driver of the discontinuity computation and the per-patch views of its result.
#include "discontinuity_impl.h"

#include <hrad/core/log.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace hrad::dm {

std::int64_t DiscontinuitySet::segmentCount() const {
    std::int64_t n = 0;
    for (const auto& v : perPatch) n += std::int64_t(v.size());
    return n;
}

std::vector<DiscontinuitySegment> DiscontinuitySet::all() const {
    std::vector<DiscontinuitySegment> out;
    out.reserve(std::size_t(segmentCount()));
    for (const auto& v : perPatch) out.insert(out.end(), v.begin(), v.end());
    return out;
}

namespace {

DiscontinuitySet compute(const Scene& scene, const DiscontinuityOptions& options, bool wedges) {
    const auto start = std::chrono::steady_clock::now();
    DiscontinuitySet set;
    set.perPatch.resize(scene.patches.size());
    if (scene.patches.empty()) return set;
    const double tol = options.relTolerance * scene.diameter();
    const dm::SceneTopology topo = [&] {
        ProgressReporter report(options.progress, "discontinuities (topology)",
                                scene.patches.size(), "patches");
        return dm::buildTopology(scene, tol, report);
    }();
    const PatchBvh bvh(scene);
    auto& stats = set.stats;
    if (options.contacts) {
        ProgressReporter report(options.progress, "discontinuities (contacts)",
                                scene.patches.size(), "patches");
        dm::findContacts(scene, topo, bvh, tol, set.perPatch, stats, report);
    }
    if (wedges) {
        std::vector<int> emitters;
        for (int p = 0; p < int(scene.patches.size()); ++p)
            if (scene.material(scene.patches[p]).isEmitter()) emitters.push_back(p);
        auto power = [&](int p) { return luminance(scene.exitance(p)) * scene.patches[p].area; };
        std::stable_sort(emitters.begin(), emitters.end(),
                         [&](int a, int b) { return power(a) > power(b); });
        // The facets of a tessellated lamp are one source (Luminaire).
        std::vector<int> luminaireOf;
        std::vector<Luminaire> luminaires = groupLuminaires(scene, topo, emitters, luminaireOf);
        if (options.maxEmitters > 0 && int(luminaires.size()) > options.maxEmitters) {
            for (std::size_t i = std::size_t(options.maxEmitters); i < luminaires.size(); ++i)
                for (int p : luminaires[i].patches) luminaireOf[std::size_t(p)] = -1;
            luminaires.resize(std::size_t(options.maxEmitters));
        }
        // Each emitter vertex meets every occluder edge (VE wedges), each
        // emitter edge every occluder vertex (EV wedges).
        std::uint64_t features = 0;
        for (const Luminaire& l : luminaires) features += l.features(topo);
        const FeatureEmitters selection = selectFeatureEmitters(scene, topo, luminaires, options);
        ProgressReporter report(options.progress, "discontinuities (wedges)", features, "features");
        for (std::size_t i = 0; i < luminaires.size(); ++i) {
            ++stats.emitters;
            const Luminaire& l = luminaires[i];
            if (l.patches.size() == 1) {
                dm::traceEmitterWedges(scene, topo, bvh, l.patches.front(), int(i), selection,
                                       options, tol, set.perPatch, stats, report);
            } else {
                stats.luminaireFacets += std::int64_t(l.patches.size());
                dm::traceLuminaireWedges(scene, topo, bvh, l, luminaireOf, int(i), selection,
                                         options, tol, set.perPatch, stats, report);
            }
        }
    }
    // Significance and length order the segments in steps of 1e-9 of the
    // largest significance and of the scene diameter: congruent segments
    // (translates of one shadow edge) and emitters of equal power differ by
    // rounding alone, and differently at every scale of the input; as equals
    // they keep the order in which they were traced, so that rounding never
    // decides the order in which the element trees are split.
    double topSignificance = 0.0;
    for (const auto& segs : set.perPatch)
        for (const auto& s : segs)
            if (s.order > 0) topSignificance = std::max(topSignificance, s.significance);
    const double diameter = scene.diameter();
    auto step = [](double v, double unit) {
        return unit > 0.0 ? std::llround(v / unit * 1e9) : 0LL;
    };
    for (auto& segs : set.perPatch) {
        std::stable_sort(segs.begin(), segs.end(), [&](const auto& a, const auto& b) {
            if (a.order == 0 || b.order == 0) return a.order == 0 && b.order != 0;
            const auto sa = step(a.significance, topSignificance),
                       sb = step(b.significance, topSignificance);
            if (sa != sb) return sa > sb;
            return step(a.length(), diameter) > step(b.length(), diameter);
        });
        if (options.maxSegmentsPerPatch > 0) {
            const auto firstWedge =
                std::find_if(segs.begin(), segs.end(), [](const auto& s) { return s.order > 0; });
            const std::size_t keep =
                std::size_t(firstWedge - segs.begin()) + std::size_t(options.maxSegmentsPerPatch);
            if (segs.size() > keep) {
                stats.segmentsSkipped += std::int64_t(segs.size() - keep);
                segs.resize(keep);
            }
        }
        for (const auto& s : segs) ++stats.segmentsByOrder[s.order];
    }
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return set;
}

}  // namespace

DiscontinuitySet computeDiscontinuities(const Scene& scene, const DiscontinuityOptions& options) {
    return compute(scene, options, options.wedges);
}

DiscontinuitySet computeContacts(const Scene& scene, const DiscontinuityOptions& options) {
    return compute(scene, options, false);
}

std::vector<SupportingLine> supportingLines(const Scene& scene, const DiscontinuitySet& set,
                                            int patch, double relTolerance) {
    std::vector<SupportingLine> lines;
    if (patch < 0 || patch >= int(set.perPatch.size())) return lines;
    const Patch& p = scene.patches[patch];
    double size = 0;
    for (const Vec2& a : p.local)
        for (const Vec2& b : p.local) size = std::max(size, glm::length(a - b));
    const double tol = relTolerance * size;
    const auto& segs = set.perPatch[patch];
    for (std::size_t i = 0; i < segs.size(); ++i) {
        const Vec2 d = segs[i].b - segs[i].a;
        const double len = glm::length(d);
        if (len <= tol) continue;
        SupportingLine l;
        l.normal = Vec2(-d.y, d.x) / len;
        l.offset = glm::dot(l.normal, segs[i].a);
        l.order = segs[i].order;
        l.significance = segs[i].significance;
        l.segment = int(i);
        const bool repeat = std::any_of(lines.begin(), lines.end(), [&](const SupportingLine& o) {
            return std::abs(o.side(segs[i].a)) <= tol && std::abs(o.side(segs[i].b)) <= tol;
        });
        if (!repeat) lines.push_back(l);
    }
    return lines;
}

}  // namespace hrad::dm
