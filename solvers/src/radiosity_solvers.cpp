// Direct, Jacobi, Gauss-Seidel and Southwell solvers for B = E + diag(rho) F B
// (Cohen and Wallace 1993, ch. 5).
#include <hrad/core/error.h>
#include <hrad/solvers/radiosity_solvers.h>

#include "divergence.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Dense>

#include <chrono>
#include <cmath>

namespace hrad::solvers {

namespace {

using Clock = std::chrono::steady_clock;

double sum3(Color c) {
    return c.x + c.y + c.z;
}
Color abs3(Color c) {
    return glm::abs(c);
}

// Denominator of the relative residual: the emitted power, summed over channels.
double emittedPowerSum(const RadiositySystem& sys) {
    double s = 0.0;
    for (std::size_t i = 0; i < sys.size(); ++i) s += sys.area[i] * sum3(sys.emission[i]);
    return s;
}

double relativeTo(double absolute, double denom) {
    return denom > 0.0 ? absolute / denom : absolute;
}

void checkSizes(const FormFactorMatrix& f, const RadiositySystem& sys) {
    HRAD_ASSERT(f.n == sys.size() && sys.emission.size() == f.n && sys.reflectance.size() == f.n,
                "matrix of {} rows for a system of {} elements", f.n, sys.size());
}

double seconds(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

RadiositySystem radiositySystem(const Scene& scene, const UniformMesh& mesh) {
    RadiositySystem sys;
    const std::size_t n = mesh.size();
    sys.area = mesh.area;
    sys.emission.resize(n);
    sys.reflectance.resize(n);
    for (std::size_t e = 0; e < n; ++e) {
        sys.emission[e] = scene.exitance(mesh.patch[e]);
        sys.reflectance[e] = scene.reflectance(mesh.patch[e]);
    }
    return sys;
}

std::string_view toString(SolverKind k) {
    switch (k) {
        case SolverKind::Direct:
            return "direct";
        case SolverKind::Jacobi:
            return "jacobi";
        case SolverKind::GaussSeidel:
            return "gauss-seidel";
        case SolverKind::Southwell:
            return "southwell";
    }
    return "?";
}

SolverKind parseSolverKind(std::string_view name) {
    for (SolverKind k :
         {SolverKind::Direct, SolverKind::Jacobi, SolverKind::GaussSeidel, SolverKind::Southwell})
        if (name == toString(k)) return k;
    throw Error(
        fmt::format("unknown solver '{}' (use direct, jacobi, gauss-seidel or southwell)", name));
}

nlohmann::json SolverOptions::toJson() const {
    return fieldsJson(*this);
}

void multiply(const FormFactorMatrix& f, std::span<const Color> x, std::span<Color> y) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, f.n, 256), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            Color s(0.0);
            for (std::uint64_t k = f.rowOffset[i]; k < f.rowOffset[i + 1]; ++k)
                s += f.value[k] * x[f.column[k]];
            y[i] = s;
        }
    });
}

double relativeResidual(const FormFactorMatrix& f, const RadiositySystem& sys,
                        std::span<const Color> b) {
    checkSizes(f, sys);
    std::vector<Color> h(f.n);
    multiply(f, b, h);
    double s = 0.0;  // serial: the same sum for any thread count
    for (std::size_t i = 0; i < f.n; ++i)
        s += sys.area[i] * sum3(abs3(sys.emission[i] + sys.reflectance[i] * h[i] - b[i]));
    return relativeTo(s, emittedPowerSum(sys));
}

SolveResult solveDirect(const FormFactorMatrix& f, const RadiositySystem& sys,
                        const SolverOptions& opts) {
    checkSizes(f, sys);
    const std::size_t n = f.n;
    if (n > opts.directLimit)
        throw Error(fmt::format(
            "the direct solver is limited to {} elements (a dense {} x {} matrix would be needed): "
            "use an iterative solver (gauss-seidel, jacobi, southwell) or fewer elements",
            opts.directLimit, n, n));
    const auto t0 = Clock::now();
    SolveResult res;
    res.radiosity.assign(n, Color(0.0));
    res.history.push_back(relativeResidual(f, sys, sys.emission));

    // (I - diag(rho_c) F) B_c = E_c for each channel c; channels with the same
    // reflectance everywhere share one factorisation.
    Eigen::MatrixXd a(n, n);
    bool done[3] = {false, false, false};
    for (int c = 0; c < 3; ++c) {
        if (done[c]) continue;
        std::vector<int> group{c};
        for (int d = c + 1; d < 3; ++d) {
            bool same = !done[d];
            for (std::size_t i = 0; i < n && same; ++i)
                same = sys.reflectance[i][d] == sys.reflectance[i][c];
            if (same) group.push_back(d);
        }
        a.setIdentity();
        for (std::size_t i = 0; i < n; ++i)
            for (std::uint64_t k = f.rowOffset[i]; k < f.rowOffset[i + 1]; ++k)
                a(Eigen::Index(i), Eigen::Index(f.column[k])) -= sys.reflectance[i][c] * f.value[k];
        Eigen::MatrixXd rhs(n, group.size());
        for (std::size_t g = 0; g < group.size(); ++g)
            for (std::size_t i = 0; i < n; ++i)
                rhs(Eigen::Index(i), Eigen::Index(g)) = sys.emission[i][group[g]];
        Eigen::PartialPivLU<Eigen::Ref<Eigen::MatrixXd>> lu(a);
        const Eigen::MatrixXd x = lu.solve(rhs);
        for (std::size_t g = 0; g < group.size(); ++g) {
            for (std::size_t i = 0; i < n; ++i)
                res.radiosity[i][group[g]] = x(Eigen::Index(i), Eigen::Index(g));
            done[group[g]] = true;
        }
    }
    res.iterations = 1;
    res.steps = 1;
    res.residual = relativeResidual(f, sys, res.radiosity);
    res.history.push_back(res.residual);
    res.converged = true;
    res.seconds = seconds(t0);
    return res;
}

SolveResult solveJacobi(const FormFactorMatrix& f, const RadiositySystem& sys,
                        const SolverOptions& opts) {
    checkSizes(f, sys);
    const auto t0 = Clock::now();
    const std::size_t n = f.n;
    const double denom = emittedPowerSum(sys);
    SolveResult res;
    std::vector<Color> b = sys.emission, h(n), next(n);
    DivergenceWatch watch;
    for (int it = 0;; ++it) {
        // One product gives both the next iterate and the exact residual of
        // the current one: r(B) = E + rho F B - B = next - B.
        multiply(f, b, h);
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            next[i] = sys.emission[i] + sys.reflectance[i] * h[i];
            s += sys.area[i] * sum3(abs3(next[i] - b[i]));
        }
        const double r = relativeTo(s, denom);
        res.history.push_back(r);
        if (watch.diverges(r))
            throw divergenceError("Jacobi solve", f, sys, r, it, r / watch.smallest());
        if (r < opts.tolerance || it >= opts.maxIterations) {
            res.iterations = it;
            res.residual = r;
            res.converged = r < opts.tolerance;
            break;
        }
        b.swap(next);
    }
    res.steps = std::uint64_t(res.iterations);
    res.radiosity = std::move(b);
    res.seconds = seconds(t0);
    return res;
}

SolveResult solveGaussSeidel(const FormFactorMatrix& f, const RadiositySystem& sys,
                             const SolverOptions& opts, std::span<const Color> initial) {
    checkSizes(f, sys);
    HRAD_ASSERT(initial.empty() || initial.size() == f.n, "initial guess of {} values for {} rows",
                initial.size(), f.n);
    const auto t0 = Clock::now();
    const std::size_t n = f.n;
    SolveResult res;
    std::vector<Color> b =
        initial.empty() ? sys.emission : std::vector<Color>(initial.begin(), initial.end());
    double r = relativeResidual(f, sys, b);
    res.history.push_back(r);
    DivergenceWatch watch;
    watch.diverges(r);
    int it = 0;
    while (r >= opts.tolerance && it < opts.maxIterations) {
        // Gathering in place: later rows see this sweep's new values.
        for (std::size_t i = 0; i < n; ++i) {
            Color s(0.0);
            for (std::uint64_t k = f.rowOffset[i]; k < f.rowOffset[i + 1]; ++k)
                s += f.value[k] * b[f.column[k]];
            b[i] = sys.emission[i] + sys.reflectance[i] * s;
        }
        ++it;
        r = relativeResidual(f, sys, b);
        res.history.push_back(r);
        if (watch.diverges(r))
            throw divergenceError("Gauss-Seidel solve", f, sys, r, it, r / watch.smallest());
    }
    res.iterations = it;
    res.steps = std::uint64_t(it);
    res.residual = r;
    res.converged = r < opts.tolerance;
    res.radiosity = std::move(b);
    res.seconds = seconds(t0);
    return res;
}

SolveResult solveSouthwell(const FormFactorMatrix& f, const RadiositySystem& sys,
                           const SolverOptions& opts, const FormFactorMatrix* transpose) {
    checkSizes(f, sys);
    const auto t0 = Clock::now();
    FormFactorMatrix own;
    if (!transpose) {
        own = transposed(f);
        transpose = &own;
    }
    const FormFactorMatrix& t = *transpose;
    const std::size_t n = f.n;
    const double denom = emittedPowerSum(sys);

    SolveResult res;
    std::vector<Color> b = sys.emission, r(n);
    multiply(f, b, r);
    std::vector<double> power(n);  // residual power A_i sum_c |r_ic|
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        r[i] = sys.reflectance[i] * r[i];  // E + rho F E - E
        power[i] = sys.area[i] * sum3(abs3(r[i]));
        total += power[i];
    }
    res.history.push_back(relativeTo(total, denom));
    DivergenceWatch watch;
    watch.diverges(res.history.back());
    const std::uint64_t maxSteps = std::uint64_t(std::max(opts.maxIterations, 0)) * n;
    std::uint64_t steps = 0;
    while (relativeTo(total, denom) >= opts.tolerance && steps < maxSteps) {
        std::size_t i = 0;
        for (std::size_t k = 1; k < n; ++k)
            if (power[k] > power[i]) i = k;
        if (power[i] <= 0.0) break;
        // Relaxing element i zeroes its residual and passes rho_j F_ji of the
        // change on to every element j that sees i.
        const Color delta = r[i];
        b[i] += delta;
        r[i] = Color(0.0);
        total -= power[i];
        power[i] = 0.0;
        for (std::uint64_t k = t.rowOffset[i]; k < t.rowOffset[i + 1]; ++k) {
            const std::size_t j = t.column[k];
            r[j] += sys.reflectance[j] * (t.value[k] * delta);
            const double pj = sys.area[j] * sum3(abs3(r[j]));
            total += pj - power[j];
            power[j] = pj;
        }
        ++steps;
        if (steps % n == 0) {
            total = 0.0;  // drop the drift of the running sum once per sweep
            for (double p : power) total += p;
            res.history.push_back(relativeTo(total, denom));
            if (watch.diverges(res.history.back()))
                throw divergenceError("Southwell solve", f, sys, res.history.back(),
                                      int(steps / n), res.history.back() / watch.smallest());
        }
    }
    res.steps = steps;
    res.iterations = int((steps + n - 1) / std::max<std::size_t>(n, 1));
    res.residual = relativeResidual(f, sys, b);
    if (steps % std::max<std::size_t>(n, 1) != 0 || steps == 0) res.history.push_back(res.residual);
    res.converged = res.residual < opts.tolerance;
    res.radiosity = std::move(b);
    res.seconds = seconds(t0);
    return res;
}

SolveResult solveRadiosity(const FormFactorMatrix& f, const RadiositySystem& sys,
                           const SolverOptions& opts) {
    switch (opts.kind) {
        case SolverKind::Direct:
            return solveDirect(f, sys, opts);
        case SolverKind::Jacobi:
            return solveJacobi(f, sys, opts);
        case SolverKind::GaussSeidel:
            return solveGaussSeidel(f, sys, opts);
        case SolverKind::Southwell:
            return solveSouthwell(f, sys, opts);
    }
    throw Error("unknown solver kind");
}

std::size_t solverWorkBytes(SolverKind kind, std::size_t n, std::size_t nonzeros) {
    const std::size_t vectors = 4 * n * sizeof(Color);
    switch (kind) {
        case SolverKind::Direct:
            return n * n * sizeof(double) + 3 * n * sizeof(double) + vectors;
        case SolverKind::Southwell:
            return csrBytes(n, nonzeros) + vectors + n * sizeof(double);
        default:
            return vectors;
    }
}

void EnergyBalance::finish() {
    relativeImbalance = 0.0;
    for (int c = 0; c < 3; ++c)
        if (emitted[c] > 0.0)
            relativeImbalance =
                std::max(relativeImbalance,
                         std::abs(emitted[c] - absorbed[c] - escaped[c] - unshot[c]) / emitted[c]);
}

nlohmann::json EnergyBalance::toJson() const {
    auto arr = [](Color c) { return nlohmann::json::array({c.x, c.y, c.z}); };
    return {{"emitted", arr(emitted)},
            {"absorbed", arr(absorbed)},
            {"escaped", arr(escaped)},
            {"unshot", arr(unshot)},
            {"relative_imbalance", relativeImbalance}};
}

EnergyBalance energyBalance(const FormFactorMatrix& f, const RadiositySystem& sys,
                            std::span<const Color> b) {
    checkSizes(f, sys);
    std::vector<Color> h(f.n);
    multiply(f, b, h);
    EnergyBalance eb;
    for (std::size_t i = 0; i < f.n; ++i) {
        const double a = sys.area[i];
        eb.emitted += a * sys.emission[i];
        eb.absorbed += a * (Color(1.0) - sys.reflectance[i]) * h[i];
        eb.escaped += a * (1.0 - f.rowSum(i)) * b[i];
    }
    eb.finish();
    return eb;
}

}  // namespace hrad::solvers
