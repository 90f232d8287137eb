// Clusters in the hierarchy (Smits, Arvo and Greenberg 1994; Sillion 1995):
// what a cluster node answers for itself (material means, its isotropic
// cosine), how irradiance gathered at a cluster reaches its member patches,
// and how its radiosity is pulled from them. The transfer over a cluster
// link is in cluster_links.h.
#include <hrad/hierarchy/hierarchy_state.h>

#include "cluster_links.h"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace hrad::hierarchy {

void HierarchyState::initClusters() {
    const int nc = tree.clusterCount();
    if (nc == 0) return;
    const std::size_t n = std::size_t(tree.size());
    clusterRho.assign(n, Color(0.0));
    clusterEmit.assign(n, Color(0.0));
    clusterCosine.assign(n, 0.0);
    for (int e = 0; e < tree.size(); ++e) {
        if (tree.kind(e) != ElementTree::Kind::Cluster) continue;
        Color r(0.0), m(0.0);
        double c = 0.0, a = 0.0;
        for (const int p : tree.members(e)) {
            const double ap = scene.patches[p].area;
            r += ap * rho[p];
            m += ap * emit[p];
            c += ap * (twoSided[p] ? 0.5 : 0.25);
            a += ap;
        }
        if (a > 0.0) {
            clusterRho[e] = r / a;
            clusterEmit[e] = m / a;
            clusterCosine[e] = c / a;
        }
    }
}

double HierarchyState::nodeRadius(int e) const {
    if (tree.kind(e) == ElementTree::Kind::Cluster)
        return 0.5 * glm::length(tree.boxHi(e) - tree.boxLo(e));
    const Vec2 c = local[e];
    double r = 0.0;
    for (const Vec2& v : tree.polygon2d(e)) r = std::max(r, glm::length(v - c));
    return r;
}

void HierarchyState::prepareClusterLinks() {
    clusterShare.assign(links.size(), 0.f);
    if (tree.clusterCount() == 0) return;
    tbb::parallel_for(0, tree.size(), [&](int r) {
        if (tree.kind(r) != ElementTree::Kind::Cluster) return;
        for (std::uint32_t l = links.offset[r]; l < links.offset[r + 1]; ++l) {
            const Vec3 w = glm::normalize(tree.centroid(links.source[l]) - tree.centroid(r));
            const double proj = projectedArea(*this, r, w);
            clusterShare[l] = proj > 0.0 ? float(tree.area(r) / proj) : 0.f;
        }
    });
}

namespace {

/// Hc[p] = sum of term(p, a, l) over the links l received by the cluster
/// ancestors a of patch p, in parallel over the patches.
template <class Term>
void sumOverAncestorClusterLinks(const HierarchyState& st, std::vector<Color>& Hc, Term&& term) {
    const ElementTree& tree = st.tree;
    const int np = tree.patchCount();
    Hc.clear();
    if (tree.clusterCount() == 0) return;
    Hc.assign(std::size_t(np), Color(0.0));
    tbb::parallel_for(tbb::blocked_range<int>(0, np, 64), [&](const tbb::blocked_range<int>& rg) {
        for (int p = rg.begin(); p != rg.end(); ++p) {
            Color h(0.0);
            for (int a = tree.clusterOf(p); a >= 0; a = tree.parent(a))
                for (std::uint32_t l = st.links.offset[a]; l < st.links.offset[a + 1]; ++l)
                    h += term(p, a, l);
            Hc[p] = h;
        }
    });
}

}  // namespace

void HierarchyState::clusterIrradiance(std::vector<Color>& Hc) const {
    sumOverAncestorClusterLinks(*this, Hc, [&](int p, int a, std::uint32_t l) {
        const int s = links.source[l];
        const Vec3 w = glm::normalize(tree.centroid(s) - tree.centroid(a));
        const double k =
            double(links.formFactor[l]) * double(clusterShare[l]) * patchCosine(*this, p, w);
        return k * B[s];
    });
}

std::vector<float> HierarchyState::clusterUpperShares() const {
    std::vector<float> share(links.size(), 0.f);
    if (tree.clusterCount() == 0) return share;
    tbb::parallel_for(0, tree.size(), [&](int r) {
        if (tree.kind(r) != ElementTree::Kind::Cluster) return;
        for (std::uint32_t l = links.offset[r]; l < links.offset[r + 1]; ++l) {
            const int s = links.source[l];
            const Vec3 d = tree.centroid(s) - tree.centroid(r);
            const double dist = glm::length(d);
            const double alpha = linkConeAngle(nodeRadius(r), nodeRadius(s), dist);
            const double proj = projectedAreaUpper(*this, r, d / dist, alpha);
            share[l] = proj > 0.0 ? float(tree.area(r) / proj) : 0.f;
        }
    });
    return share;
}

void HierarchyState::clusterIrradianceUpper(std::span<const float> upperShare,
                                            std::span<const Color> sourceHi,
                                            std::vector<ClusterUpper>& Hc) const {
    const int np = tree.patchCount();
    Hc.clear();
    if (tree.clusterCount() == 0) return;
    Hc.assign(std::size_t(np), ClusterUpper{});
    tbb::parallel_for(tbb::blocked_range<int>(0, np, 64), [&](const tbb::blocked_range<int>& rg) {
        for (int p = rg.begin(); p != rg.end(); ++p) {
            ClusterUpper u;
            for (int a = tree.clusterOf(p); a >= 0; a = tree.parent(a))
                for (std::uint32_t l = links.offset[a]; l < links.offset[a + 1]; ++l) {
                    const int s = links.source[l];
                    const Vec3 d = tree.centroid(s) - tree.centroid(a);
                    const double dist = glm::length(d);
                    const double alpha = linkConeAngle(nodeRadius(a), nodeRadius(s), dist);
                    const double k =
                        std::min(1.0, double(links.upper[l]) * double(upperShare[l]) *
                                          coneCosineMax(scene.patches[p].frame.n, d / dist, alpha,
                                                        twoSided[p] != 0));
                    if (!(k > 0.0)) continue;
                    u.h += k * sourceHi[s];
                    u.k += k;
                    u.bright = glm::max(u.bright, sourceHi[s]);
                }
            Hc[p] = u;
        }
    });
}

void HierarchyState::clusterPullBounds() {
    for (int e = tree.size() - 1; e >= 0; --e) {
        if (tree.kind(e) != ElementTree::Kind::Cluster) continue;
        Color lo(kInf), hi(-kInf);
        for (int c = tree.firstChild(e); c < tree.firstChild(e) + tree.childCount(e); ++c) {
            lo = glm::min(lo, Blo[c]);
            hi = glm::max(hi, Bhi[c]);
        }
        Blo[e] = lo;
        Bhi[e] = hi;
    }
}

void HierarchyState::clusterPull() {
    if (tree.clusterCount() == 0) return;
    // Children of a cluster have larger ids than the cluster (breadth first).
    for (int e = tree.size() - 1; e >= 0; --e) {
        if (tree.kind(e) != ElementTree::Kind::Cluster) continue;
        Color sum(0.0), mn(kInf), mx(-kInf);
        double area = 0.0;
        for (int c = tree.firstChild(e); c < tree.firstChild(e) + tree.childCount(e); ++c) {
            sum += tree.area(c) * B[c];
            area += tree.area(c);
            mn = glm::min(mn, Bmin[c]);
            mx = glm::max(mx, Bmax[c]);
        }
        B[e] = area > 0.0 ? sum / area : Color(0.0);
        Bmin[e] = mn;
        Bmax[e] = mx;
    }
}

std::vector<Interaction> HierarchyState::clusterInitialLinks() const {
    std::vector<Interaction> out;
    const int r = tree.rootCluster();
    if (r < 0) return out;
    Interaction c;
    c.p = c.q = r;
    out.push_back(c);
    return out;
}

PolyData HierarchyState::clustersPolyData() const {
    PolyData pd;
    std::vector<double> level, members, area, linksAt, id;
    std::vector<Color> radiosity;
    std::vector<std::size_t> linkCount(std::size_t(tree.size()), 0);
    for (std::size_t l = 0; l < links.size(); ++l) {
        ++linkCount[links.receiver[l]];
        ++linkCount[links.source[l]];
    }
    for (int e = 0; e < tree.size(); ++e) {
        if (tree.kind(e) != ElementTree::Kind::Cluster) continue;
        const Vec3 lo = tree.boxLo(e), hi = tree.boxHi(e);
        const std::uint32_t o = std::uint32_t(pd.points.size());
        for (int k = 0; k < 8; ++k)
            pd.points.push_back(
                Vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z));
        // The six faces of the box, outward.
        const std::uint32_t f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
        const std::size_t nl = linkCount[e];
        for (const auto& q : f) {
            pd.addCell({o + q[0], o + q[1], o + q[2], o + q[3]});
            level.push_back(tree.level(e));
            members.push_back(double(tree.members(e).size()));
            area.push_back(tree.area(e));
            linksAt.push_back(double(nl));
            id.push_back(e);
            radiosity.push_back(B[e]);
        }
    }
    pd.cellData.push_back(DataArray::scalar("level", std::move(level)));
    pd.cellData.push_back(DataArray::scalar("members", std::move(members)));
    pd.cellData.push_back(DataArray::scalar("area", std::move(area)));
    pd.cellData.push_back(DataArray::scalar("links", std::move(linksAt)));
    pd.cellData.push_back(DataArray::scalar("element_id", std::move(id)));
    pd.cellData.push_back(DataArray::colors("radiosity", radiosity));
    return pd;
}

}  // namespace hrad::hierarchy
