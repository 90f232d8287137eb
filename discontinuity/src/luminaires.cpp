// Luminaires: the emitter patches of one material that share edges, one
// source for the wedges (discontinuity_impl.h, Luminaire).
#include "discontinuity_impl.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>

namespace hrad::dm {

std::uint64_t Luminaire::features(const SceneTopology& topo) const {
    if (patches.size() == 1)  // traceEmitterWedges: every corner and side of the polygon
        return topo.patchVertex[std::size_t(patches.front())].size() *
               (topo.edges.size() + topo.position.size());
    return vertices.size() * topo.edges.size() + edges.size() * topo.position.size();
}

std::vector<Luminaire> groupLuminaires(const Scene& scene, const SceneTopology& topo,
                                       std::span<const int> emitters,
                                       std::vector<int>& luminaireOf) {
    // Union-find over the positions in `emitters`.
    const int n = int(emitters.size());
    std::vector<int> slot(scene.patches.size(), -1);
    std::vector<int> parent(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) slot[std::size_t(emitters[std::size_t(i)])] = i;
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int i) {
        while (parent[std::size_t(i)] != i)
            i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
        return i;
    };
    for (int i = 0; i < n; ++i) {
        const int p = emitters[std::size_t(i)];
        for (int e : topo.patchEdge[std::size_t(p)])
            for (int f : topo.edges[std::size_t(e)].faces) {
                const int j = slot[std::size_t(f)];
                if (j < 0 || scene.patches[std::size_t(f)].material !=
                                 scene.patches[std::size_t(p)].material)
                    continue;
                const int a = find(i), b = find(j);
                if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
            }
    }
    // One luminaire per root, in the order of its first member.
    std::vector<int> index(std::size_t(n), -1);
    std::vector<Luminaire> out;
    for (int i = 0; i < n; ++i) {
        const int r = find(i);
        if (index[std::size_t(r)] < 0) {
            index[std::size_t(r)] = int(out.size());
            out.emplace_back();
        }
        Luminaire& l = out[std::size_t(index[std::size_t(r)])];
        const int p = emitters[std::size_t(i)];
        l.patches.push_back(p);
        l.power += luminance(scene.exitance(p)) * scene.patches[std::size_t(p)].area;
    }
    std::vector<int> order(out.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return out[std::size_t(a)].power > out[std::size_t(b)].power; });
    std::vector<Luminaire> sorted;
    sorted.reserve(out.size());
    for (int i : order) sorted.push_back(std::move(out[std::size_t(i)]));

    luminaireOf.assign(scene.patches.size(), -1);
    for (std::size_t li = 0; li < sorted.size(); ++li) {
        Luminaire& l = sorted[li];
        for (int p : l.patches) luminaireOf[std::size_t(p)] = int(li);
        // Its welded vertices and edges, each with its facets, in first-seen order.
        std::vector<std::pair<int, int>> vs, es;  // (welded id, facet)
        for (int p : l.patches) {
            for (int v : topo.patchVertex[std::size_t(p)]) vs.emplace_back(v, p);
            for (int e : topo.patchEdge[std::size_t(p)]) es.emplace_back(e, p);
        }
        auto collect = [](const std::vector<std::pair<int, int>>& items, std::vector<int>& ids,
                          std::vector<std::vector<int>>& facets) {
            std::unordered_map<int, std::size_t> at;
            for (const auto& [id, p] : items) {
                auto [it, inserted] = at.try_emplace(id, ids.size());
                if (inserted) {
                    ids.push_back(id);
                    facets.emplace_back();
                }
                auto& f = facets[it->second];
                if (std::find(f.begin(), f.end(), p) == f.end()) f.push_back(p);
            }
        };
        collect(vs, l.vertices, l.vertexFacets);
        collect(es, l.edges, l.edgeFacets);
    }
    return sorted;
}

}  // namespace hrad::dm
