#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/log.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/core/weighted_visibility.h>
#include <hrad/discontinuity/contact_split.h>
#include <hrad/discontinuity/dm_output.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/direct_gather.h>
#include <hrad/methods/display_segments.h>
#include <hrad/methods/hierarchical_dm.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

namespace hrad {
using namespace hrad::hierarchy;
using namespace hrad::dm;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

nlohmann::json discontinuityJson(const DiscontinuityStats& s) {
    return {{"emitters", s.emitters},
            {"wedges_built", s.wedgesBuilt},
            {"wedges_ve", s.wedgesVE},
            {"wedges_ev", s.wedgesEV},
            {"wedges_culled", s.wedgesCulled},
            {"wedges_degenerate", s.wedgesDegenerate},
            {"wedges_empty", s.wedgesEmpty},
            {"candidates_tested", s.candidatesTested},
            {"candidates_culled", s.candidatesCulled},
            {"segments_d0", s.segmentsByOrder[0]},
            {"segments_d1", s.segmentsByOrder[1]},
            {"segments_d2", s.segmentsByOrder[2]},
            {"segments_skipped", s.segmentsSkipped},
            {"coplanar_skipped", s.coplanarSkipped},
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
    tbb::task_arena arena(options.hierarchy.threads > 0 ? options.hierarchy.threads
                                                        : tbb::task_arena::automatic);
    DiscontinuitySet set;
    arena.execute([&] { set = computeDiscontinuities(scene, discontinuityOptions); });
    log().info("discontinuities: {} segments (D0 {}, D1 {}, D2 {}) in {:.3f} s", set.segmentCount(),
               set.stats.segmentsByOrder[0], set.stats.segmentsByOrder[1],
               set.stats.segmentsByOrder[2], set.stats.seconds);

    // 2. The hierarchy, split along them first.
    const auto tSplit = Clock::now();
    HierarchicalSolver solver(scene, vis, options.hierarchy);
    std::int64_t splits = 0;
    if (options.splitElements) {
        std::vector<std::vector<std::array<Vec2, 2>>> segs(set.perPatch.size());
        for (std::size_t p = 0; p < set.perPatch.size(); ++p)
            for (const auto& s : set.perPatch[p]) segs[p].push_back({s.a, s.b});
        splits = solver.splitAlongSegments(segs);
    }
    const double splitSeconds = secondsSince(tSplit);
    solver.run(onPass);

    // 3. The display mesh.
    DisplayMeshOptions displayOptions = options.displayMesh;
    if (!displayOptions.progress) displayOptions.progress = options.hierarchy.progress;
    // The corners of the hierarchy's leaves as display vertices: the mesh is
    // as fine as the solution, wherever the oracle refined.
    {
        const ElementTree& tree = solver.elements();
        displayOptions.extraPoints.assign(scene.patches.size(), {});
        for (int p = 0; p < int(scene.patches.size()); ++p)
            for (const int e : tree.patchLeaves(p))
                for (const Vec2& c : tree.polygon2d(e)) displayOptions.extraPoints[p].push_back(c);
    }
    DisplaySegmentCounts segmentCounts;
    const DiscontinuitySet shown =
        selectDisplaySegments(scene, set, solver, options.segmentJump, segmentCounts);
    const DisplayMesh dm = buildDisplayMesh(scene, shown, displayOptions);
    const ContactSplitMesh mesh = splitAtContacts(scene, dm, shown, displayOptions.progress);

    // 4. Final gather at vertices and triangle centroids. Direct light with
    // rays only where the leaf's links to an emitter are not fully visible
    // (direct_gather.h); indirect light at the vertices over the links, and
    // at the centroids the mean of the triangle's vertices: the reflected
    // field is smooth inside a triangle (its jumps are at D0 lines, which
    // are mesh edges with one vertex copy per side).
    const auto tGather = Clock::now();
    const DirectGather direct(scene, vis, solver.elements(), solver.links(), options.gatherRays);
    const std::size_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
    std::vector<GatherPoint> points = mesh.gather;
    points.reserve(nv + nt);
    for (std::size_t t = 0; t < nt; ++t) {
        const auto& tri = mesh.triangles[t];
        points.push_back(
            {dm.trianglePatch[t],
             (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0});
    }
    std::vector<Color> directH(points.size(), Color(0.0)), indirectH(nv, Color(0.0));
    std::vector<DirectGatherCounts> counts(points.size());
    std::vector<std::uint64_t> indirectRays(nv, 0);
    const std::uint64_t seed = hashSeed(options.hierarchy.seed, 0x646d67ULL);
    ProgressReporter report(options.hierarchy.progress, "final gather (display mesh)",
                            points.size(), "points");
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, points.size(), 64), [&](const auto& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i) {
                    const GatherPoint& g = points[i];
                    const std::uint64_t key = hashSeed(seed, i);
                    directH[i] = direct.at(g.patch, g.x, key, counts[i]);
                    if (i < nv)
                        indirectH[i] = solver.gatherAt(g.patch, g.x, true, options.indirectRays,
                                                       hashSeed(key, 1), indirectRays[i]);
                }
                report.advance(r.size());
            });
    });
    report.finish();
    std::vector<Color> value(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        Color h = directH[i];
        if (i < nv) {
            h += indirectH[i];
        } else {
            const auto& tri = mesh.triangles[i - nv];
            h += (indirectH[tri[0]] + indirectH[tri[1]] + indirectH[tri[2]]) / 3.0;
        }
        const Material& m = scene.material(scene.patches[points[i].patch]);
        value[i] = m.exitance() + m.reflectance * h;
    }
    DirectGatherCounts directCounts;
    for (const DirectGatherCounts& c : counts) directCounts += c;
    std::uint64_t indirectRayCount = 0;
    for (const std::uint64_t r : indirectRays) indirectRayCount += r;
    const double gatherSeconds = secondsSince(tGather);

    HierarchicalDMResult out;
    out.leaves = solver.meshSolution();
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
    for (std::size_t t = 0; t < nt; ++t) {
        const auto& tri = mesh.triangles[t];
        const std::uint32_t c[3] = {std::uint32_t(tri[0]), std::uint32_t(tri[1]),
                                    std::uint32_t(tri[2])};
        const int leaf = tree.locate(dm.trianglePatch[t], points[nv + t].x);
        leafId[t] = leaf;
        d.addElement(c, dm.trianglePatch[t], tree.level(leaf), value[nv + t]);
    }
    d.extraCellData.push_back(DataArray::scalar("element_id", std::move(leafId)));
    d.vertexRadiosity.assign(value.begin(), value.begin() + std::ptrdiff_t(nv));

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
    stats["display_mesh"]["hierarchy_leaves"] = solver.elements().leaves().size();
    stats["final_gather"] = {{"points", points.size()},
                             {"indirect_points", nv},
                             {"emitters", direct.emitterCount()},
                             {"rays_per_point", options.gatherRays},
                             {"rays", directCounts.rays + indirectRayCount},
                             {"rays_direct", directCounts.rays},
                             {"rays_indirect", indirectRayCount},
                             {"emitter_links_exact", directCounts.fullLinks},
                             {"emitter_links_sampled", directCounts.sampledLinks},
                             {"emitter_links_skipped", directCounts.skippedLinks},
                             {"seconds", gatherSeconds}};
    stats["dm_time_seconds"] = set.stats.seconds + dm.stats.seconds + splitSeconds;
    stats["split_elements"] = options.splitElements;
    d.stats = stats;
    d.convergence = out.leaves.convergence;
    out.leaves.stats = stats;
    return out;
}

}  // namespace hrad
