// Solving over the hierarchy (Hanrahan et al. 1991, sec. 4): gather over
// links, then push-pull (irradiance pushed down to the leaves, radiosity
// pulled up area-weighted), as Jacobi or Gauss-Seidel sweeps, in the basis
// the options choose (bases/). The bounds
// solve is in bounds_solve.cpp.
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/scene_checks.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include "bases/bases.h"

#include <fmt/format.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <type_traits>
#include <chrono>

namespace hrad::hierarchy {

namespace {

using Clock = std::chrono::steady_clock;

inline double absSum(Color c) {
    return std::abs(c.x) + std::abs(c.y) + std::abs(c.z);
}

/// Sweeps in a row whose change grows before a solve counts as diverging.
/// The change of a convergent sweep is about the light of one more bounce, a
/// factor of at most the largest reflectance times form-factor sum below the
/// previous one; a system with a row where that product reaches 1 gains
/// light every bounce, and its change grows geometrically.
constexpr int kDivergingSweeps = 12;

}  // namespace

void HierarchyState::growElementArrays() {
    const std::size_t old = B.size(), n = std::size_t(tree.size());
    if (old == n) return;
    B.resize(n);
    Blo.resize(n);
    Bhi.resize(n);
    Bmin.resize(n);
    Bmax.resize(n);
    H.resize(n, Color(0.0));
    coefB.resize(n * std::size_t(coefSize), Color(0.0));
    coefH.resize(n * std::size_t(coefSize), Color(0.0));
    local.resize(n);
    for (std::size_t e = old; e < n; ++e) {
        local[e] = frame(int(e)).toLocal(tree.centroid(int(e)));
        const int p = tree.parent(int(e));
        B[e] = B[p];
        Blo[e] = Blo[p];
        Bhi[e] = Bhi[p];
        Bmin[e] = Bmax[e] = B[p];
    }
    if (!hidden.empty()) {
        hidden.resize(n, 0);
        for (std::size_t e = old; e < n; ++e) hidden[e] = hidden[std::size_t(tree.parent(int(e)))];
    }
    if (!exposedArea.empty()) {
        // New elements are children of leaves, wholly hidden or exposed.
        exposedArea.resize(n, 0.0);
        for (std::size_t e = old; e < n; ++e) exposedArea[e] = hidden[e] ? 0.0 : tree.area(int(e));
    }
    initElementBases(old);
}

void HierarchyState::buildPatchElements() {
    const int np = tree.patchCount();
    patchElemOffset.assign(std::size_t(np) + 1, 0);
    // Clusters (patch -1) belong to no patch.
    for (int e = 0; e < tree.size(); ++e)
        if (tree.patch(e) >= 0) ++patchElemOffset[tree.patch(e) + 1];
    for (int p = 0; p < np; ++p) patchElemOffset[p + 1] += patchElemOffset[p];
    patchElems.resize(std::size_t(tree.size()));
    std::vector<std::uint32_t> pos(patchElemOffset.begin(), patchElemOffset.end() - 1);
    patchElems.resize(patchElemOffset[np]);
    for (int e = 0; e < tree.size(); ++e)
        if (tree.patch(e) >= 0) patchElems[pos[tree.patch(e)]++] = std::uint32_t(e);
}

namespace {

/// Jacobi or Gauss-Seidel sweeps in basis `Basis` (bases/basis.h).
template <class Basis>
struct Sweeper {
    explicit Sweeper(HierarchyState& s) : st(s) {}
    HierarchyState& st;
    using Down = typename Basis::Down;

    /// What e gathers; an element holding hidden area hands it to its
    /// exposed part (HierarchyState::exposedArea). A Galerkin basis's
    /// coefficients are left as gathered.
    void gather(int e) {
        Basis::gather(st, e);
        if constexpr (!std::is_same_v<Basis, GalerkinBasis>) st.H[e] *= st.exposedScale(e);
    }
    Down descend(int e, const Down& down, int parent) const {
        return Basis::descend(st, e, down, parent);
    }

    /// Push irradiance down, pull radiosity up; returns the element's new B
    /// and adds sum_leaves A sum_c |dB| to `change`.
    Color pushPull(int e, const Down& downParent, double& change) {
        const ElementTree& t = st.tree;
        const Down down = descend(e, downParent, t.parent(e));
        if (t.isLeaf(e)) {
            // The linear part may extrapolate below zero on a small leaf.
            // A hidden leaf (HierarchyState::hidden) has no links; what an
            // ancestor's links push down to it is absorbed, as by a black
            // surface.
            const Color b = st.isHidden(e)
                                ? st.emission(e)
                                : st.emission(e) + st.reflectance(e) * glm::max(down.h, Color(0.0));
            change += t.area(e) * absSum(b - st.B[e]);
            st.B[e] = st.Bmin[e] = st.Bmax[e] = b;
            Basis::setLeaf(st, e, down);
            return b;
        }
        // The mean over the exposed children when some are hidden
        // (HierarchyState::exposedArea), else over all.
        Color sum(0.0), mn(kInf), mx(-kInf);
        double area = 0.0;
        const bool exposedMean = st.exposedScale(e) != 1.0;
        for (int c = t.firstChild(e); c < t.firstChild(e) + t.childCount(e); ++c) {
            const Color b = pushPull(c, down, change);
            if (exposedMean && !(st.exposedArea[std::size_t(c)] > 0.0)) continue;
            const double a = exposedMean ? st.exposedArea[std::size_t(c)] : t.area(c);
            sum += a * b;
            area += a;
            mn = glm::min(mn, st.Bmin[c]);
            mx = glm::max(mx, st.Bmax[c]);
        }
        st.Bmin[e] = mn;
        st.Bmax[e] = mx;
        st.B[e] = sum / area;
        Basis::pull(st, e);
        return st.B[e];
    }
};

}  // namespace

int HierarchyState::solveRadiosity() {
    int it = 0;
    withBasis(opts, [&](auto basis) { it = solveRadiosity(basis); });
    return it;
}

template <class Basis>
int HierarchyState::solveRadiosity(Basis) {
    const int np = tree.patchCount();
    const int n = tree.size();
    Sweeper<Basis> sw(*this);
    std::vector<double> change(std::size_t(np), 0.0);
    int it = 0;
    lastChange = 0.0;
    std::vector<Color> Hc;  // what the patches receive through clusters
    double minChange = kInf;
    int growing = 0;  // sweeps in a row whose change exceeded the one before
    if (!(emittedSum > 0.0)) {
        std::fill(B.begin(), B.end(), Color(0.0));
        return 0;
    }
    while (it < opts.maxIterations) {
        std::fill(change.begin(), change.end(), 0.0);
        if (opts.solver == HierarchySolver::Jacobi) {
            tbb::parallel_for(tbb::blocked_range<int>(0, n, 256),
                              [&](const tbb::blocked_range<int>& r) {
                                  for (int e = r.begin(); e != r.end(); ++e) sw.gather(e);
                              });
            clusterIrradiance(Hc);
            tbb::parallel_for(0, np, [&](int p) {
                if (!Hc.empty()) H[tree.root(p)] += Hc[p];
                sw.pushPull(tree.root(p), {}, change[p]);
            });
        } else {
            clusterIrradiance(Hc);
            for (int p = 0; p < np; ++p) {
                const std::uint32_t b = patchElemOffset[p], e = patchElemOffset[p + 1];
                if (e - b > 512) {
                    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(b, e, 256),
                                      [&](const tbb::blocked_range<std::uint32_t>& r) {
                                          for (std::uint32_t i = r.begin(); i != r.end(); ++i)
                                              sw.gather(int(patchElems[i]));
                                      });
                } else {
                    for (std::uint32_t i = b; i < e; ++i) sw.gather(int(patchElems[i]));
                }
                if (!Hc.empty()) H[tree.root(p)] += Hc[p];
                sw.pushPull(tree.root(p), {}, change[p]);
            }
        }
        clusterPull();
        ++it;
        double total = 0.0;
        for (double c : change) total += c;
        const double previous = lastChange;
        lastChange = total / emittedSum;
        if (lastChange < opts.solveTolerance) return it;
        minChange = std::min(minChange, lastChange);
        growing = it > 1 && lastChange > previous ? growing + 1 : 0;
        if (growing >= kDivergingSweeps && lastChange > 2.0 * minChange) {
            // Name the patch whose radiosity changed most (the growing mode's
            // largest share of power).
            const int worst =
                int(std::max_element(change.begin(), change.end()) - change.begin());
            const Material& m = scene.material(scene.patches[worst]);
            throw Error(fmt::format(
                "hierarchical solve diverges: the change per sweep grew in each of the last {} "
                "sweeps, to {:.3g} of the emitted power at sweep {} ({:.3g}x its smallest), so "
                "some element reflects more light than it receives (reflectance times its "
                "form-factor sum at least 1); it changes most at {} (material '{}', reflectance "
                "{:.3g}); look there for coincident or interpenetrating surfaces{}",
                growing, lastChange, it, lastChange / minChange, patchSource(scene, worst),
                m.name, std::max({m.reflectance.x, m.reflectance.y, m.reflectance.z}),
                largestGainNote()));
        }
    }
    log().warn(
        "hierarchical solve: not converged after {} sweeps (--max-iterations): the change per "
        "sweep is {:.3g} of the emitted power, above the tolerance {:.3g}; the solution is "
        "that of the last sweep",
        it, lastChange, opts.solveTolerance);
    return it;
}

void HierarchyState::diagnose() {
    withBasis(opts, [&](auto basis) { diagnose(basis); });
}

template <class Basis>
void HierarchyState::diagnose(Basis) {
    const int np = tree.patchCount();
    const int n = tree.size();
    Sweeper<Basis> sw(*this);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
        for (int e = r.begin(); e != r.end(); ++e) sw.gather(e);
    });
    std::vector<Color> Hc;
    clusterIrradiance(Hc);
    if (!Hc.empty())
        for (int p = 0; p < np; ++p) H[tree.root(p)] += Hc[p];
    struct PatchSums {
        double residual = 0.0;
        Color absorbed{0.0}, escaped{0.0};
    };
    std::vector<PatchSums> sums(static_cast<std::size_t>(np));
    tbb::parallel_for(0, np, [&](int p) {
        PatchSums& ps = sums[p];
        // Depth-first with the irradiance pushed down.
        struct Item {
            int e;
            typename Basis::Down d;
        };
        std::vector<Item> stack{{tree.root(p), {}}};
        while (!stack.empty()) {
            const Item it = stack.back();
            stack.pop_back();
            const int par = tree.parent(it.e);
            const typename Basis::Down d = sw.descend(it.e, it.d, par);
            // A hidden leaf receives nothing: its ancestors' irradiance went
            // to their exposed part (HierarchyState::exposedArea).
            const Color h = exposedArea.empty() || !isHidden(it.e) ? glm::max(d.h, Color(0.0))
                                                                   : Color(0.0);
            if (tree.isLeaf(it.e)) {
                const double a = tree.area(it.e);
                const Color rh = isHidden(it.e) ? Color(0.0) : reflectance(it.e);
                ps.residual += a * absSum(emission(it.e) + rh * h - B[it.e]);
                ps.absorbed += a * (Color(1.0) - rh) * h;
                // Power that leaves the surfaces but arrives nowhere: what the
                // leaves send minus what they receive (for a uniform mesh
                // this is sum_i A_i B_i (1 - sum_j F_ij), by reciprocity).
                ps.escaped += a * (B[it.e] - h);
                continue;
            }
            for (int c = tree.firstChild(it.e) + tree.childCount(it.e) - 1;
                 c >= tree.firstChild(it.e); --c)
                stack.push_back({c, d});
        }
    });
    double res = 0.0;
    EnergyReport er;
    for (int p = 0; p < np; ++p) {
        res += sums[p].residual;
        er.absorbed += sums[p].absorbed;
        er.escaped += sums[p].escaped;
        er.emitted += emission(tree.root(p)) * tree.area(tree.root(p));
    }
    residualValue = emittedSum > 0.0 ? res / emittedSum : 0.0;
    er.relativeImbalance = 0.0;
    for (int c = 0; c < 3; ++c)
        if (er.emitted[c] > 0.0)
            er.relativeImbalance =
                std::max(er.relativeImbalance,
                         std::abs(er.emitted[c] - er.absorbed[c] - er.escaped[c]) / er.emitted[c]);
    energyValue = er;
}

}  // namespace hrad::hierarchy
