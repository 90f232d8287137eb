// Form-factor kernels per call: Lambert's point-to-polygon formula in its
// reference form (pointPolygonFormFactor), in the SIMD kernel
// (lambertFormFactors) and in its far-field form (far_field.h), and the
// link quadrature (elementFormFactor) as the
// hierarchy runs it on every link of a Cornell box solve at the defaults:
// the base rule on both sides, then the adaptive rule on the smaller one.
//
//   ninja -C build hrad_bench && build/bin/hrad_bench --benchmark_filter=Kernel
//
// Counters: ns_per_point or ns_per_link (wall time per item), evaluations
// (Lambert evaluations per link), arch (1 = AVX2 lanes, 0 = SSE2).
//
// BM_KernelLinkEvaluation runs the refinement itself, one thread, on the
// Cornell box as `--method hierarchical` (arg 0) and as the default method
// hierarchical-dm (arg 1: the element trees split along the discontinuity
// segments first; no display mesh or final gather) and reports the thread
// time per evaluated link (geometry, quadrature, shaft, shadow rays and
// oracle: all of Evaluator::evaluateNew) and Embree's share of it. For
// instruction counts (the thread time counts waiting on a loaded machine):
//   valgrind --tool=callgrind --toggle-collect='*evaluateNew*'
//     build/bin/hrad_bench --benchmark_filter=KernelLinkEvaluation/1
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/far_field.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/hierarchy/element_form_factor.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <benchmark/benchmark.h>

#include <array>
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

/// Points 10 to 100 radii from a unit square, in front of it, on receivers
/// of random orientation that see all of it: where the far-field form
/// (far_field.h) may stand in for Lambert's formula.
struct FarPointSet {
    std::vector<Vec3> square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    std::vector<Vec3> points;
    Vec3 n;
    FarPointSet() {
        Rng rng(3);
        const Vec3 c(0.5, 0.5, 0.0);
        const double rho = std::sqrt(0.5);
        n = glm::normalize(Vec3(0.3, -0.2, -1.0));
        while (points.size() < 4096) {
            const Vec3 d(2 * rng.uniform() - 1, 2 * rng.uniform() - 1, rng.uniform());
            if (!(glm::dot(d, d) <= 1.0 && d.z > 0.2)) continue;
            const double r = rho * std::pow(10.0, 1.0 + rng.uniform());
            const Vec3 p = c + r * glm::normalize(d);
            if (glm::dot(c - p, n) > 2.0 * rho) points.push_back(p);
        }
    }
};

const FarPointSet& farPointSet() {
    static const FarPointSet s;
    return s;
}

/// Per point on FarPointSet: arg 0 Lambert's SIMD kernel (batches of 64),
/// arg 1 the far-field form alone (farFieldEstimate), arg 2 the far field
/// where its bound is within 1e-3 and Lambert elsewhere, with the test
/// (formFactorsWithFarField, batches of 64; counter far_share).
void BM_KernelFarField(benchmark::State& state) {
    const FarPointSet& s = farPointSet();
    const Vec3 sn(0, 0, 1);
    const LambertSource src(s.square, sn);
    const FarFieldSource far(s.square, sn);
    const int mode = int(state.range(0));
    constexpr std::size_t kBatch = 64;
    std::vector<double> out(kBatch);
    double acc = 0.0;
    std::size_t taken = 0;
    for (auto _ : state) {
        taken = 0;
        for (std::size_t i = 0; i + kBatch <= s.points.size(); i += kBatch) {
            if (mode == 0) {
                lambertFormFactors(src, s.points.data() + i, kBatch, s.n, out.data());
            } else if (mode == 1) {
                for (std::size_t j = 0; j < kBatch; ++j)
                    out[j] = farFieldEstimate(far, s.points[i + j], s.n).value;
            } else {
                taken += formFactorsWithFarField(src, far, 1e-3, s.points.data() + i, kBatch,
                                                 s.n, out.data());
            }
            acc += out[0];
        }
        benchmark::DoNotOptimize(acc);
    }
    state.SetItemsProcessed(state.iterations() * s.points.size());
    state.counters["ns_per_point"] =
        benchmark::Counter(double(state.iterations() * s.points.size()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["far_share"] = mode == 2 ? double(taken) / double(s.points.size()) : 0.0;
}
BENCHMARK(BM_KernelFarField)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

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
/// farTol: the far-field tolerance of the quadrature (0: Lambert's formula
/// at every sample).
[[gnu::noinline]] double evaluateLinks(const LinkGeometry& g, long& evals, double farTol) {
    const HierarchicalOptions o;
    double acc = 0.0;
    evals = 0;
    for (std::size_t i = 0; i < g.R.size(); ++i) {
        const ElementFormFactor bp =
            elementFormFactor(g.R[i], g.nr[i], g.S[i], g.ns[i], 1.0, 0, nullptr, {}, nullptr,
                              farTol);
        const ElementFormFactor bq =
            elementFormFactor(g.S[i], g.ns[i], g.R[i], g.nr[i], 1.0, 0, nullptr, {}, nullptr,
                              farTol);
        const bool small = polygonArea(g.R[i]) <= polygonArea(g.S[i]);
        const ElementFormFactor F =
            small ? elementFormFactor(g.R[i], g.nr[i], g.S[i], g.ns[i], o.quadratureTolerance,
                                      o.quadratureDepth, &bp, {}, nullptr, farTol)
                  : elementFormFactor(g.S[i], g.ns[i], g.R[i], g.nr[i], o.quadratureTolerance,
                                      o.quadratureDepth, &bq, {}, nullptr, farTol);
        acc += F.mean;
        evals += bp.evaluations + bq.evaluations + F.evaluations;
    }
    return acc;
}

/// Arg 0: Lambert's formula at every sample; arg 1: the far-field form
/// where the refinement takes it at the defaults (far_field.h).
void BM_KernelLinkFormFactor(benchmark::State& state) {
    const LinkGeometry& g = cornellLinks();
    const HierarchicalOptions o;
    const double farTol =
        state.range(0) == 1 ? std::min(o.farFieldTolerance, 0.1 * o.quadratureTolerance) : 0.0;
    long evals = 0;
    for (auto _ : state) benchmark::DoNotOptimize(evaluateLinks(g, evals, farTol));
    state.SetItemsProcessed(state.iterations() * g.R.size());
    state.counters["links"] = double(g.R.size());
    state.counters["evaluations"] = double(evals) / double(g.R.size());
    state.counters["ns_per_link"] =
        benchmark::Counter(double(state.iterations() * g.R.size()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_KernelLinkFormFactor)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The refinement of the Cornell box at the defaults, one thread: thread
/// time per evaluated link and Embree's share (see the file comment).
void BM_KernelLinkEvaluation(benchmark::State& state) {
    static const Scene scene = builtinScene("cornell");
    static const Visibility vis(scene);
    const bool dm = state.range(0) == 1;
    static const dm::DiscontinuitySet set = dm::computeDiscontinuities(scene, {});
    HierarchicalOptions o;
    o.threads = 1;
    nlohmann::json st;
    for (auto _ : state) {
        HierarchicalSolver solver(scene, vis, o);
        if (dm) {
            std::vector<std::vector<std::array<Vec2, 2>>> segs(set.perPatch.size());
            for (std::size_t p = 0; p < set.perPatch.size(); ++p)
                for (const auto& s : set.perPatch[p]) segs[p].push_back({s.a, s.b});
            solver.splitAlongSegments(segs);
        }
        solver.run();
        st = solver.stats();
    }
    const double links = st["links"]["evaluated"].get<double>();
    const double seconds = st["time"]["link_evaluation_thread_seconds"].get<double>();
    state.counters["links_evaluated"] = links;
    state.counters["ns_per_link"] = seconds / links * 1e9;
    state.counters["embree_share"] = st["time"]["embree_share_of_evaluation"].get<double>();
    state.counters["bytes_per_link"] = st["memory"]["bytes_per_link"].get<double>();
}
BENCHMARK(BM_KernelLinkEvaluation)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
