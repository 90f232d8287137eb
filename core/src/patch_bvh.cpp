#include <hrad/core/patch_bvh.h>

#include <algorithm>
#include <numeric>

namespace hrad {

PatchBvh::PatchBvh(const Scene& scene)
    : scene_(&scene), tol_(1e-6 * std::max(scene.diameter(), 1e-300)) {
    patchBounds_.resize(scene.patches.size());
    for (std::size_t p = 0; p < scene.patches.size(); ++p)
        for (const Vec3& v : scene.patches[p].vertices) patchBounds_[p].extend(v);
    order_.resize(scene.patches.size());
    std::iota(order_.begin(), order_.end(), 0);
    nodes_.reserve(2 * order_.size() + 1);
    if (!order_.empty()) build(0, int(order_.size()));
}

int PatchBvh::build(int begin, int end) {
    const int id = int(nodes_.size());
    nodes_.emplace_back();
    Bounds3 box, centers;
    for (int i = begin; i < end; ++i) {
        box.extend(patchBounds_[order_[i]]);
        centers.extend(patchBounds_[order_[i]].center());
    }
    nodes_[id].box = box;
    if (end - begin <= 4) {
        nodes_[id].first = begin;
        nodes_[id].count = end - begin;
        return id;
    }
    const Vec3 ext = centers.hi - centers.lo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const int mid = (begin + end) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int a, int b) {
                         return patchBounds_[a].center()[axis] < patchBounds_[b].center()[axis];
                     });
    build(begin, mid);  // left child is id + 1
    const int right = build(mid, end);
    nodes_[id].first = right;
    nodes_[id].count = 0;
    return id;
}

}  // namespace hrad
