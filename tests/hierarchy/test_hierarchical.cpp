// Hierarchical radiosity end to end: analytic scenes, energy, determinism,
// outputs and refusals.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/polygon.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <gtest/gtest.h>

#include "room_with_box.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

using namespace hrad;
using namespace hrad::hierarchy;
using hrad::test::addQuad;
using hrad::test::closedRoomWithBox;

namespace {

HierarchicalOptions optionsFor(Oracle o, BoundVariant v = BoundVariant::Estimated) {
    HierarchicalOptions opts;
    opts.oracle = o;
    opts.bounds = v;
    // Coarser than the defaults: the furnace is uniform, so any mesh is exact.
    opts.fEpsilon = 0.01;
    opts.bfEpsilon = 2e-4;
    opts.boundsEpsilon = 2e-4;
    opts.minAreaRelative = 2e-4;
    return opts;
}

}  // namespace

class FurnaceTest : public ::testing::TestWithParam<std::pair<Oracle, BoundVariant>> {};

TEST_P(FurnaceTest, UniformRadiosityIsExact) {
    // B = E / (1 - rho) everywhere. Hierarchical radiosity gathers a link at
    // its receiver's level and pushes the average down, so a leaf's form
    // factors sum to 1 only up to the oracle's tolerance: exact in the mean
    // (energy), and per leaf away from the cube's edges, where small
    // elements with large relative kernel variation carry little power and
    // are accepted (a property of the power criterion of Hanrahan et al.).
    const Color rho(0.5, 0.3, 0.8);
    const Scene scene = furnaceScene(1.0, rho, Color(1.0 / kPi));
    const Visibility vis(scene);
    const auto [oracle, variant] = GetParam();
    HierarchicalSolver solver(scene, vis, optionsFor(oracle, variant));
    solver.run();
    // The F oracle bounds F, not its variation over the receiver.
    const double interiorTol = oracle == Oracle::F ? 0.05 : 0.02;
    const double meanTol = oracle == Oracle::F ? 0.02 : 0.01;
    const Color exact = Color(1.0) / (Color(1.0) - rho);
    const ElementTree& t = solver.elements();
    EXPECT_GT(t.size(), 6);  // it did refine
    Color mean(0.0);
    double area = 0.0;
    for (int e : t.leaves()) {
        mean += t.area(e) * solver.radiosity()[e];
        area += t.area(e);
        // Distance of the centroid from the cube's edges.
        const Vec3 c = t.centroid(e);
        double edge = kInf;
        for (int k = 0; k < 3; ++k) {
            if (std::abs(c[k]) < 1e-9 || std::abs(c[k] - 1.0) < 1e-9) continue;  // normal axis
            edge = std::min({edge, c[k], 1.0 - c[k]});
        }
        if (edge > 0.25) {
            for (int ch = 0; ch < 3; ++ch)
                EXPECT_NEAR(solver.radiosity()[e][ch], exact[ch], interiorTol * exact[ch])
                    << "element " << e;
        }
    }
    mean /= area;
    {
        double worst = 0.0, worstEdge = 0.0, edgeOfWorst = 0.0;
        for (int e : t.leaves()) {
            const Vec3 c = t.centroid(e);
            double edge = kInf;
            for (int k = 0; k < 3; ++k)
                if (std::abs(c[k]) > 1e-9 && std::abs(c[k] - 1.0) > 1e-9)
                    edge = std::min({edge, c[k], 1.0 - c[k]});
            for (int ch = 0; ch < 3; ++ch) {
                const double d = std::abs(solver.radiosity()[e][ch] / exact[ch] - 1);
                if (edge > 0.25) worst = std::max(worst, d);
                if (edge <= 0.25 && d > worstEdge) {
                    worstEdge = d;
                    edgeOfWorst = edge;
                }
            }
        }
        std::printf(
            "[ furnace %s ] leaves %zu links %zu, interior worst %.4f, next to edges worst %.4f "
            "(at %.4f), mean %.2e %.2e %.2e\n",
            std::string(toString(oracle)).c_str(), t.leaves().size(), solver.links().size(), worst,
            worstEdge, edgeOfWorst, mean[0] / exact[0] - 1, mean[1] / exact[1] - 1,
            mean[2] / exact[2] - 1);
    }
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(mean[ch], exact[ch], meanTol * exact[ch]) << ch;
    {
        // The output leaves come from a final gather at their centroids
        // (exact point factors over the links of the leaf and its ancestors,
        // which partition the other faces), twice, the second from the
        // first's values, so crease leaves are nearly as exact as interior
        // ones: what is left is rho^2 times the sources' error at creases.
        const MeshSolution m = solver.meshSolution();
        double worst = 0.0;
        for (std::size_t e = 0; e < m.size(); ++e)
            for (int ch = 0; ch < 3; ++ch)
                worst = std::max(worst, std::abs(m.radiosity[e][ch] / exact[ch] - 1));
        std::printf("[ furnace %s ] final gather: worst leaf %.4f\n",
                    std::string(toString(oracle)).c_str(), worst);
        EXPECT_LT(worst, oracle == Oracle::F ? 0.02 : 0.01);
    }
    const nlohmann::json st = solver.stats();
    // Interactions carry power both ways: the discrete balance is exact.
    EXPECT_LT(st["energy_balance"]["relative_imbalance"].get<double>(), 1e-5);
    EXPECT_LT(st["residual"].get<double>(), 1e-5);
    if (solver.hasBounds()) {
        // The bounds hold the exact answer.
        int outside = 0;
        for (int e : t.leaves())
            for (int c = 0; c < 3; ++c)
                outside += solver.radiosityLower()[e][c] > exact[c] * (1 + 1e-5) ||
                           solver.radiosityUpper()[e][c] < exact[c] * (1 - 1e-5);
        EXPECT_EQ(outside, 0);
    }
}

INSTANTIATE_TEST_SUITE_P(EveryOracle, FurnaceTest,
                         ::testing::Values(std::pair{Oracle::F, BoundVariant::Estimated},
                                           std::pair{Oracle::BF, BoundVariant::Estimated},
                                           std::pair{Oracle::Bounds, BoundVariant::Estimated},
                                           std::pair{Oracle::Bounds, BoundVariant::Conservative}),
                         [](const auto& info) {
                             return std::string(toString(info.param.first)) +
                                    (info.param.first == Oracle::Bounds
                                         ? "_" + std::string(toString(info.param.second))
                                         : "");
                         });

TEST(Hierarchical, EnergyBalanceInAClosedScene) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    HierarchicalOptions opts;
    opts.boundsEpsilon = 1e-4;
    HierarchicalSolver solver(scene, vis, opts);
    solver.run();
    const nlohmann::json eb = solver.stats()["energy_balance"];
    // Exact in the discrete system (interactions carry power both ways)...
    EXPECT_LT(eb["relative_imbalance"].get<double>(), 1e-5);
    // ... and, as the room is closed, nearly all of it absorbed: what is not
    // shows where leaves' form factors, gathered at coarser levels, do not
    // quite sum to 1 (next to creases).
    for (int c = 0; c < 3; ++c) {
        const double emitted = eb["emitted"][c], absorbed = eb["absorbed"][c];
        EXPECT_NEAR(absorbed, emitted, 1e-2 * emitted) << "channel " << c;
    }
}

TEST(Hierarchical, RefinesTowardsTheLightAndShadows) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    HierarchicalSolver solver(scene, vis, HierarchicalOptions{});
    solver.run();
    const nlohmann::json st = solver.stats();
    EXPECT_GT(st["passes"].get<int>(), 1);
    EXPECT_GT(st["links"]["by_visibility"]["partial"].get<std::size_t>(), 0u);
    EXPECT_GT(st["links"]["by_visibility"]["full"].get<std::size_t>(), 0u);
    EXPECT_GT(st["elements"]["max_level"].get<int>(), 3);
    // The floor around the box (contact and shadow) is refined more finely
    // than open floor away from walls and box.
    const ElementTree& t = solver.elements();
    double nearSum = 0, nearN = 0, openSum = 0, openN = 0;
    for (int e : t.leaves()) {
        if (t.patch(e) != 0) continue;
        const Vec3 c = t.centroid(e);
        const bool inBox = c.x > 0.2 && c.x < 0.5 && c.z > 0.2 && c.z < 0.5;
        const bool nearBox = !inBox && c.x > 0.1 && c.x < 0.6 && c.z > 0.1 && c.z < 0.6;
        const bool open = c.x > 0.7 && c.x < 0.9 && c.z > 0.7 && c.z < 0.9;
        if (nearBox) nearSum += t.level(e), ++nearN;
        if (open) openSum += t.level(e), ++openN;
    }
    ASSERT_GT(nearN, 0);
    ASSERT_GT(openN, 0);
    EXPECT_GT(nearSum / nearN, openSum / openN + 0.5);
}

namespace {

/// Of a solve of closedRoomWithBox(): floor leaves that reach both into the box's
/// footprint [0.2, 0.5]^2 and out of it, and the light that the floor wholly
/// inside it gathers (luminance of B, area weighted) against the floor's
/// mean.
struct FootprintLeaves {
    int straddling = 0, inside = 0;
    double insideB = 0.0, floorB = 0.0;
};

FootprintLeaves footprintLeaves(bool contactSplit) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;  // coarser than the default: seconds, not ten
    o.contactSplit = contactSplit;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const ElementTree& t = solver.elements();
    FootprintLeaves r;
    double insideArea = 0.0, floorArea = 0.0;
    const double eps = 1e-9;
    for (int e : t.leaves()) {
        if (t.patch(e) != 0) continue;
        // Corners strictly inside and strictly outside the footprint: the
        // leaf reaches across one of its edges, the contact segments.
        int in = 0, out = 0;
        for (const Vec3& p : t.polygon(e)) {
            in += p.x > 0.2 + eps && p.x < 0.5 - eps && p.z > 0.2 + eps && p.z < 0.5 - eps;
            out += p.x < 0.2 - eps || p.x > 0.5 + eps || p.z < 0.2 - eps || p.z > 0.5 + eps;
        }
        const double b = luminance(solver.radiosity()[e]);
        r.floorB += t.area(e) * b;
        floorArea += t.area(e);
        const Vec3 c = t.centroid(e);
        const bool centreIn = c.x > 0.2 && c.x < 0.5 && c.z > 0.2 && c.z < 0.5;
        if (in > 0 && out > 0) ++r.straddling;
        if (centreIn && out == 0) {
            ++r.inside;
            r.insideB += t.area(e) * b;
            insideArea += t.area(e);
        }
    }
    r.insideB /= std::max(insideArea, 1e-300);
    r.floorB /= floorArea;
    return r;
}

}  // namespace

TEST(Hierarchical, NoElementStraddlesAContact) {
    // The box stands on the floor. A floor element across the footprint's
    // edge mixes the dark floor under the box with the lit floor beside it,
    // and the box's sides, which see only the lit part, gather the mixed
    // mean (the Cornell box's dark bias, issue 12). With the contact split
    // no leaf crosses the edge, and the leaves under the box stay dark.
    // (What remains under it is irradiance pushed down from links the
    // oracle accepted at the floor's coarse levels, under a percent.)
    const FootprintLeaves split = footprintLeaves(true);
    const FootprintLeaves plain = footprintLeaves(false);
    std::printf(
        "[ contacts ] split: %d floor leaves across the footprint's edge, %d under the box at %.4f "
        "of the floor's mean; plain: %d across, %d under at %.4f\n",
        split.straddling, split.inside, split.insideB / split.floorB, plain.straddling,
        plain.inside, plain.insideB / plain.floorB);
    EXPECT_EQ(split.straddling, 0);
    EXPECT_GT(split.inside, 0);
    EXPECT_LT(split.insideB, 0.01 * split.floorB);
    // Without it the floor's quadtree elements do cross the edge.
    EXPECT_GT(plain.straddling, 0);
}

TEST(Hierarchical, IdenticalForAnyThreadCount) {
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions opts;
    opts.boundsEpsilon = 1e-4;
    opts.threads = 1;
    HierarchicalSolver one(scene, vis, opts);
    one.run();
    opts.threads = 2;
    HierarchicalSolver two(scene, vis, opts);
    two.run();
    ASSERT_EQ(one.elements().size(), two.elements().size());
    ASSERT_EQ(one.links().size(), two.links().size());
    for (int e = 0; e < one.elements().size(); ++e) {
        ASSERT_EQ(one.radiosity()[e], two.radiosity()[e]) << e;
        ASSERT_EQ(one.radiosityLower()[e], two.radiosityLower()[e]) << e;
        ASSERT_EQ(one.radiosityUpper()[e], two.radiosityUpper()[e]) << e;
    }
    for (std::size_t l = 0; l < one.links().size(); ++l) {
        ASSERT_EQ(one.links().source[l], two.links().source[l]);
        ASSERT_EQ(one.links().formFactor[l], two.links().formFactor[l]);
    }
    nlohmann::json a = one.stats(), b = two.stats();
    for (auto* j : {&a, &b}) {
        j->erase("time");
        j->erase("memory");
        j->erase("parameters");
        for (auto& p : (*j)["per_pass"]) {
            p.erase("refine_seconds");
            p.erase("solve_seconds");
        }
    }
    EXPECT_EQ(a, b);
}

TEST(Hierarchical, LeafMeshIsCrackFree) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    HierarchicalOptions opts;
    opts.boundsEpsilon = 1e-4;
    const HierarchicalResult r = solveHierarchicalWithLinks(scene, vis, opts);
    const MeshSolution& m = r.solution;
    ASSERT_GT(m.size(), 15u);
    ASSERT_EQ(m.vertexRadiosity.size(), m.vertices.size());
    // No vertex of an element of a patch lies inside an edge of another
    // element of the same patch (a T-vertex): each is one of its corners.
    // The floor under the box is hidden by the contact split and keeps
    // vertices of its own, as the display mesh of hierarchical-dm keeps one
    // copy of a vertex per side of a contact line (its radiosity is 0, the
    // exposed floor's is not).
    std::vector<double> hidden(m.size(), 0.0);
    for (const DataArray& a : m.extraCellData)
        if (a.name == "hidden") hidden = a.values;
    std::map<int, std::set<std::uint32_t>> patchVerts;
    for (std::size_t e = 0; e < m.size(); ++e)
        for (std::uint32_t k = m.cornerOffset[e]; k < m.cornerOffset[e + 1]; ++k)
            if (hidden[e] == 0.0) patchVerts[m.patch[e]].insert(m.corners[k]);
    double area = 0.0;
    for (std::size_t e = 0; e < m.size(); ++e) {
        const std::uint32_t b = m.cornerOffset[e], n = m.cornerOffset[e + 1] - b;
        area += m.area[e];
        if (hidden[e] != 0.0) continue;
        for (std::uint32_t i = 0; i < n; ++i) {
            const Vec3 a0 = m.vertices[m.corners[b + i]],
                       a1 = m.vertices[m.corners[b + (i + 1) % n]];
            for (std::uint32_t v : patchVerts[m.patch[e]]) {
                const Vec3 p = m.vertices[v];
                const Vec3 d = a1 - a0;
                const double t = glm::dot(p - a0, d) / glm::dot(d, d);
                if (t <= 1e-9 || t >= 1 - 1e-9) continue;
                ASSERT_GT(glm::length(a0 + t * d - p), 1e-9) << "T-vertex on element " << e;
            }
        }
        EXPECT_NEAR(polygonArea(m.polygon(e)), m.area[e], 1e-9);
    }
    double total = 0.0;
    for (const Patch& p : scene.patches) total += p.area;
    EXPECT_NEAR(area, total, 1e-9 * total);
    // Extra arrays, stats and links.
    std::set<std::string> names;
    for (const DataArray& a : m.extraCellData) {
        names.insert(a.name);
        EXPECT_EQ(a.values.size(), std::size_t(a.components) * m.size()) << a.name;
    }
    EXPECT_TRUE(names.count("links_gathered"));
    EXPECT_TRUE(names.count("element_id"));
    EXPECT_TRUE(names.count("radiosity_lower"));
    EXPECT_TRUE(names.count("radiosity_upper"));
    EXPECT_EQ(m.method, "hierarchical");
    for (const char* key : {"elements", "links", "rays", "time", "memory", "passes", "iterations",
                            "residual", "energy_balance", "oracle", "bound_variant", "parameters"})
        EXPECT_TRUE(m.stats.contains(key)) << key;
    EXPECT_EQ(m.stats["bound_variant"], "estimated");
    EXPECT_LE(m.stats["memory"]["bytes_per_link"].get<double>(), 64.0);
    const PolyData& L = r.links;
    EXPECT_TRUE(L.lines);
    EXPECT_EQ(L.cellCount(), m.stats["links"]["total"].get<std::size_t>());
    std::set<std::string> lnames;
    for (const DataArray& a : L.cellData) {
        lnames.insert(a.name);
        EXPECT_EQ(a.values.size(), std::size_t(a.components) * L.cellCount()) << a.name;
    }
    for (const char* n : {"form_factor", "transport", "receiver_level", "source_level",
                          "visibility", "receiver_id", "source_id", "receiver_area", "source_area"})
        EXPECT_TRUE(lnames.count(n)) << n;
    // Element ids of links and leaves are ids of the tree; leaves' are distinct.
    const double elements = m.stats["elements"]["total"].get<double>();
    for (const DataArray& a : L.cellData) {
        if (a.name != "receiver_id" && a.name != "source_id") continue;
        for (double id : a.values) EXPECT_TRUE(id >= 0 && id < elements) << a.name;
    }
    for (const DataArray& a : m.extraCellData) {
        if (a.name != "element_id") continue;
        const std::set<double> distinct(a.values.begin(), a.values.end());
        EXPECT_EQ(distinct.size(), m.size());
        EXPECT_LT(*distinct.rbegin(), elements);
    }
}

TEST(Hierarchical, PassCallbackSeesEveryPass) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    std::vector<int> passes;
    std::vector<std::size_t> sizes;
    const MeshSolution m =
        solveHierarchical(scene, vis, HierarchicalOptions{}, [&](const MeshSolution& s, int pass) {
            passes.push_back(pass);
            sizes.push_back(s.size());
        });
    ASSERT_EQ(int(passes.size()), m.stats["passes"].get<int>());
    for (std::size_t i = 0; i < passes.size(); ++i) EXPECT_EQ(passes[i], int(i));
    for (std::size_t i = 1; i < sizes.size(); ++i) EXPECT_GE(sizes[i], sizes[i - 1]);
    EXPECT_EQ(sizes.back(), m.size());
}

TEST(Hierarchical, UnitsDoNotChangeTheMesh) {
    // Every threshold is relative, and no decision is left to rounding: the
    // same scene in mm and in m refines into the same tree.
    Scene m = closedRoomWithBox(), mm = closedRoomWithBox();
    scaleScene(mm, 1000.0);
    const Visibility vm(m), vmm(mm);
    HierarchicalSolver a(m, vm, HierarchicalOptions{}), b(mm, vmm, HierarchicalOptions{});
    a.run();
    b.run();
    EXPECT_EQ(a.elements().size(), b.elements().size());
    EXPECT_EQ(a.links().size(), b.links().size());
}

TEST(Hierarchical, EveryScaleTheLoaderAcceptsGivesTheSameSolution) {
    // Scaled far beyond float range and by factors that are not powers of
    // two (so every coordinate rounds differently): the same tree, links and
    // radiosity. Congruent elements split by rounding once gave 2% more or
    // fewer elements at 1e-3 as at 1e30; lost shadows gave 46%.
    const Scene ref = closedRoomWithBox();
    const Visibility vref(ref);
    HierarchicalSolver a(ref, vref, HierarchicalOptions{});
    a.run();
    const MeshSolution ma = a.meshSolution();
    double top = 0.0;
    for (const Color& c : ma.radiosity) top = std::max(top, maxComponent(c));
    for (double scale : {1e-30, 1e-6, 1e-3, 1e15, 1e30}) {
        Scene s = closedRoomWithBox();
        scaleScene(s, scale);
        const Visibility vis(s);
        HierarchicalSolver b(s, vis, HierarchicalOptions{});
        b.run();
        ASSERT_EQ(b.elements().size(), a.elements().size()) << "scale " << scale;
        EXPECT_EQ(b.links().size(), a.links().size()) << "scale " << scale;
        // Radiosity is exitance: the same for every unit of length. Float
        // rays (Embree) round differently at every scale, so a ray that
        // grazes an edge may change sides and one partly visible link gathers
        // a sixteenth more or less (4.2e-4 on one leaf at 1e-6 and 1e15);
        // the whole solution moves by 1.6e-7 at most.
        const MeshSolution mb = b.meshSolution();
        ASSERT_EQ(mb.size(), ma.size());
        double worst = 0.0, d2 = 0.0, r2 = 0.0;
        for (std::size_t i = 0; i < ma.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                const double d = mb.radiosity[i][c] - ma.radiosity[i][c];
                worst = std::max(worst, std::abs(d) / std::max(ma.radiosity[i][c], 1e-3 * top));
                d2 += ma.area[i] * d * d;
                r2 += ma.area[i] * ma.radiosity[i][c] * ma.radiosity[i][c];
            }
        EXPECT_LE(std::sqrt(d2 / r2), 1e-6) << "scale " << scale;  // the solve's tolerance
        EXPECT_LE(worst, 1e-3) << "scale " << scale;
    }
}

TEST(Hierarchical, RefusesTooManyInitialLinks) {
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions opts;
    opts.maxInitialLinks = 50;
    try {
        solveHierarchical(scene, vis, opts);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("initial links"), std::string::npos) << e.what();
    }
}

TEST(Hierarchical, RefusesTooManyLinks) {
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions opts;
    opts.maxLinks = 1000;
    EXPECT_THROW(solveHierarchical(scene, vis, opts), Error);
}

TEST(Hierarchical, RejectsBadOptions) {
    const Scene scene = furnaceScene();
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.boundsEpsilon = 0.0;
    EXPECT_THROW(HierarchicalSolver(scene, vis, o), Error);
    o = {};
    o.maxPasses = 0;
    EXPECT_THROW(HierarchicalSolver(scene, vis, o), Error);
    EXPECT_THROW(parseOracle("magic"), Error);
    EXPECT_EQ(parseOracle("BF"), Oracle::BF);
    EXPECT_EQ(parseBoundVariant("conservative"), BoundVariant::Conservative);
    EXPECT_EQ(parseHierarchySolver("jacobi"), HierarchySolver::Jacobi);
}

TEST(Hierarchical, JacobiAndGaussSeidelAgree) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;
    o.maxPasses = 1;
    o.solveTolerance = 1e-9;
    HierarchicalSolver gs(scene, vis, o);
    gs.run();
    o.solver = HierarchySolver::Jacobi;
    HierarchicalSolver j(scene, vis, o);
    j.run();
    ASSERT_EQ(gs.elements().size(), j.elements().size());
    for (int e = 0; e < gs.elements().size(); ++e)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(gs.radiosity()[e][c], j.radiosity()[e][c],
                        1e-6 * (1 + j.radiosity()[e][c]));
}

namespace {

/// Facing patch pairs {p, q} by the plain double loop: some vertex of each
/// strictly in front of the other's plane.
std::size_t facingPairsByBruteForce(const Scene& s) {
    const double tol = 1e-9 * s.diameter();
    auto front = [&](const Patch& r, const Patch& o) {
        for (const Vec3& v : o.vertices)
            if (r.frame.height(v) > tol) return true;
        return false;
    };
    std::size_t n = 0;
    for (std::size_t p = 0; p < s.patches.size(); ++p)
        for (std::size_t q = p + 1; q < s.patches.size(); ++q)
            n += front(s.patches[p], s.patches[q]) && front(s.patches[q], s.patches[p]);
    return n;
}

}  // namespace

TEST(Hierarchical, InitialLinkingFindsTheFacingPairsWithProgress) {
    // A flat grid under a lamp: n^2 quads, none facing another, each facing
    // the lamp. The initial linking finds the pairs in the patch BVH (not by
    // testing all n^4 / 2) and reports its progress over the patches, which
    // `hrad solve` shows with a rate and an ETA when it lasts.
    for (const Scene& s : {flatGrid(24), closedRoomWithBox()}) {
        const Visibility vis(s);
        HierarchicalOptions o;
        std::uint64_t total = 0, done = 0;
        int finished = 0;
        o.progress = [&](const Progress& p) {
            if (p.phase != "initial linking") return;
            EXPECT_EQ(p.unit, "patches");
            total = p.total;
            done = p.done;
            finished += p.finished;
        };
        HierarchicalSolver h(s, vis, o);
        h.run();
        EXPECT_EQ(total, s.patches.size());
        EXPECT_EQ(done, s.patches.size());
        EXPECT_EQ(finished, 1);
        const std::size_t want = facingPairsByBruteForce(s);
        EXPECT_EQ(h.stats()["links"]["initial_candidates"].get<std::size_t>(), want);
        if (s.patches.size() == 24 * 24 + 1) {
            EXPECT_EQ(want, 24u * 24u);
        }
    }
}

TEST(Hierarchical, BoundsOfLargeTreesAreTheSameForAnyThreadCount) {
    // The bounds sweep visits the children of large subtrees in parallel
    // (bounds_solve.cpp): the bounds, and the number of sweeps they took,
    // are the same for one thread or two. A fine Cornell solve, so that a
    // patch's tree is large enough to be split up.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions opts;
    opts.boundsEpsilon = 5e-6;
    opts.minAreaRelative = 1e-6;
    opts.alwaysSolveBounds = true;
    opts.threads = 1;
    HierarchicalSolver one(scene, vis, opts);
    one.run();
    opts.threads = 2;
    HierarchicalSolver two(scene, vis, opts);
    two.run();
    ASSERT_TRUE(one.hasBounds());
    const ElementTree& t = one.elements();
    std::vector<int> perPatch(scene.patches.size(), 0);
    for (int e = 0; e < t.size(); ++e)
        if (t.patch(e) >= 0) ++perPatch[std::size_t(t.patch(e))];
    const int largest = *std::max_element(perPatch.begin(), perPatch.end());
    std::printf("[ bounds ] %d elements, largest patch tree %d\n", t.size(), largest);
    ASSERT_GE(largest, 2048);
    ASSERT_EQ(t.size(), two.elements().size());
    int below = 0, above = 0;
    for (int e = 0; e < t.size(); ++e) {
        ASSERT_EQ(one.radiosityLower()[e], two.radiosityLower()[e]) << e;
        ASSERT_EQ(one.radiosityUpper()[e], two.radiosityUpper()[e]) << e;
        below += luminance(one.radiosityLower()[e]) > luminance(one.radiosity()[e]) * (1 + 1e-3);
        above += luminance(one.radiosityUpper()[e]) < luminance(one.radiosity()[e]) * (1 - 1e-3);
    }
    EXPECT_EQ(one.stats()["bounds_iterations"], two.stats()["bounds_iterations"]);
    // The bounds bracket the solution they were solved around.
    EXPECT_EQ(below, 0);
    EXPECT_EQ(above, 0);
}
