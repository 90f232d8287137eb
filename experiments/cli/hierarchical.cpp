// The hierarchical methods (registered in method_registry.cpp): the method
// options mapped onto hierarchy/'s.
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/hierarchy/hierarchical_dm.h>
#include <hrad/hierarchy/hierarchical_method.h>

namespace hrad::cli {

namespace {

HierarchicalOptions hierarchicalOptions(const MethodOptions& o, const ProgressCallback& progress) {
    HierarchicalOptions h;
    h.oracle = parseOracle(o.oracle);
    h.bounds = parseBoundVariant(o.boundVariant);
    h.fEpsilon = o.fEpsilon;
    h.bfEpsilon = o.bfEpsilon;
    h.boundsEpsilon = o.boundsEpsilon;
    h.oracleUsesUpperBound = o.oracleUpperBound;
    h.linearPush = o.linearPush;
    h.finalGather = o.finalGather;
    h.finalGatherRays = o.finalGatherRays;
    h.maxInitialLinks = o.maxInitialLinks;
    h.clustering = o.clustering;
    h.minAreaRelative = o.minAreaRelative;
    h.shadowRays = o.shadowRays;
    h.shaftCulling = o.shaftCulling;
    h.quadratureDepth = o.quadratureDepth;
    h.quadratureTolerance = o.quadratureTolerance;
    h.maxLinks = o.maxLinks;
    if (o.maxPasses > 0) h.maxPasses = o.maxPasses;
    h.solver = parseHierarchySolver(o.hierarchySolver);
    if (o.tolerance > 0) h.solveTolerance = o.tolerance;
    h.maxIterations = o.maxIterations;
    h.alwaysSolveBounds = o.solveBounds;
    h.threads = o.threads;
    h.seed = o.seed;
    h.progress = progress;
    return h;
}

HierarchicalPassCallback passCallback(const Snapshot& snapshot) {
    if (!snapshot) return {};
    return [&snapshot](const MeshSolution& s, int pass) { snapshot(s, std::uint64_t(pass)); };
}

}  // namespace

MethodResult runHierarchical(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                             const Snapshot& snapshot, const ProgressCallback& progress) {
    HierarchicalResult r = solveHierarchicalWithLinks(scene, vis, hierarchicalOptions(o, progress),
                                                      passCallback(snapshot));
    MethodResult m{std::move(r.solution), std::move(r.links), {}, {}};
    if (r.clusters.cellCount() > 0)
        m.extraFiles.emplace_back("clusters.vtp", std::move(r.clusters));
    return m;
}

MethodResult runHierarchicalDM(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                               const Snapshot& snapshot, const ProgressCallback& progress) {
    if (o.clustering)
        throw Error(
            "--clustering on is not yet available with --method hierarchical-dm; use "
            "--method hierarchical");
    HierarchicalDMOptions d;
    d.hierarchy = hierarchicalOptions(o, progress);
    d.displayMesh.refineSize = o.dmMeshSize;
    d.gatherRays = o.gatherRays;
    d.indirectRays = o.indirectRays;
    d.splitElements = o.dmSplit;
    d.discontinuities.maxEmitters = o.dmMaxEmitters;
    d.discontinuities.minOccluderEdge = o.dmMinOccluderEdge;
    d.discontinuities.maxSegmentsPerPatch = o.dmMaxSegmentsPerPatch;
    HierarchicalDMResult r = solveHierarchicalDM(scene, vis, d, passCallback(snapshot));
    MethodResult m{std::move(r.leaves), std::move(r.links), std::move(r.display), {}};
    m.extraFiles.emplace_back("discontinuities.vtp", std::move(r.discontinuities));
    return m;
}

}  // namespace hrad::cli
