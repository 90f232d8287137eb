// Clustering's cost against the scene size (issue 11): the clustered
// hierarchy (BF oracle) on generated rooms of K boxes (room-boxes-K, 10 + 5K
// polygons) and on cluttered offices (office-N), one thread, and the build
// of the cluster hierarchy. Counters: polygons, links, interactions, clusters,
// cluster links. The log-log slope of links against polygons over the
// sizes is the figure of merit (issue target <= 1.15):
//   hrad_bench --benchmark_filter=ClusteredRoom --benchmark_counters_tabular=true
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/cluster_bvh.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <benchmark/benchmark.h>

#include <cmath>

namespace hrad {
using namespace hrad::hierarchy;

namespace {

/// The clustered solve of `scene` at BF epsilon `epsilon`, one thread.
void clusteredSolve(benchmark::State& state, const Scene& scene, double epsilon) {
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.oracle = Oracle::BF;
    o.bfEpsilon = epsilon;
    o.clustering = true;
    o.finalGather = false;
    o.threads = 1;
    nlohmann::json st;
    for (auto _ : state) {
        HierarchicalSolver s(scene, vis, o);
        s.run();
        st = s.stats();
    }
    state.counters["polygons"] = double(scene.patches.size());
    state.counters["links"] = st["links"]["total"].get<double>();
    state.counters["interactions"] = st["links"]["interactions"].get<double>();
    state.counters["evaluated"] = st["links"]["evaluated"].get<double>();
    state.counters["leaves"] = st["elements"]["leaves"].get<double>();
    state.counters["clusters"] = st["clusters"]["count"].get<double>();
    state.counters["cluster_links"] = st["clusters"]["links"].get<double>();
    state.counters["refine_s"] = st["time"]["refine_seconds"].get<double>();
    state.counters["solve_s"] = st["time"]["solve_seconds"].get<double>();
    state.counters["peak_MB"] = st["memory"]["peak_bytes"].get<double>() / (1 << 20);
}
/// range(0) boxes, BF epsilon range(1) * 1e-5.
void BM_ClusteredRoom(benchmark::State& state) {
    clusteredSolve(state, roomWithBoxGrid(int(state.range(0))), double(state.range(1)) * 1e-5);
}
BENCHMARK(BM_ClusteredRoom)
    ->ArgsProduct({{200, 500, 1000, 2000}, {10}})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

/// office-N, N = range(0) polygons, BF epsilon range(1) * 1e-5.
void BM_ClusteredOffice(benchmark::State& state) {
    clusteredSolve(state, officeScene(int(state.range(0))), double(state.range(1)) * 1e-5);
}
BENCHMARK(BM_ClusteredOffice)
    ->ArgsProduct({{1000, 3000, 10000}, {10}})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

/// The cluster hierarchy of office-N, N = range(0) polygons: O(n log n).
/// Counter work_per_nlogn: the patches binned over all inner nodes over
/// n log2 n.
void BM_ClusterBuild(benchmark::State& state) {
    const Scene scene = officeScene(int(state.range(0)));
    std::size_t nodes = 0;
    double work = 0.0;
    for (auto _ : state) {
        const ClusterBvh bvh = buildClusterBvh(scene);
        nodes = bvh.nodes.size();
        work = 0.0;
        for (const ClusterBvh::Node& nd : bvh.nodes)
            if (nd.patch < 0) work += nd.end - nd.begin;
        benchmark::DoNotOptimize(bvh.nodes.data());
    }
    const double n = double(scene.patches.size());
    state.counters["polygons"] = n;
    state.counters["nodes"] = double(nodes);
    state.counters["work_per_nlogn"] = work / (n * std::log2(n));
    state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_ClusterBuild)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oNLogN);

}  // namespace

}  // namespace hrad
