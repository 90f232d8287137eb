#include <hrad/core/compute_arena.h>
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/log.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/core/weighted_visibility.h>
#include <hrad/discontinuity/adaptive_display.h>
#include <hrad/discontinuity/contact_split.h>
#include <hrad/discontinuity/dm_output.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/direct_gather.h>
#include <hrad/methods/display_segments.h>
#include <hrad/methods/hierarchical_dm.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>

namespace hrad::methods {
using namespace hrad::hierarchy;
using namespace hrad::dm;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Display-mesh edges shorter than this fraction of the scene diameter are
/// not bisected by the refinement by gathered values (6 mm in a 6 m room).
constexpr double kMinRefinedEdge = 1e-3;

nlohmann::json discontinuityJson(const DiscontinuityStats& s) {
    return {{"emitters", s.emitters},
            {"luminaire_facets", s.luminaireFacets},
            {"wedges_built", s.wedgesBuilt},
            {"wedges_ve", s.wedgesVE},
            {"wedges_ev", s.wedgesEV},
            {"wedges_culled", s.wedgesCulled},
            {"wedges_degenerate", s.wedgesDegenerate},
            {"wedges_empty", s.wedgesEmpty},
            {"candidates_tested", s.candidatesTested},
            {"candidates_culled", s.candidatesCulled},
            {"traces_swept", s.tracesSwept},
            {"traces_hidden", s.tracesHidden},
            {"segments_d0", s.segmentsByOrder[0]},
            {"segments_d1", s.segmentsByOrder[1]},
            {"segments_d2", s.segmentsByOrder[2]},
            {"segments_skipped", s.segmentsSkipped},
            {"coplanar_skipped", s.coplanarSkipped},
            {"features_unselected", s.featuresUnselected},
            {"seconds", s.seconds}};
}

nlohmann::json displayMeshJson(const DisplayMeshStats& s, const DisplayMeshOptions& o) {
    return {{"segments_inserted", s.segmentsInserted},
            {"segments_skipped", s.segmentsSkipped},
            {"conforming_points", s.conformingPoints},
            {"feature_welds", s.featureWelds},
            {"patches_failed", s.patchesFailed},
            {"patches_unrefined", s.patchesUnrefined},
            {"vertices", s.vertices},
            {"triangles", s.triangles},
            {"refine_size_relative", o.refineSize},
            {"shape_bound", o.shapeBound},
            {"seconds", s.seconds}};
}

}  // namespace

HierarchicalDMResult solveHierarchicalDM(const Scene& scene, const Visibility& vis,
                                         const HierarchicalDMOptions& options,
                                         const HierarchicalPassCallback& onPass) {
    if (options.indirectRays < 1)
        throw Error(fmt::format("hierarchical-dm: indirect rays must be >= 1 (got {})",
                                options.indirectRays));
    if (options.gatherRays < 1)
        throw Error(
            fmt::format("hierarchical-dm: gather rays must be >= 1 (got {})", options.gatherRays));
    if (!(options.displayMesh.refineSize >= 0.0))
        throw Error(fmt::format("hierarchical-dm: display-mesh size must be >= 0 (got {})",
                                options.displayMesh.refineSize));
    checkDisplayMeshBudget(scene, options.displayMesh);

    // 1. Discontinuities.
    DiscontinuityOptions discontinuityOptions = options.discontinuities;
    if (!discontinuityOptions.progress) discontinuityOptions.progress = options.hierarchy.progress;
    tbb::task_arena& arena = computeArena(options.hierarchy.threads);
    DiscontinuitySet set;
    arena.execute([&] { set = computeDiscontinuities(scene, discontinuityOptions); });
    log().info("discontinuities: {} segments (D0 {}, D1 {}, D2 {}) in {:.3f} s", set.segmentCount(),
               set.stats.segmentsByOrder[0], set.stats.segmentsByOrder[1],
               set.stats.segmentsByOrder[2], set.stats.seconds);

    // 2. The hierarchy, split along them first.
    const auto tSplit = Clock::now();
    // The trees split along every discontinuity below, D0 included (or,
    // without splitElements, along none): not along the contacts first.
    HierarchicalOptions hierarchyOptions = options.hierarchy;
    hierarchyOptions.contactSplit = false;
    HierarchicalSolver solver(scene, vis, hierarchyOptions);
    std::int64_t splits = 0;
    if (options.splitElements) {
        // D0 first, over the whole patch, then D1/D2 inside the D0 cells:
        // a contact line then cuts the whole region between other contacts
        // (the floor before a block's face ends at the face's plane), as
        // the balanced BSP within one call need not (ElementTree::
        // splitAlongSegments).
        for (const bool contacts : {true, false}) {
            std::vector<std::vector<std::array<Vec2, 2>>> segs(set.perPatch.size());
            for (std::size_t p = 0; p < set.perPatch.size(); ++p)
                for (const auto& s : set.perPatch[p])
                    if ((s.order == 0) == contacts) segs[p].push_back({s.a, s.b});
            splits += solver.splitAlongSegments(segs);
        }
        // The leaves under solids resting on a patch, after the D0 split
        // has cut them off: else the floor under the boxes darkens every
        // link to an element that holds some of it (markHidden).
        solver.markHidden(set);
    }
    const double splitSeconds = secondsSince(tSplit);
    solver.run(onPass);

    // 3. The display mesh, and 4. the hierarchy's leaf solution with its own
    // final gather (mesh.vtp), whose second pass, pulled up the trees, is
    // the source radiosity of the display gather: a third gather, from
    // sources that are themselves gathered rather than the solve's
    // piecewise-constant values. The two are built side by side, neither
    // reading the other: the leaf solution (its vertex welding is serial)
    // on one task from the end of the solve, and on another the display
    // segments' selection, then the display mesh (both parallel over
    // patches).
    DisplayMeshOptions displayOptions = options.displayMesh;
    if (!displayOptions.progress) displayOptions.progress = options.hierarchy.progress;
    DisplaySegmentCounts segmentCounts;
    double selectSeconds = 0.0;
    DisplayMesh dm;
    MeshSolution leafSolution;
    DiscontinuitySet shown;
    arena.execute([&] {
        tbb::task_group meshing;
        meshing.run([&] {
            // The corners of the hierarchy's leaves as display vertices: the
            // mesh is as fine as the solution, wherever the oracle refined.
            const ElementTree& tree = solver.elements();
            displayOptions.extraPoints.assign(scene.patches.size(), {});
            for (int p = 0; p < int(scene.patches.size()); ++p)
                for (const int e : tree.patchLeaves(p))
                    for (const Vec2& c : tree.polygon2d(e))
                        displayOptions.extraPoints[p].push_back(c);
            const auto tSelect = Clock::now();
            shown = selectDisplaySegments(scene, set, solver, options.segmentJump, segmentCounts);
            selectSeconds = secondsSince(tSelect);
            dm = buildDisplayMesh(scene, shown, displayOptions);
        });
        leafSolution = solver.meshSolution();
        meshing.wait();
    });
    std::vector<Color> sourceB =
        leafSolution.stats.contains("final_gather")
            ? pulledUp(solver.elements(), solver.elements().leaves(), leafSolution.radiosity,
                       solver.exposedAreas())
            : std::vector<Color>{};

    // 5. Final gather at the vertices, refinement of the display mesh by the
    // gathered values, then the triangle centroids. Direct light with rays
    // only where the leaf's links to an emitter are not fully visible
    // (direct_gather.h); indirect light over the links at the vertices, and
    // at the centroids the mean of the triangle's vertices: the reflected
    // field is smooth inside a triangle (its jumps are at D0 lines, which
    // are mesh edges with one vertex copy per side).
    const auto tGather = Clock::now();
    const DirectGather direct(scene, vis, solver.elements(), solver.links(), options.gatherRays);
    const std::uint64_t seed = hashSeed(options.hierarchy.seed, 0x646d67ULL);
    DirectGatherCounts directCounts;
    // The cap on ray-cast indirect sources holds where the hierarchy
    // clusters, and nowhere else (HierarchicalDmOptions). The others take
    // their link's visible fraction, evaluated once per link here rather
    // than once per gather point.
    const int sampledSources =
        solver.elements().clusterCount() > 0 ? options.indirectSampledSources : 0;
    const std::vector<double> linkFractions =
        sampledSources > 0 || options.indirectRayShare < 1.0 ? solver.linkVisibleFractions()
                                                             : std::vector<double>{};
    // The far links folded per element (folded_gather.h): partly visible
    // ones too where the gather lets sources take their visible fraction.
    const bool foldPartial = sampledSources > 0;
    // A clustered hierarchy gathers at its leaves' centroids first (4b),
    // from the solve's values, with fields of their own.
    const bool leafSources =
        sourceB.empty() && options.leafSourceGather && solver.elements().clusterCount() > 0;
    std::unique_ptr<FoldedGather> folded;
    if (options.indirectFoldTolerance > 0.0) {
        GatherFoldOptions fo;
        fo.tolerance = options.indirectFoldTolerance;
        fo.degree = std::min(options.indirectFoldDegree, 15);
        fo.raySources = sampledSources;
        // A field costs its nodes' evaluations of every link it folds and
        // saves one per gather point below it: at one point per leaf, it
        // pays only over as many leaves as it has nodes.
        if (leafSources) fo.minLeaves = std::max(fo.minLeaves, (fo.degree + 1) * (fo.degree + 1));
        folded = solver.foldedGather(true, sourceB, linkFractions, 0.02, foldPartial, fo);
    }
    std::uint64_t indirectRayCount = 0;
    GatherCounts indirectCounts;
    std::int64_t indirectGathered = 0, indirectInterpolated = 0;
    // Gathers at `pts` (keys[i] seeds point i): direct light always (by
    // `direct`), the indirect part where gatherIndirect[i] (else it is left
    // as given).
    auto gatherWith = [&](const DirectGather& direct, std::span<const GatherPoint> pts,
                          std::span<const std::uint64_t> keys,
                          std::span<const std::uint8_t> gatherIndirect,
                          std::vector<Color>& directH, std::vector<Color>& indirectH,
                          std::string phase) {
        std::vector<DirectGatherCounts> counts(pts.size());
        std::vector<GatherCounts> visits(pts.size());
        std::vector<std::uint64_t> rays(pts.size(), 0);
        // The points in groups of one patch and neighbouring leaves, whose
        // link factors are evaluated together (HierarchicalSolver::
        // gatherFactors); every point's value is its own, whatever its group.
        const ElementTree& tree = solver.elements();
        std::vector<std::pair<std::int64_t, std::uint32_t>> order(pts.size());
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 256),
                              [&](const auto& r) {
                                  for (std::size_t i = r.begin(); i != r.end(); ++i)
                                      order[i] = {tree.locate(pts[i].patch, pts[i].x),
                                                  std::uint32_t(i)};
                              });
        });
        std::sort(order.begin(), order.end());
        constexpr std::size_t kGroup = 64;
        std::vector<std::size_t> groupStart;
        for (std::size_t i = 0; i < order.size(); ++i)
            if (i == 0 || i - groupStart.back() >= kGroup ||
                pts[order[i].second].patch != pts[order[groupStart.back()].second].patch)
                groupStart.push_back(i);
        groupStart.push_back(order.size());
        ProgressReporter report(options.hierarchy.progress, std::move(phase), pts.size(), "points");
        arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, groupStart.size() - 1), [&](const auto& r) {
                    std::vector<Vec3> xs;
                    std::vector<std::uint32_t> which;
                    std::vector<std::size_t> row;
                    for (std::size_t gi = r.begin(); gi != r.end(); ++gi) {
                        xs.clear();
                        which.clear();
                        for (std::size_t j = groupStart[gi]; j < groupStart[gi + 1]; ++j) {
                            const std::uint32_t i = order[j].second;
                            const GatherPoint& g = pts[i];
                            directH[i] = direct.at(g.patch, g.x, keys[i], counts[i]);
                            if (gatherIndirect[i]) {
                                xs.push_back(g.x);
                                which.push_back(i);
                            }
                        }
                        if (!which.empty()) {
                            const int patch = pts[which[0]].patch;
                            const std::vector<double> F =
                                solver.gatherFactors(patch, xs, row, folded.get());
                            for (std::size_t k = 0; k < which.size(); ++k) {
                                const std::uint32_t i = which[k];
                                indirectH[i] = solver.gatherAt(
                                    patch, xs[k], true, options.indirectRays,
                                    hashSeed(keys[i], 1), rays[i], 0.02, sourceB,
                                    options.indirectRayShare, sampledSources, linkFractions,
                                    std::span<const double>(F).subspan(row[k],
                                                                       row[k + 1] - row[k]),
                                    options.indirectOpenedClusters, &visits[i], folded.get());
                            }
                        }
                        report.advance(groupStart[gi + 1] - groupStart[gi]);
                    }
                });
        });
        report.finish();
        for (std::size_t i = 0; i < pts.size(); ++i) {
            directCounts += counts[i];
            indirectCounts += visits[i];
            indirectRayCount += rays[i];
            (gatherIndirect[i] ? indirectGathered : indirectInterpolated) += 1;
        }
    };
    auto gatherAll = [&](std::span<const GatherPoint> pts, std::span<const std::uint64_t> keys,
                         std::span<const std::uint8_t> gatherIndirect, std::vector<Color>& directH,
                         std::vector<Color>& indirectH, std::string phase) {
        gatherWith(direct, pts, keys, gatherIndirect, directH, indirectH,
                   std::move(phase));
    };
    // The sources' first moments (source_moments.h) may take a dark point's
    // irradiance a rounding below zero, which no light is.
    auto radiosity = [&](int patch, const Color& h) {
        const Material& m = scene.material(scene.patches[patch]);
        return m.exitance() + m.reflectance * glm::max(h, Color(0.0));
    };

    // 4b. A clustered hierarchy has no leaf final gather: the display
    // gather at every leaf's centroid instead, pulled up the trees, is the
    // sources' radiosity (HierarchicalDMOptions::leafSourceGather). Its
    // sources are the solve's; the folded fields, which hold the sources'
    // radiosity, are then built again from the gathered values.
    std::int64_t leafSourcePoints = 0;
    if (leafSources) {
        const ElementTree& tree = solver.elements();
        const std::vector<int> leaves = tree.leaves();
        const std::span<const double> exposed = solver.exposedAreas();
        const std::span<const Color> solved = solver.radiosity();
        std::vector<Color> values(leaves.size());
        std::vector<GatherPoint> pts;
        std::vector<std::uint64_t> keys;
        std::vector<std::size_t> which;
        for (std::size_t i = 0; i < leaves.size(); ++i) {
            const int e = leaves[i];
            values[i] = solved[e];
            // A leaf wholly under a solid neither gathers nor shoots.
            if (!exposed.empty() && !(exposed[std::size_t(e)] > 0.0)) continue;
            pts.push_back({tree.patch(e), tree.centroid(e)});
            keys.push_back(hashSeed(seed, 0x6c656166ULL, tree.key(e)));
            which.push_back(i);
        }
        const std::vector<std::uint8_t> all(pts.size(), 1);
        std::vector<Color> dH(pts.size()), iH(pts.size());
        // More direct rays than at a display vertex (leafSourceRays): a
        // leaf's noise goes to every point that gathers from it.
        const DirectGather leafDirect(
            scene, vis, tree, solver.links(),
            options.leafSourceRays > 0 ? options.leafSourceRays : options.gatherRays);
        gatherWith(leafDirect, pts, keys, all, dH, iH, "final gather (leaf sources)");
        for (std::size_t k = 0; k < pts.size(); ++k)
            values[which[k]] = radiosity(pts[k].patch, dH[k] + iH[k]);
        leafSourcePoints = std::int64_t(pts.size());
        sourceB = pulledUp(tree, leaves, values, exposed);
        if (folded) {
            GatherFoldOptions fo;
            fo.tolerance = options.indirectFoldTolerance;
            fo.degree = std::min(options.indirectFoldDegree, 15);
            fo.raySources = sampledSources;
            folded = solver.foldedGather(true, sourceB, linkFractions, 0.02, foldPartial, fo);
        }
    }

    ContactSplitMesh mesh = splitAtContacts(scene, dm, shown, displayOptions.progress);
    std::vector<DisplayValue> vertexValue(mesh.vertices.size());
    // A patch smaller than the display mesh's floor (DisplayMeshOptions::
    // shapeFloor of its size bound: the facets of tessellated knobs and
    // cables, a few millimetres across) that the hierarchy left whole has
    // no variation the mesh could show: its display vertices take the value
    // gathered once at its centroid instead of a gather each
    // (HierarchicalDMOptions::smallLeafVertices). A leaf that refinement
    // made that small (at a contact line) keeps its vertices' gathers: the
    // oracle split it where the field varies. So do leaves under a solid.
    std::int64_t verticesFromLeaves = 0, smallLeaves = 0;
    {
        const ElementTree& tree = solver.elements();
        const std::size_t nv = mesh.vertices.size();
        const double floor =
            displayOptions.shapeFloor * displayOptions.refineSize * scene.diameter();
        // Per patch, its root element where that is a small whole leaf, else -1.
        std::vector<int> smallRoot(scene.patches.size(), -1);
        if (options.smallLeafVertices && floor > 0.0) {
            const std::span<const double> exposed = solver.exposedAreas();
            std::vector<Vec3> poly;
            for (std::size_t p = 0; p < scene.patches.size(); ++p) {
                const int e = tree.root(int(p));
                if (!tree.isLeaf(e)) continue;
                if (!exposed.empty() && !(exposed[std::size_t(e)] > 0.0)) continue;
                tree.polygon(e, poly);
                double d2 = 0.0;
                for (const Vec3& a : poly)
                    for (const Vec3& b : poly) d2 = std::max(d2, glm::dot(a - b, a - b));
                if (d2 < floor * floor) smallRoot[p] = e;
            }
        }
        // The points gathered: every other vertex, and each small leaf's
        // centroid once (in ascending leaf order; slot: its point, by patch).
        std::vector<GatherPoint> pts;
        std::vector<std::uint64_t> keys;
        std::vector<std::size_t> at;
        std::vector<int> leavesUsed;
        for (std::size_t i = 0; i < nv; ++i) {
            const int e = smallRoot[std::size_t(mesh.gather[i].patch)];
            if (e >= 0) {
                leavesUsed.push_back(e);
                continue;
            }
            pts.push_back(mesh.gather[i]);
            keys.push_back(hashSeed(seed, i));
            at.push_back(i);
        }
        std::sort(leavesUsed.begin(), leavesUsed.end());
        leavesUsed.erase(std::unique(leavesUsed.begin(), leavesUsed.end()), leavesUsed.end());
        const std::size_t nvGathered = pts.size();
        std::vector<std::size_t> slot(scene.patches.size(), 0);
        for (const int e : leavesUsed) {
            slot[std::size_t(tree.patch(e))] = pts.size();
            pts.push_back({tree.patch(e), tree.centroid(e)});
            keys.push_back(hashSeed(seed, 0x736d6c6cULL, tree.key(e)));
        }
        const std::vector<std::uint8_t> all(pts.size(), 1);
        std::vector<Color> dH(pts.size()), iH(pts.size());
        gatherAll(pts, keys, all, dH, iH, "final gather (display vertices)");
        for (std::size_t k = 0; k < nvGathered; ++k)
            vertexValue[at[k]] = {radiosity(pts[k].patch, dH[k] + iH[k]), iH[k], dH[k]};
        for (std::size_t i = 0; i < nv; ++i) {
            const std::size_t p = std::size_t(mesh.gather[i].patch);
            if (smallRoot[p] < 0) continue;
            const std::size_t k = slot[p];
            vertexValue[i] = {radiosity(pts[k].patch, dH[k] + iH[k]), iH[k], dH[k]};
            ++verticesFromLeaves;
        }
        smallLeaves = std::int64_t(leavesUsed.size());
    }
    AdaptiveDisplayStats refined;
    refined.verticesBefore = refined.vertices = std::int64_t(mesh.vertices.size());
    if (options.refineTolerance > 0) {
        AdaptiveDisplayOptions ro;
        ro.tolerance = options.refineTolerance;
        ro.minEdge = kMinRefinedEdge * scene.diameter();
        ro.maxVertices =
            std::int64_t(options.verticesPerLeaf * double(solver.elements().leaves().size()));
        double meanValue = 0.0;
        for (const DisplayValue& v : vertexValue) meanValue += luminance(v.radiosity);
        meanValue /= double(std::max<std::size_t>(vertexValue.size(), 1));
        const double floor = ro.floorFraction * meanValue;
        int batches = 0;
        // A midpoint's indirect part is gathered where its ends' reflected
        // indirect light differs by more than the tolerance, else it is
        // their mean: the interpolation the display would make anyway.
        const MidpointValues values = [&](std::span<const EdgeMidpoint> mids,
                                          std::span<const DisplayValue> at,
                                          std::span<DisplayValue> out) {
            const std::size_t n = mids.size();
            std::vector<GatherPoint> pts(n);
            std::vector<std::uint64_t> keys(n);
            std::vector<std::uint8_t> want(n);
            std::vector<Color> dH(n), iH(n);
            for (std::size_t i = 0; i < n; ++i) {
                const EdgeMidpoint& m = mids[i];
                pts[i] = m.g;
                keys[i] = hashSeed(seed, std::uint64_t(m.a) + 1, std::uint64_t(m.b) + 1);
                const Color& rho = scene.material(scene.patches[m.g.patch]).reflectance;
                const Color ia = rho * at[m.a].indirect, ib = rho * at[m.b].indirect;
                const double la = luminance(ia), lb = luminance(ib);
                want[i] =
                    std::abs(la - lb) > options.refineTolerance * std::max(0.5 * (la + lb), floor);
                iH[i] = 0.5 * (at[m.a].indirect + at[m.b].indirect);
            }
            gatherAll(pts, keys, want, dH, iH,
                      fmt::format("final gather (display refinement, batch {})", ++batches));
            for (std::size_t i = 0; i < n; ++i)
                out[i] = {radiosity(pts[i].patch, dH[i] + iH[i]), iH[i], dH[i]};
        };
        refined = refineDisplayByValues(mesh, vertexValue, ro, values);
    }

    const std::size_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
    std::vector<GatherPoint> points(nt);
    std::vector<int> trianglePatch(nt);
    std::vector<Color> value(nt);
    std::int64_t cellsGathered = 0;
    {
        std::vector<std::uint64_t> keys(nt);
        std::vector<Color> dH(nt), iH(nt);
        // A triangle's direct light is gathered at its centroid unless its
        // vertices' reflected direct light agrees within cellTolerance (of
        // the larger of their mean and a quarter of the mesh's mean): there
        // the field is smooth over the triangle, whose corners are its only
        // samples the display interpolates anyway, and the mean of three
        // corners estimates the triangle's mean as the centroid does (both
        // within O(h^2) of it: the trapezoid and the midpoint rule) with a
        // third of the one sample's shadow-ray variance. Where the
        // vertices disagree (a penumbra, a kept shadow edge near), the
        // centroid is gathered.
        double meanVertex = 0.0;
        for (const DisplayValue& v : vertexValue) meanVertex += luminance(v.radiosity);
        meanVertex /= double(std::max<std::size_t>(vertexValue.size(), 1));
        const double cellFloor = 0.25 * meanVertex;
        std::vector<GatherPoint> gathered;
        std::vector<std::uint64_t> gatheredKeys;
        std::vector<std::uint32_t> gatheredAt;
        for (std::size_t t = 0; t < nt; ++t) {
            const auto& tri = mesh.triangles[t];
            trianglePatch[t] = mesh.vertexPatch[tri[0]];
            points[t] = {
                trianglePatch[t],
                (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0};
            keys[t] = hashSeed(seed, nv + t);
            iH[t] = (vertexValue[tri[0]].indirect + vertexValue[tri[1]].indirect +
                     vertexValue[tri[2]].indirect) /
                    3.0;
            bool smooth = options.cellTolerance > 0.0;
            if (smooth) {
                const Color& rho = scene.material(scene.patches[trianglePatch[t]]).reflectance;
                double lo = kInf, hi = -kInf, mean = 0.0;
                for (int k = 0; k < 3; ++k) {
                    const double l = luminance(rho * vertexValue[tri[k]].direct);
                    lo = std::min(lo, l);
                    hi = std::max(hi, l);
                    mean += l / 3.0;
                }
                smooth = hi - lo <= options.cellTolerance * std::max(mean, cellFloor);
            }
            if (smooth) {
                dH[t] = (vertexValue[tri[0]].direct + vertexValue[tri[1]].direct +
                         vertexValue[tri[2]].direct) /
                        3.0;
            } else {
                gathered.push_back(points[t]);
                gatheredKeys.push_back(keys[t]);
                gatheredAt.push_back(std::uint32_t(t));
            }
        }
        cellsGathered = std::int64_t(gathered.size());
        if (gathered.size() == nt) {
            const std::vector<std::uint8_t> none(nt, 0);
            gatherAll(points, keys, none, dH, iH, "final gather (display triangles)");
        } else {
            const std::size_t ng = gathered.size();
            std::vector<Color> gdH(ng), giH(ng);
            const std::vector<std::uint8_t> none(ng, 0);
            gatherAll(gathered, gatheredKeys, none, gdH, giH, "final gather (display triangles)");
            for (std::size_t k = 0; k < ng; ++k) dH[gatheredAt[k]] = gdH[k];
        }
        for (std::size_t t = 0; t < nt; ++t) value[t] = radiosity(trianglePatch[t], dH[t] + iH[t]);
    }
    const double gatherSeconds = secondsSince(tGather);

    HierarchicalDMResult out;
    out.leaves = std::move(leafSolution);
    out.links = solver.linksPolyData();
    out.discontinuities = discontinuityPolyData(set);
    out.highOrder = solver.lagrangeMesh();

    MeshSolution& d = out.display;
    d.method = "hierarchical-dm";
    d.vertices = mesh.vertices;
    // A triangle's level and element_id are those of the hierarchy leaf that
    // holds its centroid.
    const ElementTree& tree = solver.elements();
    std::vector<double> leafId(nt);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 1024), [&](const auto& r) {
            for (std::size_t t = r.begin(); t != r.end(); ++t)
                leafId[t] = tree.locate(trianglePatch[t], points[t].x);
        });
    });
    for (std::size_t t = 0; t < nt; ++t) {
        const auto& tri = mesh.triangles[t];
        const std::uint32_t c[3] = {std::uint32_t(tri[0]), std::uint32_t(tri[1]),
                                    std::uint32_t(tri[2])};
        d.addElement(c, trianglePatch[t], tree.level(int(leafId[t])), value[t]);
    }
    d.extraCellData.push_back(DataArray::scalar("element_id", std::move(leafId)));
    d.vertexRadiosity.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) d.vertexRadiosity[i] = vertexValue[i].radiosity;

    nlohmann::json stats = out.leaves.stats;
    // The hierarchy's own gather at the leaves (mesh.vtp) keeps its numbers.
    if (stats.contains("final_gather")) stats["leaf_final_gather"] = stats["final_gather"];
    stats["discontinuity"] = discontinuityJson(set.stats);
    stats["discontinuity"]["element_splits"] = splits;
    stats["discontinuity"]["split_seconds"] = splitSeconds;
    stats["display_mesh"] = displayMeshJson(dm.stats, options.displayMesh);
    stats["display_mesh"]["contact_vertex_copies"] = mesh.contactCopies;
    stats["display_mesh"]["segments_kept"] = segmentCounts.kept;
    stats["display_mesh"]["segments_dropped"] = segmentCounts.dropped;
    stats["display_mesh"]["segment_jump"] = options.segmentJump;
    stats["display_mesh"]["select_seconds"] = selectSeconds;
    stats["display_mesh"]["hierarchy_leaves"] = solver.elements().leaves().size();
    stats["display_mesh"]["refinement"] = {{"tolerance", options.refineTolerance},
                                           {"rounds", refined.rounds},
                                           {"midpoints_tested", refined.midpointsTested},
                                           {"edges_split", refined.edgesSplit},
                                           {"closure_splits", refined.closureSplits},
                                           {"vertices_before", refined.verticesBefore},
                                           {"vertices", nv},
                                           {"triangles", nt}};
    stats["final_gather"] = {{"points", std::int64_t(nv) - verticesFromLeaves + smallLeaves +
                                            cellsGathered +
                                            refined.midpointsTested -
                                            (refined.vertices - refined.verticesBefore)},
                             {"indirect_points", indirectGathered},
                             {"indirect_interpolated", indirectInterpolated},
                             {"cells_gathered", cellsGathered},
                             {"cells_interpolated", std::int64_t(nt) - cellsGathered},
                             {"cell_tolerance", options.cellTolerance},
                             {"emitters", direct.emitterCount()},
                             {"rays_per_point", options.gatherRays},
                             {"rays", directCounts.rays + indirectRayCount},
                             {"rays_direct", directCounts.rays},
                             {"rays_indirect", indirectRayCount},
                             {"emitter_links_exact", directCounts.fullLinks},
                             {"emitter_links_sampled", directCounts.sampledLinks},
                             {"emitter_links_skipped", directCounts.skippedLinks},
                             {"emitter_factors", directCounts.factors},
                             {"seconds", gatherSeconds}};
    // Where the indirect gather's work went, summed over its points.
    stats["final_gather"]["indirect_visits"] = {
        {"points", indirectCounts.points},
        {"links_at_leaf", indirectCounts.linksAtLeaf},
        {"links_at_ancestors", indirectCounts.linksAtAncestors},
        {"links_at_clusters_above", indirectCounts.linksAtClustersAbove},
        {"sources_full", indirectCounts.sourcesFull},
        {"sources_rays", indirectCounts.sourcesRays},
        {"sources_fraction", indirectCounts.sourcesFraction},
        {"clusters_full", indirectCounts.clustersFull},
        {"clusters_rays", indirectCounts.clustersRays},
        {"clusters_fraction", indirectCounts.clustersFraction},
        {"emitter_sources", indirectCounts.emitterSources},
        {"links_folded", indirectCounts.linksFolded},
        {"fields_read", indirectCounts.fieldsRead}};
    stats["final_gather"]["leaf_source_points"] = leafSourcePoints;
    stats["final_gather"]["vertices_from_small_leaves"] = verticesFromLeaves;
    stats["final_gather"]["small_leaves"] = smallLeaves;
    if (folded) {
        stats["final_gather"]["folded"] = folded->stats();
        stats["final_gather"]["folded"]["tolerance"] = options.indirectFoldTolerance;
        stats["final_gather"]["folded"]["partial"] = foldPartial;
    }
    if (!linkFractions.empty()) {
        // Links whose visible fraction is unknown, which take one half where
        // a point does not cast rays to their source.
        std::int64_t unknown = 0;
        for (std::size_t l = 0; l < linkFractions.size(); ++l)
            unknown += linkFractions[l] < 0.0 && solver.elements().kind(solver.links().receiver[l]) !=
                                                     ElementTree::Kind::Cluster;
        stats["final_gather"]["indirect_sampled_sources"] = sampledSources;
        stats["final_gather"]["links_without_fraction"] = unknown;
    }
    stats["dm_time_seconds"] = set.stats.seconds + dm.stats.seconds + splitSeconds;
    stats["split_elements"] = options.splitElements;
    d.stats = stats;
    d.convergence = out.leaves.convergence;
    out.leaves.stats = stats;
    return out;
}

}  // namespace hrad::methods
