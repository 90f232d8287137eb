#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/log.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/core/weighted_visibility.h>
#include <hrad/discontinuity/contact_split.h>
#include <hrad/discontinuity/dm_output.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/hierarchical_dm.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

namespace hrad {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Emitter {
    int patch = -1;
    Color exitance{0.0};
    std::vector<Vec3> polygon;
    Vec3 normal{0.0};
    bool twoSided = false;
    PolygonSampler sampler;
};

/// Direct irradiance at x (normal n, on `patch`) from every emitter: Lambert's
/// unoccluded factor times the kernel-weighted visible fraction of stratified
/// shadow rays (a ratio estimator, exact where the emitter is fully visible or
/// hidden).
struct DirectLight {
    const Scene& scene;
    const Visibility& vis;
    std::vector<Emitter> emitters;
    int rays = 64;

    DirectLight(const Scene& s, const Visibility& v, int n) : scene(s), vis(v), rays(n) {
        for (int p = 0; p < int(s.patches.size()); ++p) {
            const Material& m = s.material(s.patches[p]);
            if (!m.isEmitter()) continue;
            const Patch& P = s.patches[p];
            emitters.push_back(
                {p, m.exitance(), P.vertices, P.normal(), m.twoSided, PolygonSampler(P.vertices)});
        }
    }

    Color at(int patch, Vec3 x, std::uint64_t seed, std::uint64_t& rayCount) const {
        const Vec3 n = scene.patches[patch].normal();
        Color e(0.0);
        std::vector<Vec3> pts;
        std::vector<SegmentQuery> q;
        std::vector<std::uint8_t> blocked;
        for (const Emitter& em : emitters) {
            if (em.patch == patch) continue;
            const double F = pointPolygonFormFactor(x, n, em.polygon, em.normal, em.twoSided);
            if (!(F > 0.0)) continue;
            Rng rng(hashSeed(seed, std::uint64_t(em.patch)));
            stratifiedPoints(em.sampler, rays, rng, pts);
            q.clear();
            for (const Vec3& y : pts) q.push_back({x, y, patch, em.patch});
            blocked.assign(q.size(), 0);
            vis.occluded(q, blocked);
            rayCount += q.size();
            const double visible =
                kernelWeightedVisibleFraction(q, blocked, n, em.normal, em.twoSided);
            e += em.exitance * (F * visible);
        }
        return e;
    }
};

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
    const DiscontinuitySet set = computeDiscontinuities(scene, discontinuityOptions);
    log().info("discontinuities: {} segments (D0 {}, D1 {}, D2 {}) in {:.3f} s", set.segmentCount(),
               set.stats.segmentsByOrder[0], set.stats.segmentsByOrder[1],
               set.stats.segmentsByOrder[2], set.stats.seconds);

    // 2. The hierarchy, split along them first.
    const auto tSplit = Clock::now();
    HierarchicalSolver solver(scene, vis, options.hierarchy);
    std::int64_t splits = 0;
    if (options.splitElements) {
        std::vector<std::array<Vec2, 2>> segs;
        for (int p = 0; p < int(set.perPatch.size()); ++p) {
            segs.clear();
            for (const auto& s : set.perPatch[p]) segs.push_back({s.a, s.b});
            if (!segs.empty()) splits += solver.splitAlongSegments(p, segs);
        }
    }
    const double splitSeconds = secondsSince(tSplit);
    solver.run(onPass);

    // 3. The display mesh.
    DisplayMeshOptions displayOptions = options.displayMesh;
    if (!displayOptions.progress) displayOptions.progress = options.hierarchy.progress;
    const DisplayMesh dm = buildDisplayMesh(scene, set, displayOptions);
    const ContactSplitMesh mesh = splitAtContacts(scene, dm, set, displayOptions.progress);

    // 4. Final gather at vertices and triangle centroids.
    const auto tGather = Clock::now();
    const DirectLight direct(scene, vis, options.gatherRays);
    const std::size_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
    std::vector<GatherPoint> points = mesh.gather;
    points.reserve(nv + nt);
    for (std::size_t t = 0; t < nt; ++t) {
        const auto& tri = mesh.triangles[t];
        points.push_back(
            {dm.trianglePatch[t],
             (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0});
    }
    std::vector<Color> value(points.size(), Color(0.0));
    std::vector<std::uint64_t> rays(points.size(), 0);
    const std::uint64_t seed = hashSeed(options.hierarchy.seed, 0x646d67ULL);
    tbb::task_arena arena(options.hierarchy.threads > 0 ? options.hierarchy.threads
                                                        : tbb::task_arena::automatic);
    ProgressReporter report(options.hierarchy.progress, "final gather (display mesh)",
                            points.size(), "points");
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, points.size(), 64), [&](const auto& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i) {
                    const GatherPoint& g = points[i];
                    const Material& m = scene.material(scene.patches[g.patch]);
                    const std::uint64_t key = hashSeed(seed, i);
                    const Color h = direct.at(g.patch, g.x, key, rays[i]) +
                                    solver.gatherAt(g.patch, g.x, true, options.indirectRays,
                                                    hashSeed(key, 1), rays[i]);
                    value[i] = m.exitance() + m.reflectance * h;
                }
                report.advance(r.size());
            });
    });
    report.finish();
    std::uint64_t gatherRays = 0;
    for (const std::uint64_t r : rays) gatherRays += r;
    const double gatherSeconds = secondsSince(tGather);

    HierarchicalDMResult out;
    out.leaves = solver.meshSolution();
    out.links = solver.linksPolyData();
    out.discontinuities = discontinuityPolyData(set);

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
    stats["discontinuity"] = discontinuityJson(set.stats);
    stats["discontinuity"]["element_splits"] = splits;
    stats["discontinuity"]["split_seconds"] = splitSeconds;
    stats["display_mesh"] = displayMeshJson(dm.stats, options.displayMesh);
    stats["display_mesh"]["contact_vertex_copies"] = mesh.contactCopies;
    stats["final_gather"] = {{"points", points.size()},
                             {"emitters", direct.emitters.size()},
                             {"rays_per_emitter", options.gatherRays},
                             {"rays", gatherRays},
                             {"seconds", gatherSeconds}};
    stats["dm_time_seconds"] = set.stats.seconds + dm.stats.seconds + splitSeconds;
    stats["split_elements"] = options.splitElements;
    d.stats = stats;
    d.convergence = out.leaves.convergence;
    out.leaves.stats = stats;
    return out;
}

}  // namespace hrad
