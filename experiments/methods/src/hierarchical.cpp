// The hierarchical methods (registered in registry.cpp): the method
// options mapped onto hierarchy/'s.
#include "runners.h"

#include <hrad/core/error.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/methods/hierarchical_dm.h>

namespace hrad::methods {
using namespace hrad::hierarchy;

namespace {

HierarchicalOptions hierarchicalOptions(const MethodOptions& o, const ProgressCallback& progress) {
    HierarchicalOptions h = o.hierarchy;
    h.shadowRays = o.shadowRays;
    if (o.maxPasses > 0) h.maxPasses = o.maxPasses;
    if (o.tolerance > 0) h.solveTolerance = o.tolerance;
    h.maxIterations = o.maxIterations;
    h.threads = o.threads;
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
    MethodResult m{std::move(r.solution), std::move(r.links), {}, {}, {}, {}};
    if (r.clusters.cellCount() > 0)
        m.extraFiles.emplace_back("clusters.vtp", std::move(r.clusters));
    if (r.highOrder.cellCount() > 0) m.highOrder = std::move(r.highOrder);
    m.coarserHighOrder = std::move(r.coarserHighOrder);
    return m;
}

MethodResult runHierarchicalDM(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                               const Snapshot& snapshot, const ProgressCallback& progress) {
    HierarchicalDMOptions d = o.dm;
    d.hierarchy = hierarchicalOptions(o, progress);
    HierarchicalDMResult r = solveHierarchicalDM(scene, vis, d, passCallback(snapshot));
    MethodResult m{std::move(r.leaves), std::move(r.links), std::move(r.display), {}, {}, {}};
    m.extraFiles.emplace_back("discontinuities.vtp", std::move(r.discontinuities));
    if (r.highOrder.cellCount() > 0) m.highOrder = std::move(r.highOrder);
    return m;
}

}  // namespace hrad::methods
