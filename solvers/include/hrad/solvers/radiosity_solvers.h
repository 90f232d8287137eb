// Solvers for the discrete radiosity system over a stored form-factor matrix,
//   B_i = E_i + rho_i sum_j F_ij B_j,    per RGB channel,
// after Cohen and Wallace, Radiosity and Realistic Image Synthesis (1993), ch. 5.
//
// Residual norm: every solver reports the relative residual
//   |r| = sum_i A_i sum_c |E_ic + rho_ic (F B)_ic - B_ic| / sum_i A_i sum_c E_ic,
// the unbalanced power as a fraction of the emitted power, so that scenes in
// mm and in m converge alike. In this norm one Jacobi step contracts the
// residual by at least max rho when F is reciprocal with row sums <= 1.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/option_fields.h>
#include <hrad/core/scene.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/solvers/form_factor_matrix.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace hrad::solvers {

/// Per-element data of the system: area, emitted exitance E, reflectance rho.
struct RadiositySystem {
    std::vector<double> area;
    std::vector<Color> emission;
    std::vector<Color> reflectance;
    std::size_t size() const { return area.size(); }
};

/// The system of a uniform mesh: each element takes its patch's material.
RadiositySystem radiositySystem(const Scene& scene, const UniformMesh& mesh);

enum class SolverKind {
    Direct,       ///< Eigen dense LU per channel (reference; refused above directLimit)
    Jacobi,       ///< simultaneous gathering: B <- E + rho F B
    GaussSeidel,  ///< gathering in place, elements in index order
    Southwell,    ///< relax the element of largest residual power (Cohen and Wallace 5.3.3)
};
std::string_view toString(SolverKind k);
/// "direct", "jacobi", "gauss-seidel" or "southwell"; throws Error otherwise.
SolverKind parseSolverKind(std::string_view name);
/// The parser as option fields read it (core/option_fields.h).
inline void fromString(std::string_view s, SolverKind& k) {
    k = parseSolverKind(s);
}

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

struct SolverOptions {
    SolverKind kind = SolverKind::GaussSeidel;  ///< default Gauss-Seidel
    /// Stop when the relative residual (see above) falls below this. Default 1e-6.
    double tolerance = 1e-6;
    /// Most sweeps (Jacobi, Gauss-Seidel) or sweep-equivalents of n
    /// relaxations (Southwell). Default 1000.
    int maxIterations = 1000;
    /// Largest system the direct solver accepts (a dense n x n matrix).
    /// Default 6000.
    std::size_t directLimit = 6000;

    /// The fields under their option names (its fieldsJson).
    nlohmann::json toJson() const;

    /// The options of the gathering solvers, each declared once
    /// (core/option_fields.h); the shared ones are declared by the caller.
    template <class V>
    void fields(V&& v) {
        const std::string sv = "Solver";
        v(kind, {.name = "solver",
                 .group = sv,
                 .doc = "Solver of the uniform method: direct (dense LU), jacobi, gauss-seidel, "
                        "southwell (Cohen and Wallace 1993, ch. 5)",
                 .choices = {"direct", "jacobi", "gauss-seidel", "southwell"}});
        v(tolerance, {.name = "tolerance", .shared = true});
        v(maxIterations, {.name = "max-iterations", .shared = true});
        v(directLimit, positive({.name = "direct-limit",
                                 .group = sv,
                                 .doc = "Largest element count the direct solver accepts"}));
    }
};

#pragma GCC diagnostic pop

struct SolveResult {
    std::vector<Color> radiosity;
    /// Sweeps done (Jacobi, Gauss-Seidel), sweep-equivalents (Southwell:
    /// relaxations / n, rounded up), 1 for the direct solve.
    int iterations = 0;
    std::uint64_t steps = 0;  ///< relaxations (Southwell); sweeps otherwise
    double residual = 0.0;    ///< relative residual of `radiosity`
    /// history[k]: relative residual after k iterations; history[0] is that of
    /// the initial guess B = E. For convergence plots.
    std::vector<double> history;
    bool converged = false;
    double seconds = 0.0;
};

/// Relative residual of B (see the norm above).
double relativeResidual(const FormFactorMatrix& f, const RadiositySystem& sys,
                        std::span<const Color> b);

/// y = F x.
void multiply(const FormFactorMatrix& f, std::span<const Color> x, std::span<Color> y);

SolveResult solveDirect(const FormFactorMatrix& f, const RadiositySystem& sys,
                        const SolverOptions& opts = {});
SolveResult solveJacobi(const FormFactorMatrix& f, const RadiositySystem& sys,
                        const SolverOptions& opts = {});
/// `initial`, when given, replaces the starting guess B = E (a warm start).
SolveResult solveGaussSeidel(const FormFactorMatrix& f, const RadiositySystem& sys,
                             const SolverOptions& opts = {}, std::span<const Color> initial = {});
/// Southwell needs column access: it builds the transpose (the same storage
/// again as the matrix) unless one is given.
SolveResult solveSouthwell(const FormFactorMatrix& f, const RadiositySystem& sys,
                           const SolverOptions& opts = {},
                           const FormFactorMatrix* transpose = nullptr);
/// Dispatch on opts.kind.
SolveResult solveRadiosity(const FormFactorMatrix& f, const RadiositySystem& sys,
                           const SolverOptions& opts = {});

/// Extra bytes a solver needs beside the matrix (dense matrix, transpose).
std::size_t solverWorkBytes(SolverKind kind, std::size_t n, std::size_t nonzeros);

/// Where the emitted power goes, per channel:
///   emitted  = sum_i A_i E_i
///   absorbed = sum_i A_i (1 - rho_i) H_i, with the irradiance H = F B
///   escaped  = sum_i A_i B_i (1 - sum_j F_ij): power leaving into nothing
///   unshot   = power received but not yet shot (progressive refinement only)
/// For a converged solution with a reciprocal matrix, emitted = absorbed +
/// escaped + unshot; relativeImbalance measures how far that is from true
/// (max over channels of |emitted - absorbed - escaped - unshot| / emitted).
struct EnergyBalance {
    Color emitted{0.0}, absorbed{0.0}, escaped{0.0}, unshot{0.0};
    double relativeImbalance = 0.0;
    void finish();  ///< compute relativeImbalance from the sums
    nlohmann::json toJson() const;
};
EnergyBalance energyBalance(const FormFactorMatrix& f, const RadiositySystem& sys,
                            std::span<const Color> b);

}  // namespace hrad::solvers
