// What the hierarchy hands to the outside: the leaf mesh as a crack-free
// MeshSolution, the links as line cells, and the run's statistics.
#include <hrad/core/peak_memory.h>
#include <hrad/core/polygon.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/core/vertex_weld.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include "bases/bases.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hrad::hierarchy {

std::vector<Color> HierarchyState::linearVertexRadiosity(const MeshSolution& sol,
                                                         const std::vector<int>& leaves) const {
    std::vector<Color> out;
    withBasis(opts, [&](auto basis) { out = vertexRadiosity<decltype(basis)>(sol, leaves); });
    return out;
}

template <class Basis>
std::vector<Color> HierarchyState::vertexRadiosity(const MeshSolution& sol,
                                                   const std::vector<int>& leaves) const {
    // The irradiance pushed down to every element about its centroid (as the
    // solve pushes it), root to leaves.
    std::vector<typename Basis::Down> down(std::size_t(tree.size()));
    for (int e = 0; e < tree.size(); ++e) {  // parents have smaller ids
        const int par = tree.parent(e);
        down[e] = Basis::own(*this, e);
        if (par >= 0) down[e] = Basis::inherit(*this, e, down[e], down[par], local[e] - local[par]);
    }
    std::vector<Color> sum(sol.vertices.size(), Color(0.0));
    std::vector<double> w(sol.vertices.size(), 0.0);
    for (std::size_t li = 0; li < leaves.size(); ++li) {
        const int e = leaves[li];
        const Frame& f = frame(e);
        const double a = tree.area(e);
        if (isHidden(e)) {  // its corners are its own (leafSolution)
            for (std::uint32_t k = sol.cornerOffset[li]; k < sol.cornerOffset[li + 1]; ++k) {
                sum[sol.corners[k]] += a * B[e];
                w[sol.corners[k]] += a;
            }
            continue;
        }
        for (std::uint32_t k = sol.cornerOffset[li]; k < sol.cornerOffset[li + 1]; ++k) {
            const std::uint32_t v = sol.corners[k];
            const Color hv =
                glm::max(Basis::atPoint(*this, e, down[e], f.toLocal(sol.vertices[v])), Color(0.0));
            sum[v] += a * (emission(e) + reflectance(e) * hv);
            w[v] += a;
        }
    }
    for (std::size_t v = 0; v < sum.size(); ++v)
        if (w[v] > 0.0) sum[v] /= w[v];
    return sum;
}

MeshSolution HierarchyState::leafSolution(bool withStats) const {
    MeshSolution sol;
    sol.method = "hierarchical";
    const std::vector<int> leaves = tree.leaves();
    const Bounds3 box = scene.bounds();
    const double tol = 1e-7 * diameter;
    VertexWelder welder(tol, box.lo);
    // Vertices are shared (and T-vertices resolved) within a smoothing
    // group only, so the vertex radiosity is continuous where the radiosity
    // is, and not averaged across creases or the edge of a light.
    const std::vector<int> group = smoothingGroups(scene, 1e-7);
    std::vector<std::uint32_t> firstCorner{0}, cornerIds, ea, eb;
    std::vector<Vec3> poly;
    for (int e : leaves) {
        tree.polygon(e, poly);
        const std::size_t base = cornerIds.size();
        // A hidden leaf (HierarchyState::hidden) shares no vertex: those on
        // the contact line are the exposed floor's alone, as its zero
        // radiosity is not theirs.
        const int g = isHidden(e) ? -1 - e : group[tree.patch(e)];
        for (const Vec3& p : poly) cornerIds.push_back(welder.weld(p, g));
        const std::size_t m = cornerIds.size() - base;
        for (std::size_t i = 0; i < m; ++i) {
            ea.push_back(cornerIds[base + i]);
            eb.push_back(cornerIds[base + (i + 1) % m]);
        }
        firstCorner.push_back(std::uint32_t(cornerIds.size()));
    }
    const std::vector<PointOnEdge> tv =
        findPointsOnEdges(welder.points(), welder.groups(), ea, eb, box.lo, tol);

    sol.vertices = welder.takePoints();
    sol.cornerOffset.assign(1, 0);
    std::size_t k = 0;
    // Edge ids follow corner ids: edge j starts at corner j.
    for (std::size_t li = 0; li < leaves.size(); ++li) {
        const int e = leaves[li];
        for (std::uint32_t j = firstCorner[li]; j < firstCorner[li + 1]; ++j) {
            sol.corners.push_back(cornerIds[j]);
            while (k < tv.size() && tv[k].edge < j) ++k;
            while (k < tv.size() && tv[k].edge == j) sol.corners.push_back(tv[k++].point);
        }
        sol.cornerOffset.push_back(std::uint32_t(sol.corners.size()));
        sol.patch.push_back(tree.patch(e));
        sol.level.push_back(tree.level(e));
        sol.area.push_back(tree.area(e));
        sol.radiosity.push_back(B[e]);
    }

    // Links gathered by each leaf: its own and its ancestors'.
    std::vector<double> gathered(leaves.size());
    for (std::size_t li = 0; li < leaves.size(); ++li) {
        double n = 0.0;
        for (int e = leaves[li]; e >= 0; e = tree.parent(e))
            n += double(links.offset[e + 1] - links.offset[e]);
        gathered[li] = n;
    }
    sol.extraCellData.push_back(DataArray::scalar("links_gathered", std::move(gathered)));
    if (!hidden.empty()) {
        std::vector<double> h(leaves.size());
        for (std::size_t li = 0; li < leaves.size(); ++li) h[li] = isHidden(leaves[li]) ? 1.0 : 0.0;
        sol.extraCellData.push_back(DataArray::scalar("hidden", std::move(h)));
    }
    std::vector<double> ids(leaves.begin(), leaves.end());
    sol.extraCellData.push_back(DataArray::scalar("element_id", std::move(ids)));
    if (boundsSolved) {
        std::vector<Color> lo, hi;
        for (int e : leaves) {
            lo.push_back(Blo[e]);
            hi.push_back(Bhi[e]);
        }
        sol.extraCellData.push_back(DataArray::colors("radiosity_lower", lo));
        sol.extraCellData.push_back(DataArray::colors("radiosity_upper", hi));
    }
    sol.vertexRadiosity = linearVertexRadiosity(sol, leaves);
    if (withStats) sol.stats = statsJson();
    sol.convergence = {.residual = residualValue,
                       .relativeImbalance = energyValue.relativeImbalance};
    return sol;
}

PolyData HierarchyState::linksPolyData() const {
    PolyData pd;
    pd.lines = true;
    const std::size_t n = links.size();
    pd.points.resize(2 * n);
    pd.connectivity.resize(2 * n);
    pd.offsets.resize(n + 1);
    std::vector<double> ff(n), rl(n), sl(n), vis(n), rid(n), sid(n), ra(n), sa(n);
    std::vector<Color> transport(n);
    // Each link's line and values at its own index: the same file for any
    // thread count.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            const int r = links.receiver[i], s = links.source[i];
            pd.points[2 * i] = tree.centroid(r);
            pd.points[2 * i + 1] = tree.centroid(s);
            pd.connectivity[2 * i] = std::uint32_t(2 * i);
            pd.connectivity[2 * i + 1] = std::uint32_t(2 * i + 1);
            pd.offsets[i + 1] = std::uint32_t(2 * i + 2);
            ff[i] = links.formFactor[i];
            transport[i] = double(links.formFactor[i]) * B[s];
            rl[i] = tree.level(r);
            sl[i] = tree.level(s);
            rid[i] = r;
            sid[i] = s;
            ra[i] = tree.area(r);
            sa[i] = tree.area(s);
            vis[i] = links.visibility[i];
        }
    });
    pd.cellData.push_back(DataArray::scalar("form_factor", std::move(ff)));
    pd.cellData.push_back(DataArray::colors("transport", transport));
    pd.cellData.push_back(DataArray::scalar("receiver_level", std::move(rl)));
    pd.cellData.push_back(DataArray::scalar("source_level", std::move(sl)));
    pd.cellData.push_back(DataArray::scalar("visibility", std::move(vis)));
    if (tree.clusterCount() > 0) {
        std::vector<double> rc(n), sc(n);
        for (std::size_t i = 0; i < n; ++i) {
            rc[i] = tree.kind(links.receiver[i]) == ElementTree::Kind::Cluster;
            sc[i] = tree.kind(links.source[i]) == ElementTree::Kind::Cluster;
        }
        pd.cellData.push_back(DataArray::scalar("receiver_cluster", std::move(rc)));
        pd.cellData.push_back(DataArray::scalar("source_cluster", std::move(sc)));
    }
    // Element ids of the hierarchy, as `element_id` of mesh.vtp's leaves:
    // threshold receiver_id to one leaf's id to see its links.
    pd.cellData.push_back(DataArray::scalar("receiver_id", std::move(rid)));
    pd.cellData.push_back(DataArray::scalar("source_id", std::move(sid)));
    // Element areas: reciprocity A_r F_rs = A_s F_sr can be checked from the file.
    pd.cellData.push_back(DataArray::scalar("receiver_area", std::move(ra)));
    pd.cellData.push_back(DataArray::scalar("source_area", std::move(sa)));
    return pd;
}

nlohmann::json HierarchyState::statsJson() const {
    using nlohmann::json;
    json j;
    j["method"] = "hierarchical";
    j["oracle"] = std::string(toString(opts.oracle));
    j["bound_variant"] = boundsSolved ? json(std::string(toString(opts.bounds))) : json(nullptr);
    j["parameters"] = opts.toJson();
    const int leaves = int(tree.leaves().size());
    j["elements"] = {{"total", tree.size()}, {"leaves", leaves}, {"max_level", tree.maxLevel()}};
    const int ml = tree.maxLevel();
    std::vector<std::size_t> byR(std::size_t(ml) + 1, 0), byS(std::size_t(ml) + 1, 0);
    std::size_t byVis[3] = {0, 0, 0};
    // Links at a cluster end, by that cluster's level (clusters.h).
    std::vector<std::size_t> cR, cS;
    auto count = [&](std::vector<std::size_t>& surface, std::vector<std::size_t>& cluster, int e) {
        std::vector<std::size_t>& v =
            tree.kind(e) == ElementTree::Kind::Cluster ? cluster : surface;
        if (std::size_t(tree.level(e)) >= v.size()) v.resize(std::size_t(tree.level(e)) + 1, 0);
        ++v[tree.level(e)];
    };
    for (std::size_t i = 0; i < links.size(); ++i) {
        count(byR, cR, links.receiver[i]);
        count(byS, cS, links.source[i]);
        ++byVis[std::min<int>(links.visibility[i], 2)];
    }
    j["links"] = {
        {"total", links.size()},
        {"interactions", pairs.size()},
        {"initial_candidates", initialCandidates},
        {"initial", initialLinks},
        {"by_receiver_level", byR},
        {"by_source_level", byS},
        {"by_visibility", {{"none", byVis[0]}, {"partial", byVis[1]}, {"full", byVis[2]}}},
        {"evaluated", evaluations},
        {"shaft_tests", shaftTests},
        {"shaft_culled", shaftCulled},
        {"quadrature_deepened", quadratureDeepened},
        {"quadrature_refined", quadratureRefined},
        {"quadrature_kept", quadratureKept}};
    if (opts.basis != ElementBasis::Constant)
        j["links"]["coupling_blocks_reused"] = couplingCache.reused;
    if (opts.contactSplit) j["contact_splits"] = contactSplits;
    if (!hidden.empty()) {
        j["hidden_elements"] = hiddenElements;
        j["hidden_area"] = hiddenArea;
    }
    if (tree.clusterCount() > 0) {
        std::size_t clusterLinks = 0;
        for (std::size_t i = 0; i < links.size(); ++i)
            clusterLinks += tree.kind(links.receiver[i]) == ElementTree::Kind::Cluster ||
                            tree.kind(links.source[i]) == ElementTree::Kind::Cluster;
        int depth = 0;
        for (int e = 0; e < tree.size(); ++e)
            if (tree.kind(e) == ElementTree::Kind::Cluster) depth = std::max(depth, tree.level(e));
        j["clusters"] = {{"count", tree.clusterCount()},
                         {"max_level", depth},
                         {"links", clusterLinks},
                         {"links_by_receiver_cluster_level", cR},
                         {"links_by_source_cluster_level", cS}};
    }
    j["rays"] = rays;
    // The interactions (kept for the next pass) and the directed links.
    const std::size_t linkBytes = links.bytes() + pairs.capacity() * sizeof(StoredInteraction) +
                                  pairErrors.capacity() * sizeof(float);
    j["memory"] = {
        {"peak_bytes", peakMemoryBytes()},
        {"link_bytes", linkBytes},
        {"element_bytes", tree.bytes()},
        {"bytes_per_link", links.size() ? double(linkBytes) / double(links.size()) : 0.0}};
    j["time"] = {
        {"refine_seconds", refineSeconds},
        {"solve_seconds", solveSeconds},
        {"contact_split_seconds", contactSeconds},
        {"link_evaluation_thread_seconds", evalSeconds},
        {"embree_thread_seconds", embreeSeconds},
        {"embree_share_of_evaluation", evalSeconds > 0 ? embreeSeconds / evalSeconds : 0.0}};
    j["passes"] = passes;
    j["iterations"] = iterations;
    j["bounds_iterations"] = boundsIterations;
    j["residual"] = residualValue;
    j["last_change"] = lastChange;
    const EnergyReport& er = energyValue;
    j["energy_balance"] = {{"emitted", {er.emitted.x, er.emitted.y, er.emitted.z}},
                           {"absorbed", {er.absorbed.x, er.absorbed.y, er.absorbed.z}},
                           {"escaped", {er.escaped.x, er.escaped.y, er.escaped.z}},
                           {"relative_imbalance", er.relativeImbalance}};
    json hist = json::array();
    for (const PassRecord& p : history)
        hist.push_back({{"pass", p.pass},
                        {"links_split", p.linksSplit},
                        {"links", p.links},
                        {"elements", p.elements},
                        {"leaves", p.leaves},
                        {"rays", p.rays},
                        {"refine_seconds", p.refineSeconds},
                        {"solve_seconds", p.solveSeconds},
                        {"iterations", p.iterations},
                        {"bounds_iterations", p.boundsIterations},
                        {"change", p.change}});
    j["per_pass"] = hist;
    return j;
}

}  // namespace hrad::hierarchy
