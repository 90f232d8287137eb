// Which emitters cast wedges at which occluder features: the emitters that
// light the feature most, so that tens of emitters do not multiply the
// wedges (and the segments, element splits and display vertices after them)
// by their count. A wedge of emitter L through a feature bounds L's shadow;
// across it the irradiance changes by at most L's unoccluded part, so an
// emitter that gives the feature little of its direct light moves little
// with its shadow edges there.
#include "discontinuity_impl.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hrad::dm {

double emitterReach(const Patch& emitter, bool twoSided, Vec3 x) {
    const Vec3 d = x - emitter.centroid;
    const double r2 = glm::dot(d, d);
    if (!(r2 > 0.0)) return 1.0;
    double c = glm::dot(emitter.normal(), d) / std::sqrt(r2);
    if (twoSided) c = std::abs(c);
    if (!(c > 0.0)) return 0.0;
    // The factor of a disc of the emitter's area facing x on its axis,
    // A / (pi r^2 + A), times the emitter's cosine towards x: at most 1 near
    // the emitter, A cos / (pi r^2) far from it.
    return emitter.area * c / (kPi * r2 + emitter.area);
}

FeatureEmitters selectFeatureEmitters(const Scene& scene, const SceneTopology& topo,
                                      std::span<const Luminaire> emitters,
                                      const DiscontinuityOptions& options) {
    FeatureEmitters sel;
    const int k = options.emittersPerFeature;
    if (k <= 0 || int(emitters.size()) <= 1 ||
        (k >= int(emitters.size()) && !(options.emitterShare > 0.0)))
        return sel;  // every emitter at every feature
    sel.perFeature = k;
    const std::size_t ne = topo.edges.size(), nv = topo.position.size();
    sel.edges.assign(ne * std::size_t(k), -1);
    sel.vertices.assign(nv * std::size_t(k), -1);
    // Per facet of every luminaire: its patch, exitance and sidedness.
    struct Facet {
        const Patch* patch;
        double exitance;
        bool twoSided;
    };
    std::vector<std::vector<Facet>> facets(emitters.size());
    for (std::size_t i = 0; i < emitters.size(); ++i)
        for (int p : emitters[i].patches) {
            const Patch& L = scene.patches[std::size_t(p)];
            facets[i].push_back({&L, luminance(scene.exitance(p)), scene.material(L).twoSided});
        }
    auto choose = [&](std::span<const Vec3> at, int* out) {
        std::vector<double> c(emitters.size(), 0.0);
        double total = 0.0;
        for (std::size_t i = 0; i < emitters.size(); ++i) {
            for (const Vec3& x : at) {
                double r = 0.0;
                for (const Facet& f : facets[i])
                    r += f.exitance * emitterReach(*f.patch, f.twoSided, x);
                c[i] = std::max(c[i], r);
            }
            total += c[i];
        }
        std::vector<int> order(emitters.size());
        std::iota(order.begin(), order.end(), 0);
        const std::size_t m = std::min(order.size(), std::size_t(k));
        std::partial_sort(order.begin(), order.begin() + std::ptrdiff_t(m), order.end(),
                          [&](int a, int b) { return c[a] > c[b] || (c[a] == c[b] && a < b); });
        for (std::size_t j = 0; j < m; ++j) {
            const int i = order[j];
            if (!(c[i] > 0.0) || (j > 0 && c[i] < options.emitterShare * total)) break;
            out[j] = i;
        }
    };
    tbb::parallel_for(std::size_t(0), ne, [&](std::size_t e) {
        const Vec3 a = topo.position[topo.edges[e].v0], b = topo.position[topo.edges[e].v1];
        const Vec3 pts[3] = {a, b, 0.5 * (a + b)};
        choose(pts, sel.edges.data() + e * std::size_t(k));
    });
    tbb::parallel_for(std::size_t(0), nv, [&](std::size_t v) {
        choose(std::span<const Vec3>(&topo.position[v], 1),
               sel.vertices.data() + v * std::size_t(k));
    });
    return sel;
}

namespace {
bool listed(const std::vector<int>& lists, int k, std::size_t feature, int emitterIndex) {
    const int* l = lists.data() + feature * std::size_t(k);
    return std::find(l, l + k, emitterIndex) != l + k;
}
}  // namespace

bool FeatureEmitters::edge(std::size_t e, int emitterIndex) const {
    return perFeature == 0 || listed(edges, perFeature, e, emitterIndex);
}
bool FeatureEmitters::vertex(std::size_t v, int emitterIndex) const {
    return perFeature == 0 || listed(vertices, perFeature, v, emitterIndex);
}

}  // namespace hrad::dm
