#include <hrad/discontinuity/adaptive_display.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace hrad::dm {

namespace {

std::uint64_t edgeKey(int a, int b) {
    if (a > b) std::swap(a, b);
    return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint64_t(std::uint32_t(b));
}

int edgeA(std::uint64_t k) {
    return int(k >> 32);
}
int edgeB(std::uint64_t k) {
    return int(k & 0xffffffffULL);
}

}  // namespace

bool interpolationErrorExceeds(const Color& a, const Color& b, const Color& m, double tolerance,
                               double floor) {
    const double err = std::abs(luminance(m) - 0.5 * (luminance(a) + luminance(b)));
    return err > tolerance * std::max(luminance(m), floor);
}

AdaptiveDisplayStats refineDisplayByValues(ContactSplitMesh& mesh,
                                           std::vector<DisplayValue>& values,
                                           const AdaptiveDisplayOptions& options,
                                           const MidpointValues& evaluate) {
    AdaptiveDisplayStats stats;
    stats.verticesBefore = std::int64_t(mesh.vertices.size());
    double mean = 0.0;
    for (const DisplayValue& v : values) mean += luminance(v.radiosity);
    if (!values.empty()) mean /= double(values.size());
    const double floor = std::max(options.floorFraction * mean, 1e-300);
    const double minEdge2 = options.minEdge * options.minEdge;
    const std::int64_t cap =
        options.maxVertices > 0 ? options.maxVertices : std::numeric_limits<std::int64_t>::max();

    // Values at every midpoint asked so far, by edge.
    std::unordered_map<std::uint64_t, DisplayValue> known;
    auto midpoint = [&](std::uint64_t k) {
        const int a = edgeA(k), b = edgeB(k);
        return EdgeMidpoint{
            a, b, GatherPoint{mesh.vertexPatch[a], 0.5 * (mesh.gather[a].x + mesh.gather[b].x)}};
    };
    // Asks the values of the edges in `keys` (ascending) that are not known yet.
    std::vector<EdgeMidpoint> batch;
    std::vector<DisplayValue> batchOut;
    auto ask = [&](const std::vector<std::uint64_t>& keys) {
        batch.clear();
        for (const std::uint64_t k : keys)
            if (!known.contains(k)) batch.push_back(midpoint(k));
        if (batch.empty()) return;
        batchOut.assign(batch.size(), DisplayValue{});
        evaluate(batch, values, batchOut);
        stats.midpointsTested += std::int64_t(batch.size());
        for (std::size_t i = 0; i < batch.size(); ++i)
            known.emplace(edgeKey(batch[i].a, batch[i].b), batchOut[i]);
    };
    auto length2 = [&](std::uint64_t k) {
        const Vec3 d = mesh.vertices[edgeA(k)] - mesh.vertices[edgeB(k)];
        return glm::dot(d, d);
    };

    for (int round = 0; round < options.maxRounds; ++round) {
        if (std::int64_t(mesh.vertices.size()) >= cap) break;
        // The edges not tested yet, long enough to split.
        std::vector<std::uint64_t> edges;
        edges.reserve(3 * mesh.triangles.size());
        for (const auto& t : mesh.triangles)
            for (int c = 0; c < 3; ++c) edges.push_back(edgeKey(t[c], t[(c + 1) % 3]));
        std::sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        std::vector<std::uint64_t> candidates;
        for (const std::uint64_t k : edges)
            if (!known.contains(k) && length2(k) > minEdge2) candidates.push_back(k);
        if (candidates.empty()) break;
        ++stats.rounds;
        ask(candidates);

        // Marked edges, the largest errors first when the budget binds.
        struct Mark {
            double err;
            std::uint64_t key;
        };
        std::vector<Mark> marks;
        for (const std::uint64_t k : candidates) {
            const Color& a = values[edgeA(k)].radiosity;
            const Color& b = values[edgeB(k)].radiosity;
            const Color& m = known.at(k).radiosity;
            if (interpolationErrorExceeds(a, b, m, options.tolerance, floor))
                marks.push_back({std::abs(luminance(m) - 0.5 * (luminance(a) + luminance(b))), k});
        }
        if (marks.empty()) break;
        const std::int64_t room = cap - std::int64_t(mesh.vertices.size());
        if (std::int64_t(marks.size()) > room) {
            std::stable_sort(marks.begin(), marks.end(),
                             [](const Mark& x, const Mark& y) { return x.err > y.err; });
            marks.resize(std::size_t(std::max<std::int64_t>(room, 0)));
            std::sort(marks.begin(), marks.end(),
                      [](const Mark& x, const Mark& y) { return x.key < y.key; });
        }
        std::unordered_map<std::uint64_t, int> split;  // edge -> its midpoint vertex
        for (const Mark& m : marks) split.emplace(m.key, -1);
        stats.edgesSplit += std::int64_t(marks.size());

        // Closure (Rivara 1984): a triangle with a split edge splits its
        // longest edge too; repeat until no triangle asks for more.
        auto longest = [&](const std::array<int, 3>& t) {
            std::uint64_t best = edgeKey(t[0], t[1]);
            for (int c = 1; c < 3; ++c) {
                const std::uint64_t k = edgeKey(t[c], t[(c + 1) % 3]);
                const double lk = length2(k), lb = length2(best);
                if (lk > lb || (lk == lb && k < best)) best = k;
            }
            return best;
        };
        for (bool grew = true; grew;) {
            grew = false;
            std::vector<std::uint64_t> more;
            for (const auto& t : mesh.triangles) {
                bool any = false;
                for (int c = 0; c < 3 && !any; ++c)
                    any = split.contains(edgeKey(t[c], t[(c + 1) % 3]));
                if (!any) continue;
                const std::uint64_t k = longest(t);
                if (!split.contains(k)) more.push_back(k);
            }
            std::sort(more.begin(), more.end());
            more.erase(std::unique(more.begin(), more.end()), more.end());
            if (more.empty()) break;
            ask(more);
            for (const std::uint64_t k : more) split.emplace(k, -1);
            stats.closureSplits += std::int64_t(more.size());
            grew = true;
        }

        // New vertices in ascending edge order.
        std::vector<std::uint64_t> order;
        order.reserve(split.size());
        for (const auto& [k, v] : split) order.push_back(k);
        std::sort(order.begin(), order.end());
        for (const std::uint64_t k : order) {
            const EdgeMidpoint m = midpoint(k);
            split[k] = int(mesh.vertices.size());
            mesh.vertices.push_back(0.5 * (mesh.vertices[m.a] + mesh.vertices[m.b]));
            mesh.vertexPatch.push_back(m.g.patch);
            mesh.gather.push_back(m.g);
            values.push_back(known.at(k));
        }

        // Split the triangles by their split edges, keeping the orientation.
        std::vector<std::array<int, 3>> next;
        next.reserve(mesh.triangles.size() * 2);
        for (const auto& t : mesh.triangles) {
            int mid[3];
            int count = 0;
            for (int c = 0; c < 3; ++c) {
                const auto it = split.find(edgeKey(t[c], t[(c + 1) % 3]));
                mid[c] = it == split.end() ? -1 : it->second;
                count += mid[c] >= 0;
            }
            if (count == 0) {
                next.push_back(t);
                continue;
            }
            if (count == 3) {
                next.push_back({t[0], mid[0], mid[2]});
                next.push_back({mid[0], t[1], mid[1]});
                next.push_back({mid[2], mid[1], t[2]});
                next.push_back({mid[0], mid[1], mid[2]});
                continue;
            }
            // Rotate so that edge 0 (t0, t1) is split and, with two splits,
            // edge 2 (t2, t0) is the one left.
            int r = 0;
            if (count == 1)
                r = mid[0] >= 0 ? 0 : mid[1] >= 0 ? 1 : 2;
            else
                r = mid[2] < 0 ? 0 : mid[0] < 0 ? 1 : 2;
            const int v0 = t[r], v1 = t[(r + 1) % 3], v2 = t[(r + 2) % 3];
            const int m01 = mid[r], m12 = mid[(r + 1) % 3];
            if (count == 1) {
                next.push_back({v0, m01, v2});
                next.push_back({m01, v1, v2});
                continue;
            }
            next.push_back({m01, v1, m12});
            // The quad (v0, m01, m12, v2) along its shorter diagonal.
            const double d0 = glm::length(mesh.vertices[v0] - mesh.vertices[m12]);
            const double d1 = glm::length(mesh.vertices[m01] - mesh.vertices[v2]);
            if (d0 <= d1) {
                next.push_back({v0, m01, m12});
                next.push_back({v0, m12, v2});
            } else {
                next.push_back({v0, m01, v2});
                next.push_back({m01, m12, v2});
            }
        }
        mesh.triangles = std::move(next);
    }
    stats.vertices = std::int64_t(mesh.vertices.size());
    stats.triangles = std::int64_t(mesh.triangles.size());
    return stats;
}

}  // namespace hrad::dm
