// Adaptive subdivision with substructuring (Cohen, Greenberg, Immel, Brock 1986).
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/subdivision.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/adaptive.h>
#include <hrad/solvers/form_factor_matrix.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <numeric>

namespace hrad {

nlohmann::json AdaptiveOptions::toJson() const {
    return {{"coarse",
             {{"max_edge_relative", coarse.maxEdgeRelative},
              {"max_edge", coarse.maxEdge},
              {"elements_per_patch", coarse.elementsPerPatch}}},
            {"initial_levels", initialLevels},
            {"max_levels", maxLevels},
            {"threshold", threshold},
            {"min_edge_relative", minEdgeRelative},
            {"max_elements", maxElements},
            {"max_passes", maxPasses},
            {"quadrature_order", quadratureOrder},
            {"quadrature_tolerance", quadratureTolerance},
            {"shadow_rays", shadowRays},
            {"tolerance", tolerance},
            {"max_iterations", maxIterations},
            {"memory_limit", memoryLimit}};
}

namespace {

constexpr std::uint64_t kNoRow = ~std::uint64_t(0);

// Every element ever created, flat; a leaf has firstChild < 0. Split by the
// regular rule of core/subdivision.h, as the hierarchy's elements are.
struct ElementTree {
    std::vector<std::array<Vec3, 4>> corner;
    std::vector<std::uint8_t> cornerCount;
    std::vector<int> coarse, parent, firstChild, level;
    std::vector<std::uint64_t> key;  ///< stable per element: seeds its shadow rays
    std::vector<double> area;
    std::vector<Color> radiosity;
    std::vector<std::uint64_t> rowBegin, rowEnd;  ///< element-to-patch row in the pool

    std::size_t size() const { return coarse.size(); }
    std::span<const Vec3> polygon(std::size_t e) const {
        return {corner[e].data(), std::size_t(cornerCount[e])};
    }
    int add(std::span<const Vec3> poly, int coarsePatch, int par, int lvl, std::uint64_t k,
            Color b) {
        HRAD_ASSERT(poly.size() == 3 || poly.size() == 4, "element with {} corners", poly.size());
        std::array<Vec3, 4> c{};
        std::copy(poly.begin(), poly.end(), c.begin());
        corner.push_back(c);
        cornerCount.push_back(std::uint8_t(poly.size()));
        coarse.push_back(coarsePatch);
        parent.push_back(par);
        firstChild.push_back(-1);
        level.push_back(lvl);
        key.push_back(k);
        area.push_back(polygonArea(poly));
        radiosity.push_back(b);
        rowBegin.push_back(kNoRow);
        rowEnd.push_back(kNoRow);
        return int(size() - 1);
    }
    /// Split leaf e into four; children start with the parent's radiosity.
    void split(std::size_t e) {
        const std::array<Vec3, 4> c = corner[e];
        const int nc = cornerCount[e];
        const int first = int(size());
        const RegularSplit<Vec3> kids =
            regularSplit<Vec3>(std::span<const Vec3>(c.data(), std::size_t(nc)));
        for (int k = 0; k < 4; ++k)
            add(kids[std::size_t(k)], coarse[e], int(e), level[e] + 1,
                hashSeed(key[e], std::uint64_t(k) + 1), radiosity[e]);
        firstChild[e] = first;
    }
    double longestEdge(std::size_t e) const {
        double m = 0.0;
        const int nc = cornerCount[e];
        for (int k = 0; k < nc; ++k)
            m = std::max(m, glm::length(corner[e][(k + 1) % nc] - corner[e][k]));
        return m;
    }
};

}  // namespace

AdaptiveResult solveSubstructured(const Scene& scene, const Visibility& vis,
                                  const AdaptiveOptions& opts, const PassCallback& onPass,
                                  const ProgressCallback& progress) {
    if (opts.quadratureOrder < 1) throw Error("quadrature order must be at least 1");
    if (opts.shadowRays < 0) throw Error("shadow rays per pair must not be negative");
    if (opts.initialLevels < 0 || opts.maxLevels < opts.initialLevels)
        throw Error("adaptive subdivision needs 0 <= initial levels <= max levels");
    const auto t0 = std::chrono::steady_clock::now();
    const double diameter = scene.diameter();

    // Patches of the substructuring: a coarse uniform mesh.
    const UniformMesh coarseMesh = buildUniformMesh(scene, opts.coarse);
    const ElementSet patches = elementSet(scene, coarseMesh);
    const std::size_t np = patches.size();
    for (std::size_t p = 0; p < np; ++p)
        HRAD_ASSERT(coarseMesh.cornerCount(p) == 3 || coarseMesh.cornerCount(p) == 4,
                    "coarse element {} has {} corners", p, coarseMesh.cornerCount(p));
    {
        // Element-to-patch rows of every element ever created (interior nodes
        // included, at most 4/3 of the leaves) and the patch matrix.
        const std::size_t maxRows = opts.maxElements + opts.maxElements / 3 + np;
        const std::size_t bytes =
            maxRows * np * (sizeof(std::uint32_t) + sizeof(double)) + csrBytes(np, np * np);
        if (bytes > opts.memoryLimit)
            throwMemoryLimit("the element-to-patch form factors", opts.maxElements, bytes,
                             opts.memoryLimit);
    }
    const RadiositySystem patchSys = radiositySystem(scene, coarseMesh);

    ElementTree tree;
    for (std::size_t p = 0; p < np; ++p)
        tree.add(patches.polygon(p), int(p), -1, 0, hashSeed(p, 0x5eedULL), patchSys.emission[p]);
    for (int l = 0; l < opts.initialLevels; ++l) {
        const std::size_t count = tree.size();
        for (std::size_t e = 0; e < count; ++e)
            if (tree.firstChild[e] < 0) tree.split(e);
    }

    std::vector<std::uint32_t> poolCol;
    std::vector<double> poolVal;
    std::vector<Color> patchB = patchSys.emission;
    AdaptiveResult res;
    res.patches = np;
    const std::uint64_t rays0 = vis.raysCast();
    const double tol = patches.planeTolerance;

    std::vector<std::size_t> leaves;
    auto collectLeaves = [&] {
        leaves.clear();
        for (std::size_t e = 0; e < tree.size(); ++e)
            if (tree.firstChild[e] < 0) leaves.push_back(e);
    };
    auto emissionOf = [&](std::size_t e) { return patchSys.emission[tree.coarse[e]]; };
    auto reflectanceOf = [&](std::size_t e) { return patchSys.reflectance[tree.coarse[e]]; };

    // The result as it stands: leaves, their radiosity, energy balance.
    auto snapshot = [&] {
        AdaptiveResult& r = res;
        r.elements = ElementSet{};
        r.elements.planeTolerance = tol;
        r.level.clear();
        r.coarsePatch.clear();
        r.radiosity.clear();
        r.energy = EnergyBalance{};
        r.storedFactors = 0;
        for (std::size_t e : leaves) {
            const int c = tree.coarse[e];
            r.elements.add(tree.polygon(e), patches.normal[c], patches.patch[c]);
            r.level.push_back(tree.level[e]);
            r.coarsePatch.push_back(c);
            r.radiosity.push_back(tree.radiosity[e]);
            Color h(0.0);
            double rowSum = 0.0;
            for (std::uint64_t k = tree.rowBegin[e]; k < tree.rowEnd[e]; ++k) {
                h += poolVal[k] * patchB[poolCol[k]];
                rowSum += poolVal[k];
            }
            r.storedFactors += tree.rowEnd[e] - tree.rowBegin[e];
            const double a = tree.area[e];
            r.energy.emitted += a * emissionOf(e);
            r.energy.absorbed += a * (Color(1.0) - reflectanceOf(e)) * h;
            r.energy.escaped += a * (1.0 - rowSum) * tree.radiosity[e];
        }
        r.energy.finish();
        r.patchRadiosity = patchB;
        r.rays = vis.raysCast() - rays0;
    };

    using Row = std::vector<std::pair<std::uint32_t, double>>;
    for (int pass = 0; pass < opts.maxPasses; ++pass) {
        collectLeaves();
        res.elementsPerPass.push_back(leaves.size());

        // Rows F_eQ of the leaves that have none yet (new elements only).
        std::vector<std::size_t> fresh;
        for (std::size_t e : leaves)
            if (tree.rowBegin[e] == kNoRow) fresh.push_back(e);
        std::vector<Row> rows(fresh.size());
        std::vector<std::uint64_t> evaluated(fresh.size(), 0);
        ProgressReporter report(progress, fmt::format("form factors (pass {})", pass), fresh.size(),
                                "elements");
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, fresh.size(), 1), [&](const auto& r) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                const std::size_t e = fresh[k];
                const int c = tree.coarse[e];
                const auto pe = tree.polygon(e);
                const Vec3 ne = patches.normal[c];
                const int se = patches.patch[c];
                for (std::size_t q = 0; q < np; ++q) {
                    if (int(q) == c || patches.patch[q] == se) continue;
                    const auto pq = patches.polygon(q);
                    if (!mayInteract(pe, ne, pq, patches.normal[q], tol)) continue;
                    ++evaluated[k];
                    double f = polygonFormFactor(pe, ne, pq, opts.quadratureOrder,
                                                 opts.quadratureTolerance);
                    if (f > 0.0 && opts.shadowRays > 0)
                        f *= visibleFraction(vis, pe, se, pq, patches.patch[q], opts.shadowRays,
                                             hashSeed(tree.key[e], q));
                    if (f > 0.0) rows[k].emplace_back(std::uint32_t(q), f);
                }
                report.advance(1);
            }
        });
        report.finish();
        for (std::size_t k = 0; k < fresh.size(); ++k) {
            const std::size_t e = fresh[k];
            tree.rowBegin[e] = poolCol.size();
            for (const auto& [q, f] : rows[k]) {
                poolCol.push_back(q);
                poolVal.push_back(f);
            }
            tree.rowEnd[e] = poolCol.size();
            res.formFactors += evaluated[k];
        }

        // Patch-to-patch factors: area-weighted averages of the element rows.
        std::vector<std::vector<std::size_t>> leavesOf(np);
        for (std::size_t e : leaves) leavesOf[tree.coarse[e]].push_back(e);
        FormFactorMatrix fp;
        fp.n = np;
        std::vector<Row> patchRows(np);
        tbb::enumerable_thread_specific<std::vector<double>> scratch(
            [np] { return std::vector<double>(np, 0.0); });
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, np), [&](const auto& r) {
            std::vector<double>& acc = scratch.local();
            for (std::size_t p = r.begin(); p != r.end(); ++p) {
                double ap = 0.0;
                for (std::size_t e : leavesOf[p]) ap += tree.area[e];
                for (std::size_t e : leavesOf[p])
                    for (std::uint64_t k = tree.rowBegin[e]; k < tree.rowEnd[e]; ++k)
                        acc[poolCol[k]] += tree.area[e] / ap * poolVal[k];
                for (std::size_t q = 0; q < np; ++q)
                    if (acc[q] != 0.0) {
                        patchRows[p].emplace_back(std::uint32_t(q), acc[q]);
                        acc[q] = 0.0;
                    }
            }
        });
        fp.rowOffset.assign(np + 1, 0);
        for (std::size_t p = 0; p < np; ++p) {
            fp.rowOffset[p + 1] = fp.rowOffset[p] + patchRows[p].size();
            for (const auto& [q, f] : patchRows[p]) {
                fp.column.push_back(q);
                fp.value.push_back(f);
            }
        }

        // Patch system by Gauss-Seidel, warm-started from the previous pass.
        SolverOptions gs;
        gs.tolerance = opts.tolerance;
        gs.maxIterations = opts.maxIterations;
        SolveResult patchSolve = solveGaussSeidel(fp, patchSys, gs, patchB);
        patchB = std::move(patchSolve.radiosity);
        res.history.insert(res.history.end(), patchSolve.history.begin(), patchSolve.history.end());
        res.iterations += patchSolve.iterations;
        res.residual = patchSolve.residual;

        // Element radiosities gathered from the patches.
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 256),
                          [&](const auto& rg) {
                              for (std::size_t k = rg.begin(); k != rg.end(); ++k) {
                                  const std::size_t e = leaves[k];
                                  Color h(0.0);
                                  for (std::uint64_t m = tree.rowBegin[e]; m < tree.rowEnd[e]; ++m)
                                      h += poolVal[m] * patchB[poolCol[m]];
                                  tree.radiosity[e] = emissionOf(e) + reflectanceOf(e) * h;
                              }
                          });
        res.passes = pass + 1;
        if (onPass) {
            snapshot();
            onPass(pass, res);
        }
        if (pass + 1 == opts.maxPasses) break;

        // Subdivision criterion: the largest luminance difference to a
        // neighbour, against the mean luminance of the solution.
        double areaSum = 0.0, lumSum = 0.0;
        for (std::size_t e : leaves) {
            areaSum += tree.area[e];
            lumSum += tree.area[e] * luminance(tree.radiosity[e]);
        }
        const double ref = areaSum > 0.0 ? lumSum / areaSum : 0.0;
        if (ref <= 0.0) break;
        std::vector<double> diff(tree.size(), 0.0);
        {
            std::vector<std::vector<std::size_t>> onPatch(scene.patches.size());
            for (std::size_t e : leaves) onPatch[patches.patch[tree.coarse[e]]].push_back(e);
            std::vector<Vec2> lo(tree.size()), hi(tree.size());
            const double eps = 1e-7 * diameter;
            for (std::size_t s = 0; s < onPatch.size(); ++s) {
                auto& list = onPatch[s];
                const Frame& fr = scene.patches[s].frame;
                for (std::size_t e : list) {
                    lo[e] = Vec2(kInf);
                    hi[e] = Vec2(-kInf);
                    for (const Vec3& v : tree.polygon(e)) {
                        const Vec2 q = fr.toLocal(v);
                        lo[e] = glm::min(lo[e], q);
                        hi[e] = glm::max(hi[e], q);
                    }
                }
                std::sort(list.begin(), list.end(), [&](std::size_t a, std::size_t b) {
                    return lo[a].x < lo[b].x || (lo[a].x == lo[b].x && a < b);
                });
                for (std::size_t ia = 0; ia < list.size(); ++ia) {
                    const std::size_t a = list[ia];
                    for (std::size_t ib = ia + 1; ib < list.size(); ++ib) {
                        const std::size_t b = list[ib];
                        if (lo[b].x > hi[a].x + eps) break;
                        if (lo[b].y > hi[a].y + eps || lo[a].y > hi[b].y + eps) continue;
                        const double d =
                            std::abs(luminance(tree.radiosity[a]) - luminance(tree.radiosity[b]));
                        diff[a] = std::max(diff[a], d);
                        diff[b] = std::max(diff[b], d);
                    }
                }
            }
        }
        std::vector<std::size_t> candidates;
        const double minEdge = opts.minEdgeRelative * diameter;
        for (std::size_t e : leaves)
            if (diff[e] > opts.threshold * ref && tree.level[e] < opts.maxLevels &&
                tree.longestEdge(e) > minEdge)
                candidates.push_back(e);
        if (candidates.empty()) break;
        std::sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) {
            return diff[a] > diff[b] || (diff[a] == diff[b] && a < b);
        });
        std::size_t count = leaves.size(), splits = 0;
        for (std::size_t e : candidates) {
            if (count + 3 > opts.maxElements) {
                res.budgetReached = true;
                break;
            }
            tree.split(e);
            count += 3;
            ++splits;
        }
        if (splits == 0) break;
    }

    collectLeaves();
    snapshot();
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace hrad
