#include <hrad/core/error.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include "oracles/oracles.h"

#include <algorithm>
#include <cctype>
#include <string>

namespace hrad::hierarchy {

namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return out;
}

}  // namespace

std::string_view toString(Oracle o) {
    std::string_view name = "?";
    OracleList::with(o, [&](auto oracle) { name = oracle.kName; });
    return name;
}

std::vector<std::string> oracleNames() {
    std::vector<std::string> names;
    OracleList::forEach([&](auto oracle) { names.emplace_back(oracle.kName); });
    return names;
}

std::string_view toString(BoundVariant v) {
    return v == BoundVariant::Estimated ? "estimated" : "conservative";
}

std::string_view toString(ClusterKind k) {
    return k == ClusterKind::Isotropic ? "isotropic" : "oriented";
}

std::string_view toString(HierarchySolver s) {
    return s == HierarchySolver::Jacobi ? "jacobi" : "gauss-seidel";
}

Oracle parseOracle(std::string_view name) {
    const std::string n = lower(name);
    Oracle found{};
    bool known = false;
    std::string choices;
    OracleList::forEach([&](auto oracle) {
        if (n == oracle.kName) {
            found = oracle.kId;
            known = true;
        }
        choices += (choices.empty() ? "" : ", ") + std::string(oracle.kName);
    });
    if (!known) throw Error(fmt::format("unknown oracle '{}' (choose {})", name, choices));
    return found;
}

BoundVariant parseBoundVariant(std::string_view name) {
    const std::string n = lower(name);
    if (n == "estimated") return BoundVariant::Estimated;
    if (n == "conservative") return BoundVariant::Conservative;
    throw Error(fmt::format("unknown bound variant '{}' (choose estimated or conservative)", name));
}

ClusterKind parseClusterKind(std::string_view name) {
    const std::string n = lower(name);
    if (n == "isotropic") return ClusterKind::Isotropic;
    if (n == "oriented") return ClusterKind::Oriented;
    throw Error(fmt::format("unknown cluster kind '{}' (choose isotropic or oriented)", name));
}

HierarchySolver parseHierarchySolver(std::string_view name) {
    const std::string n = lower(name);
    if (n == "jacobi") return HierarchySolver::Jacobi;
    if (n == "gauss-seidel" || n == "gaussseidel" || n == "gs") return HierarchySolver::GaussSeidel;
    throw Error(fmt::format("unknown hierarchy solver '{}' (choose jacobi or gauss-seidel)", name));
}

nlohmann::json HierarchicalOptions::toJson() const {
    return fieldsJson(*this);
}

MeshSolution solveHierarchical(const Scene& scene, const Visibility& vis,
                               const HierarchicalOptions& options,
                               const HierarchicalPassCallback& onPass) {
    HierarchicalSolver solver(scene, vis, options);
    solver.run(onPass);
    return solver.meshSolution();
}

HierarchicalResult solveHierarchicalWithLinks(const Scene& scene, const Visibility& vis,
                                              const HierarchicalOptions& options,
                                              const HierarchicalPassCallback& onPass) {
    HierarchicalSolver solver(scene, vis, options);
    solver.run(onPass);
    return {solver.meshSolution(), solver.linksPolyData(), solver.clustersPolyData(),
            solver.lagrangeMesh(),
            options.coarserCuts ? solver.coarserLagrangeMeshes() : std::vector<LagrangeMesh>{}};
}

}  // namespace hrad::hierarchy
