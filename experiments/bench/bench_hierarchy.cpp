// Hierarchical radiosity (hierarchy/) on the Cornell box at the default
// settings, with one and two threads; link memory; scenes of about 100,000
// leaf elements (a room with 64 boxes, and the Cornell box at a tiny
// epsilon); and the share of refinement time spent in Embree, with the
// rays per second it achieved (compare BM_EmbreeOccluded* of bench_uniform).
//
//   ninja -C build hrad_bench && build/bin/hrad_bench --benchmark_filter=Hierarch
//
// Counters: elements (all levels), leaves, links (directed), interactions
// (link pairs), rays, refine_s and solve_s (wall), bytes_per_link (link and
// interaction arrays over directed links), embree_share (thread time inside
// Visibility::occluded over thread time evaluating links), embree_Mrays_s.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <benchmark/benchmark.h>

#include <chrono>

namespace {

using namespace hrad;
using namespace hrad::hierarchy;

const Scene& cornellScene() {
    static const Scene s = builtinScene("cornell");
    return s;
}

const Visibility& cornellVis() {
    static const Visibility v(cornellScene());
    return v;
}

void report(benchmark::State& state, const nlohmann::json& st) {
    state.counters["elements"] = st["elements"]["total"].get<double>();
    state.counters["leaves"] = st["elements"]["leaves"].get<double>();
    state.counters["links"] = st["links"]["total"].get<double>();
    state.counters["interactions"] = st["links"]["interactions"].get<double>();
    state.counters["rays"] = st["rays"].get<double>();
    state.counters["refine_s"] = st["time"]["refine_seconds"].get<double>();
    state.counters["solve_s"] = st["time"]["solve_seconds"].get<double>();
    state.counters["bytes_per_link"] = st["memory"]["bytes_per_link"].get<double>();
    state.counters["embree_share"] = st["time"]["embree_share_of_evaluation"].get<double>();
    const double embree = st["time"]["embree_thread_seconds"].get<double>();
    state.counters["embree_Mrays_s"] = embree > 0 ? st["rays"].get<double>() / embree * 1e-6 : 0.0;
    state.counters["passes"] = st["passes"].get<double>();
    state.counters["peak_MB"] = st["memory"]["peak_bytes"].get<double>() / (1 << 20);
}

/// The refine-solve loop at the defaults (arg: threads; 0 = all).
void BM_HierarchicalCornellDefaults(benchmark::State& state) {
    HierarchicalOptions o;
    o.threads = int(state.range(0));
    nlohmann::json st;
    for (auto _ : state) {
        HierarchicalSolver s(cornellScene(), cornellVis(), o);
        s.run();
        st = s.stats();
        benchmark::DoNotOptimize(s.radiosity().data());
    }
    report(state, st);
}
BENCHMARK(BM_HierarchicalCornellDefaults)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The same through solveHierarchicalWithLinks: the crack-free leaf mesh and
/// links.vtp content included, as the CLI runs it.
void BM_HierarchicalCornellWithOutput(benchmark::State& state) {
    HierarchicalOptions o;
    std::size_t cells = 0;
    for (auto _ : state) {
        HierarchicalResult r = solveHierarchicalWithLinks(cornellScene(), cornellVis(), o);
        cells = r.solution.size() + r.links.cellCount();
        benchmark::DoNotOptimize(r.solution.radiosity.data());
    }
    state.counters["cells"] = double(cells);
}
BENCHMARK(BM_HierarchicalCornellWithOutput)->Unit(benchmark::kMillisecond)->UseRealTime();

/// About 100,000 leaves: the Cornell box at a much smaller epsilon and
/// minimum area (2 threads).
void BM_Hierarchical100kLeaves(benchmark::State& state) {
    HierarchicalOptions o;
    o.boundsEpsilon = 1.2e-7;
    o.minAreaRelative = 1e-7;
    o.threads = 2;
    nlohmann::json st;
    for (auto _ : state) {
        HierarchicalSolver s(cornellScene(), cornellVis(), o);
        s.run();
        st = s.stats();
    }
    report(state, st);
}
BENCHMARK(BM_Hierarchical100kLeaves)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

/// About 100,000 leaves in a larger scene: the room with 64 boxes (330
/// patches) at bounds epsilon range(1) * 1e-7 with range(0) threads; at 7e-7
/// about 93,000 leaves and 6.5 M links.
void BM_HierarchicalRoom(benchmark::State& state) {
    static const Scene scene = roomWithBoxes(64);
    static const Visibility vis(scene);
    HierarchicalOptions o;
    o.threads = int(state.range(0));
    o.boundsEpsilon = double(state.range(1)) * 1e-7;
    nlohmann::json st;
    for (auto _ : state) {
        HierarchicalSolver s(scene, vis, o);
        s.run();
        st = s.stats();
    }
    report(state, st);
}
BENCHMARK(BM_HierarchicalRoom)
    ->Args({2, 7})
    ->Args({1, 7})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

/// The initial refinement pass alone, one thread: where its time goes.
void BM_HierarchicalRefineEmbreeShare(benchmark::State& state) {
    HierarchicalOptions o;
    o.threads = 1;
    nlohmann::json st;
    for (auto _ : state) {
        HierarchicalSolver s(cornellScene(), cornellVis(), o);
        s.refine();
        s.solve();
        s.refine();
        st = s.stats();
    }
    report(state, st);
}
BENCHMARK(BM_HierarchicalRefineEmbreeShare)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
