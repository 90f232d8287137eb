// The uniform-mesh methods (registered in registry.cpp): the method options
// mapped onto solvers/'s.
#include "runners.h"

#include <hrad/solvers/uniform_method.h>

#include <limits>

namespace hrad::methods {
using namespace hrad::solvers;

namespace {

UniformMeshOptions meshOptions(const MethodOptions& o, int defaultPerPatch) {
    UniformMeshOptions m;
    m.elementsPerPatch = o.elementsPerPatch > 0 ? o.elementsPerPatch : defaultPerPatch;
    m.maxEdge = o.maxEdge;
    m.maxEdgeRelative = o.maxEdgeRelative;
    return m;
}

std::size_t memoryLimitBytes(const MethodOptions& o) {
    const double b = o.memoryLimitGiB * double(std::size_t(1) << 30);
    return b >= double(std::numeric_limits<std::size_t>::max())
               ? std::numeric_limits<std::size_t>::max()
               : std::size_t(b);
}

/// A uniform-mesh method's result: its solution and no other file.
MethodResult solutionOnly(MeshSolution s) {
    MethodResult r;
    r.solution = std::move(s);
    return r;
}

}  // namespace
MethodResult runUniform(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                        const Snapshot&, const ProgressCallback& progress) {
    UniformMethodOptions u;
    u.mesh = meshOptions(o, 16);
    u.formFactors = o.formFactors;
    u.formFactors.quadratureOrder = o.quadratureOrder;
    u.formFactors.shadowRays = o.shadowRays;
    u.formFactors.memoryLimit = memoryLimitBytes(o);
    u.solver = o.solver;
    if (o.tolerance > 0) u.solver.tolerance = o.tolerance;
    u.solver.maxIterations = o.maxIterations;
    return solutionOnly(solveUniform(scene, vis, u, progress));
}

MethodResult runProgressive(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                            const Snapshot& snapshot, const ProgressCallback& progress) {
    ProgressiveMethodOptions p;
    p.mesh = meshOptions(o, 16);
    p.shooting = o.progressive;
    if (o.tolerance > 0) p.shooting.tolerance = o.tolerance;
    p.shooting.quadratureOrder = o.quadratureOrder;
    p.shooting.shadowRays = o.shadowRays;
    p.shooting.callbackEvery = snapshot ? o.snapshotEvery : 0;
    return solutionOnly(solveProgressive(scene, vis, p, snapshot, progress));
}

MethodResult runAdaptive(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                         const Snapshot& snapshot, const ProgressCallback& progress) {
    AdaptiveOptions a = o.adaptive;
    a.coarse = meshOptions(o, 4);
    if (o.maxPasses > 0) a.maxPasses = o.maxPasses;
    a.quadratureOrder = o.quadratureOrder;
    a.shadowRays = o.shadowRays;
    if (o.tolerance > 0) a.tolerance = o.tolerance;
    a.maxIterations = o.maxIterations;
    a.memoryLimit = memoryLimitBytes(o);
    return solutionOnly(solveAdaptive(scene, vis, a, snapshot, progress));
}

}  // namespace hrad::methods
