// Throughput of the uniform-mesh baseline's ingredients and of whole solves on
// the Cornell box: Embree occlusion queries, quadrature form factors,
// hemicubes, solveUniform at about 250, 1000 and 4000 elements with one and
// two threads, progressive shooting and adaptive substructuring.
//
//   ninja -C build hrad_bench && build/bin/hrad_bench --benchmark_filter=Cornell
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace {

using namespace hrad;
using namespace hrad::solvers;

const Scene& cornell() {
    static const Scene s = builtinScene("cornell");
    return s;
}

const Visibility& cornellVisibility() {
    static const Visibility v(cornell());
    return v;
}

/// Random segments between area-uniform points on the scene's surfaces.
std::vector<SegmentQuery> randomSegments(const Scene& s, std::size_t count, std::uint64_t seed) {
    std::vector<PolygonSampler> samplers;
    std::vector<double> cdf;
    double total = 0.0;
    for (const Patch& p : s.patches) {
        samplers.emplace_back(p.vertices);
        total += p.area;
        cdf.push_back(total);
    }
    Rng rng(seed);
    auto point = [&](int& patch) {
        const double u = rng.uniform() * total;
        patch = int(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
        patch = std::min(patch, int(s.patches.size()) - 1);
        const double u1 = rng.uniform(), u2 = rng.uniform();
        return samplers[patch].sample(u1, u2);
    };
    std::vector<SegmentQuery> q(count);
    for (SegmentQuery& x : q) {
        x.from = point(x.fromPatch);
        x.to = point(x.toPatch);
    }
    return q;
}

/// A uniform mesh of the Cornell box with about `target` elements (bisection
/// on the relative maximum edge).
UniformMeshOptions meshFor(std::size_t target) {
    double lo = 0.005, hi = 1.0;  // small edge: many elements
    UniformMeshOptions o;
    for (int it = 0; it < 30; ++it) {
        o.maxEdgeRelative = std::sqrt(lo * hi);
        const std::size_t n = buildUniformMesh(cornell(), o).size();
        if (n > target)
            lo = o.maxEdgeRelative;
        else
            hi = o.maxEdgeRelative;
    }
    o.maxEdgeRelative = hi;
    return o;
}

// Raw occlusion throughput, one thread, batches of state.range(0) queries.
void BM_Occlusion(benchmark::State& state) {
    const Visibility& vis = cornellVisibility();
    const std::size_t batch = std::size_t(state.range(0));
    const auto queries = randomSegments(cornell(), batch, 7);
    std::vector<std::uint8_t> blocked(batch);
    std::size_t hits = 0;
    for (auto _ : state) {
        vis.occluded(queries, blocked);
        benchmark::DoNotOptimize(blocked.data());
    }
    for (auto b : blocked) hits += b;
    state.counters["rays/s"] =
        benchmark::Counter(double(state.iterations() * batch), benchmark::Counter::kIsRate);
    state.counters["blocked"] = double(hits) / double(batch);
}
BENCHMARK(BM_Occlusion)->Arg(1)->Arg(16)->Arg(256)->Arg(4096)->UseRealTime();

// Occlusion throughput with state.range(0) threads, batches of 256.
void BM_OcclusionThreads(benchmark::State& state) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                           std::size_t(state.range(0)));
    const Visibility& vis = cornellVisibility();
    constexpr std::size_t kBatch = 256, kBatches = 256;
    const auto queries = randomSegments(cornell(), kBatch * kBatches, 11);
    std::vector<std::uint8_t> blocked(queries.size());
    for (auto _ : state) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kBatches), [&](const auto& r) {
            for (std::size_t b = r.begin(); b != r.end(); ++b)
                vis.occluded(std::span(queries).subspan(b * kBatch, kBatch),
                             std::span(blocked).subspan(b * kBatch, kBatch));
        });
        benchmark::DoNotOptimize(blocked.data());
    }
    state.counters["rays/s"] = benchmark::Counter(double(state.iterations() * queries.size()),
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OcclusionThreads)->Arg(1)->Arg(2)->UseRealTime();

// Unoccluded polygonFormFactor between element pairs of a ~1000-element mesh
// that face each other; args: quadrature order, -log10 of its tolerance.
void BM_PolygonFormFactor(benchmark::State& state) {
    const int order = int(state.range(0));
    const double tol = std::pow(10.0, -double(state.range(1)));
    const UniformMesh mesh = buildUniformMesh(cornell(), meshFor(1000));
    const ElementSet el = elementSet(cornell(), mesh);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    Rng rng(3);
    while (pairs.size() < 20000) {
        const auto i = std::uint32_t(rng.uniform() * double(el.size()));
        const auto j = std::uint32_t(rng.uniform() * double(el.size()));
        if (i != j && mayInteract(el, i, j)) pairs.emplace_back(i, j);
    }
    std::size_t k = 0;
    for (auto _ : state) {
        const auto [i, j] = pairs[k++ % pairs.size()];
        benchmark::DoNotOptimize(
            polygonFormFactor(el.polygon(i), el.normal[i], el.polygon(j), order, tol));
    }
    state.counters["form factors/s"] =
        benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PolygonFormFactor)->Args({3, 3})->Args({3, 6})->Args({2, 3})->Args({4, 3});

// Hemicube rows of the Cornell patches (one element per patch), one thread.
void BM_HemicubeRow(benchmark::State& state) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    const Visibility& vis = cornellVisibility();
    const UniformMesh mesh = patchMesh(cornell());
    FormFactorOptions o;
    o.method = FormFactorMethod::Hemicube;
    o.hemicubeResolution = int(state.range(0));
    std::uint64_t rays = 0;
    for (auto _ : state) rays += assembleFormFactors(cornell(), vis, mesh, o).rays;
    state.counters["hemicubes/s"] =
        benchmark::Counter(double(state.iterations() * mesh.size()), benchmark::Counter::kIsRate);
    state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HemicubeRow)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();

// Whole uniform solves (quadrature, 16 shadow rays per pair, Gauss-Seidel);
// args: target elements, threads.
void BM_UniformCornell(benchmark::State& state) {
    const std::size_t target = std::size_t(state.range(0));
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                           std::size_t(state.range(1)));
    const Visibility& vis = cornellVisibility();
    UniformMethodOptions o;
    o.mesh = meshFor(target);
    MeshSolution sol;
    for (auto _ : state) sol = solveUniform(cornell(), vis, o);
    const nlohmann::json& st = sol.stats;
    state.counters["elements"] = double(sol.size());
    state.counters["pairs"] = double(st["element_pairs"].get<std::uint64_t>());
    state.counters["rays"] = double(st["rays"].get<std::uint64_t>());
    state.counters["form factors"] = double(st["form_factors"].get<std::uint64_t>());
    state.counters["ff seconds"] = st["timings"]["form factors"].get<double>();
    state.counters["solve seconds"] = st["timings"]["solve"].get<double>();
    state.counters["iterations"] = double(st["iterations"].get<int>());
    state.counters["MB"] = double(st["matrix_bytes"].get<std::size_t>()) / 1e6;
}
BENCHMARK(BM_UniformCornell)
    ->ArgsProduct({{250, 1000, 4000}, {1, 2}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// Progressive refinement to 1e-2 unshot power on about 1000 elements, with
// state.range(0) threads.
void BM_ProgressiveCornell(benchmark::State& state) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                           std::size_t(state.range(0)));
    const Visibility& vis = cornellVisibility();
    ProgressiveMethodOptions o;
    o.mesh = meshFor(1000);
    o.shooting.tolerance = 1e-2;
    MeshSolution sol;
    for (auto _ : state) sol = solveProgressive(cornell(), vis, o);
    state.counters["elements"] = double(sol.size());
    state.counters["shots"] = double(sol.stats["iterations"].get<std::uint64_t>());
    state.counters["rays"] = double(sol.stats["rays"].get<std::uint64_t>());
}
BENCHMARK(BM_ProgressiveCornell)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// Adaptive substructuring with the default options, state.range(0) threads.
void BM_AdaptiveCornell(benchmark::State& state) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                           std::size_t(state.range(0)));
    const Visibility& vis = cornellVisibility();
    MeshSolution sol;
    for (auto _ : state) sol = solveAdaptive(cornell(), vis, AdaptiveOptions{});
    state.counters["elements"] = double(sol.size());
    state.counters["passes"] = double(sol.stats["passes"].get<int>());
    state.counters["rays"] = double(sol.stats["rays"].get<std::uint64_t>());
}
BENCHMARK(BM_AdaptiveCornell)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
