// The options of the methods of method.h and of every command that runs one,
// each declared once with its long name, default, unit, range and meaning
// (hrad/core/option_fields.h).
#pragma once

#include <hrad/core/option_fields.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/methods/hierarchical_dm.h>
#include <hrad/solvers/adaptive.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/progressive.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hrad::methods {

/// The hierarchical method's defaults (for the shared options' help text).
inline const hierarchy::HierarchicalOptions kHierarchicalDefaults{};

/// Names accepted by --method, in the order shown by --help.
const std::vector<std::string>& methodNames();

/// Every option that selects or tunes a method, each declared once in
/// fields() with its long name, default, unit, range and meaning; --help,
/// scene files, stats.json, the reference-cache key and the README's table
/// derive from that list (option_fields.h).
struct MethodOptions {
    std::string method = "hierarchical-dm";

    int elementsPerPatch = 0;  ///< 0: the method's default (16; adaptive coarse mesh 4)
    double maxEdge = 0.0;
    double maxEdgeRelative = 0.0;

    int quadratureOrder = 3;
    int shadowRays = 16;
    double memoryLimitGiB = 8.0;
    double tolerance = 0.0;  ///< 0: the method's default
    int maxIterations = 1000;
    int maxPasses = 0;  ///< 0: the method's default (adaptive 8, hierarchical: HierarchicalOptions)

    /// The libraries' own options, declared by their fields(); their shared
    /// ones (FieldSpec::shared: mesh, quadrature order, shadow rays, memory,
    /// tolerance, iterations, passes, threads) come from the fields above.
    solvers::FormFactorOptions formFactors;  ///< uniform
    solvers::SolverOptions solver;           ///< uniform
    solvers::ProgressiveOptions progressive;
    solvers::AdaptiveOptions adaptive;
    hierarchy::HierarchicalOptions hierarchy;
    /// The discontinuity meshing and final gather of hierarchical-dm,
    /// declared by HierarchicalDMOptions::fields() (its `hierarchy` is the
    /// member above).
    HierarchicalDMOptions dm;

    int threads = 0;                  ///< copied from --threads
    std::uint64_t snapshotEvery = 0;  ///< copied from --pvd-every

    /// The option list: v(member, FieldSpec) for every field above but the
    /// two copied from the run options, the library structs' own fields
    /// included.
    template <class V>
    void fields(V&& v);
};

/// Options shared by every subcommand that runs a method.
struct RunOptions {
    int threads = 0;     ///< 0: all cores
    bool quiet = false;  ///< -q,--quiet (a short name: declared by the CLI's addRunOptions)

    template <class V>
    void fields(V&& v);
};

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

template <class V>
void MethodOptions::fields(V&& v) {
    v(method, {.name = "method",
               .group = "Method",
               .doc = "Radiosity method: uniform (stored form-factor matrix and a gathering "
                      "solver), progressive (shooting, Cohen et al. 1988), adaptive "
                      "(substructuring, Cohen et al. 1986), hierarchical (Hanrahan et al. 1991 "
                      "with the error bounds of Lischinski et al. 1994), hierarchical-dm (the "
                      "hierarchy on a discontinuity mesh with a final gather, Lischinski et al. "
                      "1993)",
               .choices = methodNames()});

    const std::string mesh = "Mesh (uniform, progressive; the coarse mesh of adaptive)";
    v(elementsPerPatch,
      nonNegative({.name = "elements-per-patch",
                   .group = mesh,
                   .doc = "Target elements per patch when no edge length is given; 0 = the "
                          "method's default (16; 4 for the adaptive coarse mesh)"}));
    v(maxEdge, nonNegative({.name = "max-edge",
                            .group = mesh,
                            .doc = "Largest element edge; overrides --max-edge-relative; "
                                   "0 = unset",
                            .unit = "scene units"}));
    v(maxEdgeRelative,
      nonNegative({.name = "max-edge-relative",
                   .group = mesh,
                   .doc = "Largest element edge as a fraction of the scene diameter; 0 = unset",
                   .unit = "scene diameter"}));

    const std::string ff = "Form factors";
    formFactors.fields(ownFields(v));
    v(quadratureOrder,
      within({.name = "quadrature-order",
              .group = ff,
              .doc = "Gauss points per axis on the receiver (uniform, progressive, adaptive)"},
             1, 16));
    v(shadowRays, within({.name = "shadow-rays",
                          .group = ff,
                          .doc = "Stratified shadow rays per element pair; 0 ignores occlusion"},
                         0, 1 << 20));
    v(memoryLimitGiB,
      positive({.name = "max-memory",
                .group = ff,
                .doc = "Refuse, before computing, form-factor storage above this size",
                .unit = "GiB"}));

    const std::string sv = "Solver";
    solver.fields(ownFields(v));
    v(tolerance,
      nonNegative({.name = "tolerance",
                   .group = sv,
                   .doc = "Convergence tolerance; 0 = the method's default: relative residual "
                          "1e-6 (uniform, adaptive), unshot power fraction 1e-3 (progressive)"}));
    v(maxIterations, positive({.name = "max-iterations",
                               .group = sv,
                               .doc = "Most solver sweeps (uniform; adaptive: per pass)"}));

    progressive.fields(ownFields(v));

    adaptive.fields(ownFields(v));
    v(maxPasses, nonNegative({.name = "max-passes",
                              .group = "Adaptive",
                              .doc = fmt::format("Most solve-subdivide (adaptive) or refine-solve "
                                                 "(hierarchical) passes; 0 = the method's default "
                                                 "(adaptive 8, hierarchical {})",
                                                 kHierarchicalDefaults.maxPasses)}));

    hierarchy.fields(ownFields(v));
    dm.fields(v);
}

template <class V>
void RunOptions::fields(V&& v) {
    v(threads, nonNegative({.name = "threads",
                            .group = "Run",
                            .doc = "Worker threads; 0 = all cores (at most 4x the cores)"}));
}

#pragma GCC diagnostic pop

}  // namespace hrad::methods
