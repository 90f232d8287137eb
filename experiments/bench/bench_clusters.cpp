// Clustering's cost against the scene size (issue 11): the clustered
// hierarchy (BF oracle) on generated rooms of K boxes (room-boxes-K, 10 + 5K
// polygons), one thread. Counters: polygons, links, interactions, clusters,
// cluster links. The log-log slope of links against polygons over the
// sizes is the figure of merit (issue target <= 1.15):
//   hrad_bench --benchmark_filter=ClusteredRoom --benchmark_counters_tabular=true
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <benchmark/benchmark.h>

namespace hrad {
using namespace hrad::hierarchy;

namespace {

/// range(0) boxes, BF epsilon range(1) * 1e-5.
void BM_ClusteredRoom(benchmark::State& state) {
    const Scene scene = roomWithBoxGrid(int(state.range(0)));
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.oracle = Oracle::BF;
    o.bfEpsilon = double(state.range(1)) * 1e-5;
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
BENCHMARK(BM_ClusteredRoom)
    ->ArgsProduct({{200, 500, 1000, 2000}, {10}})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

}  // namespace hrad
