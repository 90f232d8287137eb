// Form-factor kernels per call: Lambert's point-to-polygon formula in its
// reference form (pointPolygonFormFactor) and in the SIMD kernel
// (lambertFormFactors), and the link quadrature (elementFormFactor) as the
// hierarchy runs it on every link of a Cornell box solve at the defaults:
// the base rule on both sides, then the adaptive rule on the smaller one.
//
//   ninja -C build hrad_bench && build/bin/hrad_bench --benchmark_filter=Kernel
//
// Counters: ns_per_point or ns_per_link (wall time per item), evaluations
// (Lambert evaluations per link), arch (1 = AVX2 lanes, 0 = SSE2).
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_form_factor.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <benchmark/benchmark.h>

#include <cstring>
#include <vector>

namespace {

using namespace hrad;
using namespace hrad::hierarchy;

/// Points in front of a unit square at distances 0.01 to 10, on receivers
/// parallel to it: the mix of near and far evaluations a link quadrature
/// makes, none of them clipped (tilted receivers that cut the source take
/// the reference form in both).
struct PointSet {
    std::vector<Vec3> square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    std::vector<Vec3> points;
    Vec3 n;
    PointSet() {
        Rng rng(2);
        for (int i = 0; i < 4096; ++i) {
            const double d = std::pow(10.0, -2.0 + 3.0 * rng.uniform());
            points.push_back(Vec3(2 * rng.uniform() - 0.5, 2 * rng.uniform() - 0.5, d));
        }
        n = Vec3(0.0, 0.0, -1.0);
    }
};

const PointSet& pointSet() {
    static const PointSet s;
    return s;
}

void BM_KernelLambertReference(benchmark::State& state) {
    const PointSet& s = pointSet();
    const Vec3 sn(0, 0, 1);
    double acc = 0.0;
    for (auto _ : state) {
        for (const Vec3& p : s.points) acc += pointPolygonFormFactor(p, s.n, s.square, sn, false);
        benchmark::DoNotOptimize(acc);
    }
    state.SetItemsProcessed(state.iterations() * s.points.size());
    state.counters["ns_per_point"] =
        benchmark::Counter(double(state.iterations() * s.points.size()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_KernelLambertReference)->Unit(benchmark::kMicrosecond)->UseRealTime();

/// The SIMD kernel on batches of `arg` points (8: a split of the link
/// quadrature; 1: a single point, as an oracle's extra sample).
void BM_KernelLambertSimd(benchmark::State& state) {
    const PointSet& s = pointSet();
    const LambertSource src(s.square, Vec3(0, 0, 1));
    const std::size_t batch = std::size_t(state.range(0));
    std::vector<double> out(batch);
    double acc = 0.0;
    for (auto _ : state) {
        for (std::size_t i = 0; i + batch <= s.points.size(); i += batch) {
            lambertFormFactors(src, s.points.data() + i, batch, s.n, out.data());
            acc += out[0];
        }
        benchmark::DoNotOptimize(acc);
    }
    state.SetItemsProcessed(state.iterations() * s.points.size());
    state.counters["ns_per_point"] =
        benchmark::Counter(double(state.iterations() * s.points.size()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["arch"] = std::strcmp(lambertKernelArch(), "avx2") == 0 ? 1.0 : 0.0;
}
BENCHMARK(BM_KernelLambertSimd)->Arg(1)->Arg(8)->Unit(benchmark::kMicrosecond)->UseRealTime();

/// Every link of the Cornell box at the hierarchy's defaults, oriented as
/// the hierarchy orients it (receiver, source, their normals).
struct LinkGeometry {
    std::vector<std::vector<Vec3>> R, S;
    std::vector<Vec3> nr, ns;
};

const LinkGeometry& cornellLinks() {
    static const LinkGeometry g = [] {
        const Scene scene = builtinScene("cornell");
        const Visibility vis(scene);
        HierarchicalOptions o;
        HierarchicalSolver solver(scene, vis, o);
        solver.run();
        const ElementTree& t = solver.elements();
        const LinkSet& L = solver.links();
        LinkGeometry out;
        for (std::size_t i = 0; i < L.size(); ++i) {
            const int r = L.receiver[i], s = L.source[i];
            out.R.push_back(t.polygon(r));
            out.S.push_back(t.polygon(s));
            out.nr.push_back(scene.patches[t.patch(r)].frame.n);
            out.ns.push_back(scene.patches[t.patch(s)].frame.n);
        }
        return out;
    }();
    return g;
}

/// The link quadrature on every link: both base rules, then the adaptive
/// rule at the default tolerance and depth over the smaller element,
/// reusing its base samples. Its own function, so that callgrind can count
/// it alone: valgrind --tool=callgrind --toggle-collect='*evaluateLinks*'.
[[gnu::noinline]] double evaluateLinks(const LinkGeometry& g, long& evals) {
    const HierarchicalOptions o;
    double acc = 0.0;
    evals = 0;
    for (std::size_t i = 0; i < g.R.size(); ++i) {
        const ElementFormFactor bp = elementFormFactor(g.R[i], g.nr[i], g.S[i], g.ns[i], 1.0, 0);
        const ElementFormFactor bq = elementFormFactor(g.S[i], g.ns[i], g.R[i], g.nr[i], 1.0, 0);
        const bool small = polygonArea(g.R[i]) <= polygonArea(g.S[i]);
        const ElementFormFactor F =
            small ? elementFormFactor(g.R[i], g.nr[i], g.S[i], g.ns[i], o.quadratureTolerance,
                                      o.quadratureDepth, &bp)
                  : elementFormFactor(g.S[i], g.ns[i], g.R[i], g.nr[i], o.quadratureTolerance,
                                      o.quadratureDepth, &bq);
        acc += F.mean;
        evals += bp.evaluations + bq.evaluations + F.evaluations;
    }
    return acc;
}

void BM_KernelLinkFormFactor(benchmark::State& state) {
    const LinkGeometry& g = cornellLinks();
    long evals = 0;
    for (auto _ : state) benchmark::DoNotOptimize(evaluateLinks(g, evals));
    state.SetItemsProcessed(state.iterations() * g.R.size());
    state.counters["links"] = double(g.R.size());
    state.counters["evaluations"] = double(evals) / double(g.R.size());
    state.counters["ns_per_link"] =
        benchmark::Counter(double(state.iterations() * g.R.size()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_KernelLinkFormFactor)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
