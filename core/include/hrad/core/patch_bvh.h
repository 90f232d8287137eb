// A bounding-volume hierarchy over the scene's patch boxes, for culling
// candidates: the blockers of a shaft (hierarchy), the patches near a contact
// or crossing a wedge (discontinuity).
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>

#include <span>
#include <type_traits>
#include <vector>

namespace hrad {

/// Flat, depth-first nodes (median split of the box centres on their longest
/// axis, at most four patches a leaf); a node's left child follows it.
class PatchBvh {
  public:
    explicit PatchBvh(const Scene& scene);
    const Bounds3& patchBounds(int p) const { return patchBounds_[p]; }
    /// Length below which `mayBlock` counts a point as on a separating plane:
    /// 1e-6 of the scene diameter.
    double tolerance() const { return tol_; }

    /// Calls `visit(patch)` for every patch whose box passes `test`, skipping
    /// a node as soon as its box fails. `visit` may return bool: true stops
    /// the query. Returns the number of patch boxes that failed the test.
    template <class Test, class Visit>
    long query(Test&& test, Visit&& visit) const;

    /// True if some patch other than `skipA` and `skipB` may enter convex
    /// volume `v` (conservative: false means that none does). `v` answers
    /// separates(const Bounds3&, tol) and separates(span of corners, tol), as
    /// hierarchy's Shaft does.
    template <class Volume>
    bool mayBlock(const Volume& v, int skipA, int skipB) const {
        bool found = false;
        query([&](const Bounds3& b) { return !v.separates(b, tol_); },
              [&](int p) {
                  if (p == skipA || p == skipB) return false;
                  found = !v.separates(std::span<const Vec3>(scene_->patches[p].vertices), tol_);
                  return found;
              });
        return found;
    }

  private:
    struct Node {
        Bounds3 box;
        int first = 0;  ///< leaf: first index into order_; inner: right child
        int count = 0;  ///< leaf: number of patches; inner: 0
    };
    int build(int begin, int end);
    const Scene* scene_;
    double tol_;
    std::vector<Bounds3> patchBounds_;
    std::vector<int> order_;
    std::vector<Node> nodes_;
};

template <class Test, class Visit>
long PatchBvh::query(Test&& test, Visit&& visit) const {
    if (nodes_.empty()) return 0;
    long culled = 0;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const int self = stack[--top];
        const Node& n = nodes_[self];
        if (!test(n.box)) continue;
        if (n.count > 0) {
            for (int i = n.first; i < n.first + n.count; ++i) {
                if (!test(patchBounds_[order_[i]])) {
                    ++culled;
                    continue;
                }
                if constexpr (std::is_same_v<decltype(visit(order_[i])), bool>) {
                    if (visit(order_[i])) return culled;
                } else {
                    visit(order_[i]);
                }
            }
        } else {
            stack[top++] = n.first;
            stack[top++] = self + 1;
        }
    }
    return culled;
}

}  // namespace hrad
