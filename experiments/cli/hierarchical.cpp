// Dispatch of the hierarchical methods to hierarchy/, in its own translation
// unit so that the hierarchy's headers stay out of the other commands.
//
// HRAD_CLI_HIERARCHY: 1 once hierarchy/src implements hierarchical_method.h
// (solveHierarchicalWithLinks and the parse functions); 0 refuses the methods.
#define HRAD_CLI_HIERARCHY 1

#include "commands.h"

#include <hrad/core/error.h>
#if HRAD_CLI_HIERARCHY
#include <hrad/hierarchy/hierarchical_dm.h>
#include <hrad/hierarchy/hierarchical_method.h>
#endif

namespace hrad::cli {

MethodResult runHierarchical(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                             const Snapshot& snapshot, const ProgressCallback& progress) {
#if !HRAD_CLI_HIERARCHY
    throw Error(fmt::format("method '{}' is not available in this build yet", o.method));
#else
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
    h.minAreaRelative = o.minAreaRelative;
    h.shadowRays = o.shadowRays;
    h.shaftCulling = !o.noShaftCulling;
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

    HierarchicalPassCallback onPass;
    if (snapshot)
        onPass = [&](const MeshSolution& s, int pass) { snapshot(s, std::uint64_t(pass)); };
    if (o.method == "hierarchical-dm") {
        HierarchicalDMOptions d;
        d.hierarchy = h;
        d.displayMesh.refineSize = o.dmMeshSize;
        d.gatherRays = o.gatherRays;
        d.indirectRays = o.indirectRays;
        d.splitElements = !o.noDmSplit;
        d.discontinuities.maxEmitters = o.dmMaxEmitters;
        d.discontinuities.minOccluderEdge = o.dmMinOccluderEdge;
        d.discontinuities.maxSegmentsPerPatch = o.dmMaxSegmentsPerPatch;
        HierarchicalDMResult r = solveHierarchicalDM(scene, vis, d, onPass);
        MethodResult m{std::move(r.leaves), std::move(r.links), std::move(r.display), {}};
        m.extraFiles.emplace_back("discontinuities.vtp", std::move(r.discontinuities));
        return m;
    }
    HierarchicalResult r = solveHierarchicalWithLinks(scene, vis, h, onPass);
    return {std::move(r.solution), std::move(r.links), {}, {}};
#endif
}

}  // namespace hrad::cli
