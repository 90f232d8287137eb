// Discontinuity meshing (discontinuity/) and hierarchical radiosity on the
// discontinuity mesh (methods/hierarchical_dm.h):
//   - segments and the CGAL display mesh of the Cornell box;
//   - the same for a room of about 10,000 polygons (boxes on a floor under
//     one area light);
//   - the segments alone of room-boxes-K, with and without the wedge
//     culling (exhaustive trace), for the growth of the cost per wedge;
//   - `--method hierarchical-dm` end to end on the Cornell box.
//
//   ninja -C build hrad_bench && build/bin/hrad_bench --benchmark_filter=DM
//
// Counters: wedges (traced), culled (feature pairs rejected), segments (and
// by order), skipped, triangles of the display mesh, seg_s and mesh_s (wall).
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>
#include <hrad/methods/hierarchical_dm.h>

#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

namespace {

using namespace hrad;
using namespace hrad::dm;
using namespace hrad::methods;

void addQuad(Scene& s, Vec3 o, Vec3 u, Vec3 v, int material) {
    s.addPatch({o, o + u, o + u + v, o + v}, material);
}

/// A floor of side `side` under a square light, with k x k boxes (five faces
/// each) standing on it in a jittered grid: 5 k^2 + 2 polygons.
Scene boxRoom(int k) {
    Scene s;
    s.materials.push_back(Material{"floor", Color(0.6), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(10.0)});
    s.materials.push_back(Material{"box", Color(0.5, 0.4, 0.3), Color(0.0)});
    const double side = 10.0, h = 4.0;
    addQuad(s, {0, 0, 0}, {0, 0, side}, {side, 0, 0}, 0);
    addQuad(s, {4, h, 4}, {2, 0, 0}, {0, 0, 2}, 1);
    const double cell = side / k;
    std::uint64_t state = 12345;
    auto next = [&] {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return double(state >> 11) * 0x1.0p-53;
    };
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
            const double w = cell * (0.3 + 0.3 * next()), d = cell * (0.3 + 0.3 * next());
            const double bh = cell * (0.3 + 1.2 * next());
            const double x0 = i * cell + (cell - w) * next(), z0 = j * cell + (cell - d) * next();
            const double x1 = x0 + w, z1 = z0 + d;
            addQuad(s, {x0, bh, z0}, {0, 0, d}, {w, 0, 0}, 2);  // top, +y
            addQuad(s, {x0, 0, z0}, {0, bh, 0}, {w, 0, 0}, 2);  // -z
            addQuad(s, {x0, 0, z1}, {w, 0, 0}, {0, bh, 0}, 2);  // +z
            addQuad(s, {x0, 0, z0}, {0, 0, d}, {0, bh, 0}, 2);  // -x
            addQuad(s, {x1, 0, z0}, {0, bh, 0}, {0, 0, d}, 2);  // +x
        }
    return s;
}

void report(benchmark::State& state, const DiscontinuitySet& set, const DisplayMesh& m) {
    const auto& st = set.stats;
    state.counters["polygons"] = double(set.perPatch.size());
    state.counters["wedges"] = double(st.wedgesBuilt);
    state.counters["culled"] = double(st.wedgesCulled);
    state.counters["segments"] = double(set.segmentCount());
    state.counters["d0"] = double(st.segmentsByOrder[0]);
    state.counters["d1"] = double(st.segmentsByOrder[1]);
    state.counters["d2"] = double(st.segmentsByOrder[2]);
    state.counters["skipped"] = double(st.segmentsSkipped + m.stats.segmentsSkipped);
    state.counters["triangles"] = double(m.stats.triangles);
    state.counters["seg_s"] = st.seconds;
    state.counters["mesh_s"] = m.stats.seconds;
}

void runDM(benchmark::State& state, const Scene& scene) {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                std::size_t(std::max<std::int64_t>(state.range(0), 1)));
    DiscontinuitySet set;
    DisplayMesh mesh;
    for (auto _ : state) {
        set = computeDiscontinuities(scene);
        mesh = buildDisplayMesh(scene, set);
        benchmark::DoNotOptimize(mesh.triangles.data());
    }
    report(state, set, mesh);
}

void BM_DMCornell(benchmark::State& state) {
    static const Scene s = builtinScene("cornell");
    runDM(state, s);
}
BENCHMARK(BM_DMCornell)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_DMRoom10k(benchmark::State& state) {
    static const Scene s = boxRoom(45);  // 10,127 polygons
    runDM(state, s);
}
BENCHMARK(BM_DMRoom10k)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);

/// The segments alone (contacts and wedges, no display mesh) of the built-in
/// room-boxes-K (args: K, 5 K + 10 polygons; 1 for the exhaustive trace, the
/// brute-force reference without cone test and hidden-trace removal), on two
/// threads: the cost per wedge should not grow with the polygon count.
void BM_DMSegmentsRoomBoxes(benchmark::State& state) {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    const Scene s = builtinScene("room-boxes-" + std::to_string(state.range(0)));
    DiscontinuityOptions o;
    o.exhaustiveTrace = state.range(1) != 0;
    DiscontinuitySet set;
    for (auto _ : state) {
        set = computeDiscontinuities(s, o);
        benchmark::DoNotOptimize(set.perPatch.data());
    }
    const auto& st = set.stats;
    state.counters["polygons"] = double(s.patches.size());
    state.counters["wedges"] = double(st.wedgesBuilt);
    state.counters["segments"] = double(set.segmentCount());
    state.counters["tested_per_wedge"] = double(st.candidatesTested) / double(st.wedgesBuilt);
    state.counters["swept_per_wedge"] = double(st.tracesSwept) / double(st.wedgesBuilt);
    state.counters["us_per_wedge"] = 1e6 * st.seconds / double(st.wedgesBuilt);
    state.counters["seg_s"] = st.seconds;
}
BENCHMARK(BM_DMSegmentsRoomBoxes)
    ->ArgsProduct({{500, 2000, 5000}, {0, 1}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

/// `hrad solve cornell --method hierarchical-dm` at its defaults, without
/// output (arg: threads).
void BM_HierarchicalDMCornell(benchmark::State& state) {
    static const Scene s = builtinScene("cornell");
    static const Visibility vis(s);
    HierarchicalDMOptions o;
    o.hierarchy.threads = int(state.range(0));
    nlohmann::json st;
    for (auto _ : state) {
        HierarchicalDMResult r = solveHierarchicalDM(s, vis, o);
        st = r.display.stats;
        benchmark::DoNotOptimize(r.display.vertexRadiosity.data());
    }
    state.counters["leaves"] = st["elements"]["leaves"].get<double>();
    state.counters["links"] = st["links"]["total"].get<double>();
    state.counters["dm_triangles"] = st["display_mesh"]["triangles"].get<double>();
    state.counters["gather_s"] = st["final_gather"]["seconds"].get<double>();
    state.counters["dm_s"] = st["dm_time_seconds"].get<double>();
}
BENCHMARK(BM_HierarchicalDMCornell)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
