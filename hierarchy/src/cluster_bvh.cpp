#include <hrad/hierarchy/cluster_bvh.h>

#include <algorithm>
#include <array>

namespace hrad::hierarchy {

namespace {

constexpr int kBins = 16;

struct Box {
    Vec3 lo{kInf}, hi{-kInf};
    void grow(const Box& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    void grow(Vec3 p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    double halfArea() const {
        if (!(hi.x >= lo.x)) return 0.0;
        const Vec3 d = hi - lo;
        return d.x * d.y + d.y * d.z + d.z * d.x;
    }
};

}  // namespace

ClusterBvh buildClusterBvh(const Scene& scene) {
    const int n = int(scene.patches.size());
    ClusterBvh bvh;
    if (n == 0) return bvh;
    std::vector<Box> box(static_cast<std::size_t>(n));
    std::vector<Vec3> centre(static_cast<std::size_t>(n));
    for (int p = 0; p < n; ++p) {
        for (const Vec3& v : scene.patches[p].vertices) box[p].grow(v);
        centre[p] = 0.5 * (box[p].lo + box[p].hi);
    }
    bvh.order.resize(std::size_t(n));
    for (int p = 0; p < n; ++p) bvh.order[p] = p;
    bvh.nodes.reserve(std::size_t(2 * n));
    bvh.nodes.push_back({});
    bvh.nodes[0].begin = 0;
    bvh.nodes[0].end = n;
    // Explicit stack of nodes to split (depth first; node ids in creation order).
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const int id = stack.back();
        stack.pop_back();
        const int b = bvh.nodes[id].begin, e = bvh.nodes[id].end;
        Box bounds, cbounds;
        for (int i = b; i < e; ++i) {
            bounds.grow(box[bvh.order[i]]);
            cbounds.grow(centre[bvh.order[i]]);
        }
        bvh.nodes[id].lo = bounds.lo;
        bvh.nodes[id].hi = bounds.hi;
        if (e - b == 1) {
            bvh.nodes[id].patch = bvh.order[b];
            continue;
        }
        // The cheapest of the 3 x (kBins - 1) binned splits by SAH.
        double bestCost = kInf;
        int bestAxis = -1, bestBin = 0;
        for (int a = 0; a < 3; ++a) {
            const double extent = cbounds.hi[a] - cbounds.lo[a];
            if (!(extent > 0.0)) continue;
            std::array<Box, kBins> bins{};
            std::array<int, kBins> count{};
            const double scale = kBins / extent;
            for (int i = b; i < e; ++i) {
                const int p = bvh.order[i];
                const int k = std::min(kBins - 1, int((centre[p][a] - cbounds.lo[a]) * scale));
                bins[k].grow(box[p]);
                ++count[k];
            }
            std::array<double, kBins> rightCost{};
            Box acc;
            int cnt = 0;
            for (int k = kBins - 1; k > 0; --k) {
                acc.grow(bins[k]);
                cnt += count[k];
                rightCost[k] = cnt ? acc.halfArea() * cnt : 0.0;
            }
            acc = Box{};
            cnt = 0;
            for (int k = 0; k + 1 < kBins; ++k) {
                acc.grow(bins[k]);
                cnt += count[k];
                if (cnt == 0 || cnt == e - b) continue;
                const double cost = acc.halfArea() * cnt + rightCost[k + 1];
                if (cost < bestCost) {
                    bestCost = cost;
                    bestAxis = a;
                    bestBin = k;
                }
            }
        }
        int mid = b + (e - b) / 2;
        if (bestAxis >= 0) {
            const int a = bestAxis;
            const double scale = kBins / (cbounds.hi[a] - cbounds.lo[a]);
            const auto it =
                std::stable_partition(bvh.order.begin() + b, bvh.order.begin() + e, [&](int p) {
                    return std::min(kBins - 1, int((centre[p][a] - cbounds.lo[a]) * scale)) <=
                           bestBin;
                });
            mid = int(it - bvh.order.begin());
        }
        const int left = int(bvh.nodes.size());
        bvh.nodes.push_back({});
        bvh.nodes.push_back({});
        bvh.nodes[left].begin = b;
        bvh.nodes[left].end = mid;
        bvh.nodes[left + 1].begin = mid;
        bvh.nodes[left + 1].end = e;
        bvh.nodes[id].child[0] = left;
        bvh.nodes[id].child[1] = left + 1;
        stack.push_back(left + 1);
        stack.push_back(left);
    }
    return bvh;
}

}  // namespace hrad::hierarchy
