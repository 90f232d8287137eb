// Clustering (Smits, Arvo and Greenberg 1994; Sillion 1995): the cluster
// hierarchy, the element tree's cluster nodes, and the clustered solve
// against analytic answers, the unclustered solve and the link limit.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/cluster_bvh.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

/// An axis-aligned cube [lo, lo + a]^3 as six quads, normals outward
/// (inward when `inward`).
void addCube(Scene& s, Vec3 lo, double a, int material, bool inward) {
    const Vec3 c[8] = {lo + Vec3(0, 0, 0), lo + Vec3(a, 0, 0), lo + Vec3(a, a, 0),
                       lo + Vec3(0, a, 0), lo + Vec3(0, 0, a), lo + Vec3(a, 0, a),
                       lo + Vec3(a, a, a), lo + Vec3(0, a, a)};
    // Counter-clockwise seen from inside (as furnaceScene).
    const int faces[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                             {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 5, 6, 2}};
    for (const auto& f : faces) {
        std::vector<Vec3> v{c[f[0]], c[f[1]], c[f[2]], c[f[3]]};
        if (!inward) std::reverse(v.begin(), v.end());
        s.addPatch(v, material);
    }
}

/// A furnace with clutter: the unit cube, normals in, and an n x n x n grid
/// of small closed cubes floating inside, normals out; every face emits and
/// reflects alike, so B = E / (1 - rho) everywhere (every front face sees
/// only front faces).
Scene clutteredFurnace(int n, Color rho, Color emission) {
    Scene s;
    s.materials.push_back(Material{"furnace", rho, emission});
    addCube(s, Vec3(0.0), 1.0, 0, true);
    const double pitch = 1.0 / n, a = 0.4 * pitch;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
                addCube(s, Vec3((i + 0.3) * pitch, (j + 0.3) * pitch, (k + 0.3) * pitch), a, 0,
                        false);
    return s;
}

HierarchicalOptions clustered(double bfEpsilon) {
    HierarchicalOptions o;
    o.oracle = Oracle::BF;
    o.bfEpsilon = bfEpsilon;
    o.clustering = true;
    o.finalGather = false;
    o.minAreaRelative = 1e-4;
    return o;
}

}  // namespace

TEST(ClusterBvh, EveryPatchInOneLeafAndBoxesNest) {
    const Scene scene = roomWithBoxGrid(300);
    const ClusterBvh bvh = buildClusterBvh(scene);
    const int n = int(scene.patches.size());
    ASSERT_EQ(int(bvh.order.size()), n);
    std::vector<int> seen(std::size_t(n), 0);
    for (const int p : bvh.order) ++seen[p];
    for (int p = 0; p < n; ++p) EXPECT_EQ(seen[p], 1) << p;
    int leaves = 0, depth = 0;
    std::vector<std::pair<int, int>> stack{{0, 0}};
    while (!stack.empty()) {
        const auto [id, d] = stack.back();
        stack.pop_back();
        depth = std::max(depth, d);
        const ClusterBvh::Node& nd = bvh.nodes[id];
        if (nd.patch >= 0) {
            ++leaves;
            EXPECT_EQ(nd.end - nd.begin, 1);
            EXPECT_EQ(bvh.order[nd.begin], nd.patch);
            for (const Vec3& v : scene.patches[nd.patch].vertices)
                for (int k = 0; k < 3; ++k) {
                    EXPECT_LE(nd.lo[k], v[k]);
                    EXPECT_GE(nd.hi[k], v[k]);
                }
            continue;
        }
        for (const int c : nd.child) {
            const ClusterBvh::Node& ch = bvh.nodes[c];
            for (int k = 0; k < 3; ++k) {
                EXPECT_LE(nd.lo[k], ch.lo[k]);
                EXPECT_GE(nd.hi[k], ch.hi[k]);
            }
            stack.push_back({c, d + 1});
        }
        EXPECT_EQ(bvh.nodes[nd.child[0]].begin, nd.begin);
        EXPECT_EQ(bvh.nodes[nd.child[0]].end, bvh.nodes[nd.child[1]].begin);
        EXPECT_EQ(bvh.nodes[nd.child[1]].end, nd.end);
    }
    EXPECT_EQ(leaves, n);
    // SAH on a spread-out scene: close to balanced, far from a list.
    EXPECT_LT(depth, 4 * int(std::log2(double(n))));
}

TEST(ClusterBvh, ElementTreeClusterNodes) {
    const Scene scene = roomWithBoxGrid(20);
    const ElementTree t(scene, buildClusterBvh(scene));
    const int np = int(scene.patches.size());
    EXPECT_EQ(t.clusterCount(), np - 1);  // a binary tree over np leaves
    EXPECT_EQ(t.size(), 2 * np - 1);
    EXPECT_EQ(t.rootCluster(), 0);
    EXPECT_EQ(t.kind(0), ElementTree::Kind::Cluster);
    EXPECT_EQ(t.patch(0), -1);
    EXPECT_EQ(int(t.members(0).size()), np);
    for (int p = 0; p < np; ++p) {
        const int r = t.root(p);
        EXPECT_EQ(t.kind(r), ElementTree::Kind::Surface);
        EXPECT_EQ(t.patch(r), p);
        EXPECT_EQ(t.parent(r), -1);
        const int c = t.clusterOf(p);
        ASSERT_GE(c, 0);
        EXPECT_TRUE(r == t.firstChild(c) || r == t.firstChild(c) + 1);
        EXPECT_NEAR(t.area(r), scene.patches[p].area, 1e-12);
    }
    for (int e = 0; e < t.size(); ++e) {
        if (t.kind(e) != ElementTree::Kind::Cluster) continue;
        EXPECT_EQ(t.childCount(e), 2);
        EXPECT_GT(t.firstChild(e), e);  // breadth first: children after parents
        const int a = t.firstChild(e), b = a + 1;
        EXPECT_NEAR(t.area(e), t.area(a) + t.area(b), 1e-9 * t.area(e));
        EXPECT_EQ(t.members(e).size(),
                  (t.kind(a) == ElementTree::Kind::Cluster ? t.members(a).size() : 1) +
                      (t.kind(b) == ElementTree::Kind::Cluster ? t.members(b).size() : 1));
    }
    // Leaves are surface elements only.
    for (const int e : t.leaves()) EXPECT_EQ(t.kind(e), ElementTree::Kind::Surface);
}

namespace {

/// The cluttered furnace solved with and without clustering: the leaves'
/// area-weighted mean against E / (1 - rho), per channel, the worst leaf,
/// the power balance and the links.
struct FurnaceRun {
    Color meanError{0.0};
    double worst = 0.0, imbalance = 0.0;
    std::size_t links = 0, clusterLinks = 0;
};

FurnaceRun solveClutteredFurnace(const Scene& scene, const Visibility& vis, Color exact,
                                 bool clustering, ElementBasis basis) {
    HierarchicalOptions o = clustered(2e-4);
    o.clustering = clustering;
    o.basis = basis;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const ElementTree& t = solver.elements();
    FurnaceRun r;
    Color mean(0.0);
    double area = 0.0;
    for (const int e : t.leaves()) {
        mean += t.area(e) * solver.radiosity()[e];
        area += t.area(e);
        for (int ch = 0; ch < 3; ++ch)
            r.worst = std::max(r.worst, std::abs(solver.radiosity()[e][ch] / exact[ch] - 1.0));
    }
    r.meanError = mean / area / exact - Color(1.0);
    const LinkSet& L = solver.links();
    r.links = L.size();
    for (std::size_t l = 0; l < L.size(); ++l)
        r.clusterLinks += t.kind(L.receiver[l]) == ElementTree::Kind::Cluster ||
                          t.kind(L.source[l]) == ElementTree::Kind::Cluster;
    r.imbalance = solver.stats()["energy_balance"]["relative_imbalance"].get<double>();
    std::printf(
        "[ cluttered furnace, %s basis, clustering %s ] %d patches, %zu links (%zu at "
        "clusters), worst leaf %.4f, mean %.2e %.2e %.2e\n",
        std::string(toString(basis)).c_str(), clustering ? "on" : "off",
        int(scene.patches.size()), r.links, r.clusterLinks, r.worst, r.meanError[0],
        r.meanError[1], r.meanError[2]);
    return r;
}

/// Clustering adds at most a quarter of the unclustered method's own
/// deviation from the exact mean (a cluster link that lost or doubled its
/// visibility would add more than the whole), and its balance is exact.
void expectClusteringKeepsTheFurnace(const FurnaceRun& off, const FurnaceRun& on) {
    EXPECT_GT(on.clusterLinks, 100u);  // clusters carry light
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_LT(std::abs(on.meanError[ch] - off.meanError[ch]),
                  0.25 * std::abs(off.meanError[ch]) + 0.005)
            << ch;
    EXPECT_LT(on.worst, 1.25 * off.worst);
    EXPECT_LT(on.imbalance, 1e-4);
}

}  // namespace

TEST(Clustering, ClutteredFurnaceIsUniform) {
    // B = E / (1 - rho) everywhere. Without a final gather the hierarchy's
    // leaves gather at coarse levels, and the unclustered method falls
    // short of the analytic value by several percent in this scene at this
    // epsilon (row sums of F below 1 between the small cubes, most in the
    // channel of highest reflectance). That deviation is the method's
    // accuracy here, and clustering may add at most a quarter of it.
    const Color rho(0.5, 0.3, 0.8);
    const Scene scene = clutteredFurnace(3, rho, Color(1.0 / kPi));
    const Visibility vis(scene);
    const Color exact = Color(1.0) / (Color(1.0) - rho);
    expectClusteringKeepsTheFurnace(
        solveClutteredFurnace(scene, vis, exact, false, ElementBasis::Constant),
        solveClutteredFurnace(scene, vis, exact, true, ElementBasis::Constant));
}

TEST(Clustering, ClutteredFurnaceIsUniformWithAGalerkinBasis) {
    // The same with polynomials on the elements: a cluster keeps a mean
    // only, and what it receives reaches a member patch's root as a mean
    // (the patch's tree then pushes it down through the basis's two-scale
    // relations). The trees under clusters once had no two-scale relation
    // to their cluster, and the solve stopped on it.
    const Color rho(0.5, 0.3, 0.8);
    const Scene scene = clutteredFurnace(3, rho, Color(1.0 / kPi));
    const Visibility vis(scene);
    const Color exact = Color(1.0) / (Color(1.0) - rho);
    for (const ElementBasis b : {ElementBasis::Linear, ElementBasis::Quadratic}) {
        SCOPED_TRACE(std::string(toString(b)));
        expectClusteringKeepsTheFurnace(solveClutteredFurnace(scene, vis, exact, false, b),
                                        solveClutteredFurnace(scene, vis, exact, true, b));
    }
}

TEST(Clustering, BitIdenticalAcrossThreads) {
    const Scene scene = roomWithBoxGrid(30);
    const Visibility vis(scene);
    std::vector<std::vector<Color>> out;
    std::vector<std::size_t> links;
    for (const int run : {0, 1, 2, 3}) {
        HierarchicalOptions o = clustered(1e-3);
        o.threads = 1 + run % 2;
        o.clusterKind = run < 2 ? ClusterKind::Isotropic : ClusterKind::Oriented;
        HierarchicalSolver solver(scene, vis, o);
        solver.run();
        out.emplace_back(solver.radiosity().begin(), solver.radiosity().end());
        links.push_back(solver.links().size());
    }
    for (const int a : {0, 2}) {
        EXPECT_EQ(links[a], links[a + 1]);
        ASSERT_EQ(out[a].size(), out[a + 1].size());
        for (std::size_t e = 0; e < out[a].size(); ++e)
            for (int c = 0; c < 3; ++c) ASSERT_EQ(out[a][e][c], out[a + 1][e][c]) << e;
    }
}

TEST(Clustering, ConvergesToTheUnclusteredSolution) {
    // Per-patch mean radiosity of the Cornell box, clustered against
    // unclustered at the same epsilon: the difference shrinks with epsilon.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    auto patchMeans = [&](bool clustering, double eps) {
        HierarchicalOptions o = clustered(eps);
        o.clustering = clustering;
        o.minAreaRelative = 2e-5;
        HierarchicalSolver solver(scene, vis, o);
        solver.run();
        const ElementTree& t = solver.elements();
        std::vector<Color> m(scene.patches.size(), Color(0.0));
        for (const int e : t.leaves())
            m[t.patch(e)] += t.area(e) / scene.patches[t.patch(e)].area * solver.radiosity()[e];
        return m;
    };
    auto difference = [&](double eps) {
        const std::vector<Color> a = patchMeans(true, eps), b = patchMeans(false, eps);
        double num = 0.0, den = 0.0;
        for (std::size_t p = 0; p < a.size(); ++p) {
            const double w = scene.patches[p].area;
            for (int c = 0; c < 3; ++c) {
                num += w * (a[p][c] - b[p][c]) * (a[p][c] - b[p][c]);
                den += w * b[p][c] * b[p][c];
            }
        }
        return std::sqrt(num / den);
    };
    const double coarse = difference(2e-3), fine = difference(1e-4);
    std::printf(
        "[ cornell clustered vs unclustered ] relative L2 of patch means: %.4f at "
        "bf 2e-3, %.4f at bf 1e-4\n",
        coarse, fine);
    EXPECT_LT(fine, coarse);
    EXPECT_LT(fine, 0.01);
}

TEST(Clustering, SolvesWhatTheInitialLinkLimitRefuses) {
    const Scene scene = roomWithBoxGrid(200);  // 1,010 patches
    const Visibility vis(scene);
    HierarchicalOptions o = clustered(1e-3);
    o.maxInitialLinks = 10'000;
    o.clustering = false;
    EXPECT_THROW(HierarchicalSolver(scene, vis, o).run(), Error);
    o.clustering = true;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const nlohmann::json st = solver.stats();
    EXPECT_EQ(st["links"]["initial_candidates"].get<std::size_t>(), 1u);
    EXPECT_GT(st["clusters"]["count"].get<int>(), 1000);
    EXPECT_LT(st["residual"].get<double>(), 1e-4);
    // Lit: the floor's mean radiosity is positive and below the light's.
    const ElementTree& t = solver.elements();
    double floor = 0.0, a = 0.0;
    for (const int e : t.leaves())
        if (t.patch(e) == 0) {
            floor += t.area(e) * solver.radiosity()[e].x;
            a += t.area(e);
        }
    EXPECT_GT(floor / a, 0.01);
    EXPECT_LT(floor / a, 2.0);
}

namespace {

/// Leaves of `solver` whose bounds miss `value(e)` by more than `slack`
/// relative, and the number of links with a cluster end.
std::pair<int, std::size_t> boundsMisses(const HierarchicalSolver& solver,
                                         const std::function<Color(int)>& value, double slack) {
    const ElementTree& t = solver.elements();
    int outside = 0;
    for (const int e : t.leaves()) {
        const Color v = value(e);
        for (int c = 0; c < 3; ++c)
            outside += solver.radiosityLower()[e][c] > v[c] * (1 + slack) ||
                       solver.radiosityUpper()[e][c] < v[c] * (1 - slack);
    }
    const LinkSet& L = solver.links();
    std::size_t clusterLinks = 0;
    for (std::size_t l = 0; l < L.size(); ++l)
        clusterLinks += t.kind(L.receiver[l]) == ElementTree::Kind::Cluster ||
                        t.kind(L.source[l]) == ElementTree::Kind::Cluster;
    return {outside, clusterLinks};
}

HierarchicalOptions clusteredBounds(double epsilon) {
    HierarchicalOptions o = clustered(1e-3);
    o.oracle = Oracle::Bounds;
    o.bounds = BoundVariant::Conservative;
    o.boundsEpsilon = epsilon;
    return o;
}

}  // namespace

TEST(ClusterBounds, HoldTheClutteredFurnacesExactAnswer) {
    // B = E / (1 - rho) at every point; the conservative bounds, with the
    // cluster links' ranges (0 to the member-by-member kernel bound), must
    // hold it at every leaf, for isotropic and oriented clusters.
    const Color rho(0.5, 0.3, 0.8);
    const Scene scene = clutteredFurnace(3, rho, Color(1.0 / kPi));
    const Visibility vis(scene);
    const Color exact = Color(1.0) / (Color(1.0) - rho);
    for (const ClusterKind kind : {ClusterKind::Isotropic, ClusterKind::Oriented}) {
        HierarchicalOptions o = clusteredBounds(1e-3);
        o.clusterKind = kind;
        HierarchicalSolver solver(scene, vis, o);
        solver.run();
        ASSERT_TRUE(solver.hasBounds());
        const auto [outside, clusterLinks] = boundsMisses(
            solver, [&](int) { return exact; }, 1e-5);
        std::printf("[ cluttered furnace, bounds, %s ] %zu cluster links, %d leaf bounds miss\n",
                    std::string(toString(kind)).c_str(), clusterLinks, outside);
        EXPECT_GT(clusterLinks, 10u);
        EXPECT_EQ(outside, 0);
    }
}

TEST(ClusterBounds, BracketAFineSolution) {
    // A room with boxes: the clustered, coarse bounds solve against a fine
    // unclustered solve (BF 2e-5) at the leaves' centroids. The fine solve
    // is within about 1% of the true field away from shadow boundaries, so
    // the bounds must hold it to that.
    const Scene scene = roomWithBoxGrid(8);
    const Visibility vis(scene);
    HierarchicalOptions fineOptions = clustered(2e-5);
    fineOptions.clustering = false;
    HierarchicalSolver fine(scene, vis, fineOptions);
    fine.run();
    HierarchicalSolver solver(scene, vis, clusteredBounds(2e-3));
    solver.run();
    ASSERT_TRUE(solver.hasBounds());
    const ElementTree& t = solver.elements();
    const auto [outside, clusterLinks] = boundsMisses(
        solver, [&](int e) { return fine.radiosityAt(t.patch(e), t.centroid(e)); }, 0.01);
    std::printf("[ room, bounds ] %zu leaves, %zu cluster links, %d leaf bounds miss\n",
                t.leaves().size(), clusterLinks, outside);
    EXPECT_GT(clusterLinks, 10u);
    EXPECT_EQ(outside, 0);
}

TEST(Clustering, OnByItselfFromThePatchThreshold) {
    const Scene scene = roomWithBoxGrid(30);  // 160 patches
    const Visibility vis(scene);
    for (const std::size_t above : {std::size_t(0), std::size_t(161), std::size_t(160)}) {
        HierarchicalOptions o = clustered(1e-3);
        o.clustering = false;
        o.clusterAbovePatches = above;
        o.maxPasses = 1;
        HierarchicalSolver solver(scene, vis, o);
        solver.refine();
        EXPECT_EQ(solver.elements().clusterCount() > 0, above == 160) << above;
    }
}

TEST(ClusterBounds, SweepsConvergeUnderTheTrivialBound) {
    // The upper factors of the links above a patch, cluster links included,
    // share the budget sum F <= 1 at every point, so B_hi never passes
    // max E / (1 - max rho), and its sweeps contract. Counted outside the
    // budget, the cluster links' upper factors sum past 1 / rho in this
    // room of 5,010 patches and B_hi grows sweep after sweep (276 sweeps
    // and rising, against 8).
    const Scene scene = roomWithBoxGrid(1000);
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.clustering = true;
    o.finalGather = false;
    o.maxPasses = 1;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    ASSERT_TRUE(solver.hasBounds());
    const int sweeps = solver.stats()["bounds_iterations"].get<int>();
    Color emax(0.0), rmax(0.0);
    for (const Material& m : scene.materials) {
        emax = glm::max(emax, kPi * m.emission);
        rmax = glm::max(rmax, m.reflectance);
    }
    const Color trivial = emax / (Color(1.0) - rmax);
    const ElementTree& t = solver.elements();
    int above = 0;
    for (int e = 0; e < t.size(); ++e)
        for (int c = 0; c < 3; ++c)
            above += solver.radiosityUpper()[e][c] > trivial[c] * (1 + 1e-9);
    std::printf("[ room-boxes-1000, bounds ] %d sweeps, %d bounds above max E / (1 - max rho)\n",
                sweeps, above);
    EXPECT_LT(sweeps, 50);
    EXPECT_EQ(above, 0);
}

namespace {

/// A 4 x 4 grid of coplanar quads over [-0.5, 0.5]^2 in y = 0 facing +y
/// (reflectance 0.5), and a square emitter of side 0.2 at distance d in
/// direction (sin 60, cos 60, 0), facing the grid.
Scene gridUnderDistantLight(double d) {
    Scene s;
    s.materials.push_back(Material{"grid", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0)});
    const double a = 0.25;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            const Vec3 o(-0.5 + i * a, 0.0, -0.5 + j * a);
            s.addPatch({o, o + Vec3(0, 0, a), o + Vec3(a, 0, a), o + Vec3(a, 0, 0)}, 0);
        }
    const Vec3 w(std::sin(kPi / 3), std::cos(kPi / 3), 0.0), c = d * w;
    const Vec3 u(0, 0, 1), v = glm::cross(-w, u);
    const double side = 0.2;
    const Vec3 o = c - 0.5 * side * (u + v);
    s.addPatch({o, o + side * u, o + side * (u + v), o + side * v}, 1);
    return s;
}

/// Power the grid of gridUnderDistantLight receives, sum A_m H_m, from
/// Lambert's exact point factor at 8 x 8 points per member.
double exactGridPower(const Scene& s) {
    const Patch& light = s.patches.back();
    const double exitance = kPi * s.materials[1].emission.x;
    double power = 0.0;
    for (std::size_t m = 0; m + 1 < s.patches.size(); ++m) {
        const Patch& p = s.patches[m];
        const Vec3 o = p.vertices[0], du = p.vertices[3] - o, dv = p.vertices[1] - o;
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j) {
                const Vec3 x = o + (i + 0.5) / 8 * du + (j + 0.5) / 8 * dv;
                power +=
                    p.area / 64 * exitance * pointPolygonFormFactor(x, p.frame.n, light.vertices);
            }
    }
    return power;
}

}  // namespace

TEST(OrientedClusters, CoplanarMembersSeenFromAfarReceiveTheExactTransfer) {
    // With the link at the cluster level (a BF threshold no link reaches),
    // the oriented cluster's members get their own point kernel to the
    // light's centre, so the grid's power is exact up to O((r / d)^2), r the
    // two ends' radii. The isotropic cluster shows 1/4 of its area where
    // the grid shows cos 60 = 1/2 of it toward the light: half the power.
    for (const double d : {10.0, 20.0}) {
        const Scene scene = gridUnderDistantLight(d);
        const Visibility vis(scene);
        const double exact = exactGridPower(scene);
        const double r = std::sqrt(0.5) + 0.1 * std::sqrt(2.0);
        double errors[2];
        for (const ClusterKind kind : {ClusterKind::Isotropic, ClusterKind::Oriented}) {
            HierarchicalOptions o = clustered(1e6);
            o.clusterKind = kind;
            HierarchicalSolver solver(scene, vis, o);
            solver.run();
            const ElementTree& t = solver.elements();
            const LinkSet& L = solver.links();
            std::size_t clusterLinks = 0;
            for (std::size_t l = 0; l < L.size(); ++l)
                clusterLinks += t.kind(L.receiver[l]) == ElementTree::Kind::Cluster;
            ASSERT_GT(clusterLinks, 0u);
            double power = 0.0;
            for (const int e : t.leaves())
                if (t.patch(e) + 1 < int(scene.patches.size()))
                    power += t.area(e) * solver.radiosity()[e].x / 0.5;
            errors[int(kind)] = power / exact - 1.0;
        }
        std::printf(
            "[ distant light, d %.0f ] grid power against exact: isotropic %+.2e, oriented "
            "%+.2e; (r / d)^2 = %.1e\n",
            d, errors[0], errors[1], (r / d) * (r / d));
        EXPECT_LT(std::abs(errors[1]), (r / d) * (r / d));
        EXPECT_NEAR(errors[0], -0.5, 0.05);
    }
}

TEST(ClusterBvh, BuildWorkGrowsAsNLogN) {
    // The top-down build bins and partitions every node's patches once, so
    // its work is the sum of the inner nodes' patch counts: n times the mean
    // depth of a patch. On the cluttered offices from 10^3 to 10^5 polygons
    // that sum over n log2 n stays bounded (a degenerate build, one patch
    // split off per level, would give n^2 / 2).
    std::vector<double> ratio;
    for (const int n : {1000, 10000, 100000}) {
        const Scene scene = officeScene(n);
        const ClusterBvh bvh = buildClusterBvh(scene);
        double work = 0.0;
        for (const ClusterBvh::Node& nd : bvh.nodes)
            if (nd.patch < 0) work += nd.end - nd.begin;
        ratio.push_back(work / (n * std::log2(double(n))));
        std::printf("[ office-%d cluster build ] %zu nodes, work %.0f = %.3f n log2 n\n", n,
                    bvh.nodes.size(), work, ratio.back());
        EXPECT_EQ(bvh.nodes.size(), std::size_t(2 * n - 1));
    }
    for (const double r : ratio) EXPECT_LT(r, 2.0);
    EXPECT_LT(ratio.back(), 1.25 * ratio.front());
}

TEST(OrientedClusters, AtLeastAsAccurateAsIsotropicAtEqualLinksInAClutteredRoom) {
    // A room of 40 boxes (210 patches): every box top faces the light and
    // every side turns from it, which the isotropic factor averages away.
    // Error: relative L2 of the patch means against a fine unclustered
    // solve (so that the leaves' own discretisation, common to both kinds,
    // drops out), for BF thresholds on both kinds; at each threshold the
    // two kinds have nearly the same links, and the oriented error must not
    // exceed the isotropic one.
    const Scene scene = roomWithBoxGrid(40);
    const Visibility vis(scene);
    auto patchMeans = [&](const HierarchicalSolver& s) {
        const ElementTree& t = s.elements();
        std::vector<Color> m(scene.patches.size(), Color(0.0));
        for (const int e : t.leaves())
            m[t.patch(e)] += t.area(e) / scene.patches[t.patch(e)].area * s.radiosity()[e];
        return m;
    };
    HierarchicalOptions fineOptions = clustered(1e-5);
    fineOptions.clustering = false;
    HierarchicalSolver fine(scene, vis, fineOptions);
    fine.run();
    const std::vector<Color> ref = patchMeans(fine);
    struct Run {
        double links, error;
    };
    auto run = [&](ClusterKind kind, double eps) {
        HierarchicalOptions o = clustered(eps);
        o.clusterKind = kind;
        HierarchicalSolver solver(scene, vis, o);
        solver.run();
        const std::vector<Color> m = patchMeans(solver);
        double num = 0.0, den = 0.0;
        for (std::size_t p = 0; p < m.size(); ++p) {
            const Color d = m[p] - ref[p];
            num += scene.patches[p].area * glm::dot(d, d);
            den += scene.patches[p].area * glm::dot(ref[p], ref[p]);
        }
        const Run r{double(solver.links().size()), std::sqrt(num / den)};
        std::printf("[ room-boxes-40, %s, bf %.1e ] %.0f links, patch-mean error %.5f\n",
                    std::string(toString(kind)).c_str(), eps, r.links, r.error);
        return r;
    };
    for (const double eps : {2e-3, 5e-4, 1.25e-4}) {
        const Run iso = run(ClusterKind::Isotropic, eps), ori = run(ClusterKind::Oriented, eps);
        EXPECT_NEAR(ori.links / iso.links, 1.0, 0.02) << eps;
        EXPECT_LE(ori.error, iso.error) << eps;
    }
}
