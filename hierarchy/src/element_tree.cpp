#include <hrad/core/error.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/subdivision.h>
#include <hrad/hierarchy/element_tree.h>

#include <algorithm>
#include <array>

namespace hrad::hierarchy {

namespace {

double area2d(std::span<const Vec2> p) {
    return signedArea2d(p);
}

Vec2 centroid2d(std::span<const Vec2> p) {
    const std::size_t k = p.size();
    Vec2 c(0.0);
    double a = 0.0;
    for (std::size_t i = 1; i + 1 < k; ++i) {
        const double t = 0.5 * cross2(p[i] - p[0], p[i + 1] - p[0]);
        c += t * (p[0] + p[i] + p[i + 1]) / 3.0;
        a += t;
    }
    if (a == 0.0) {
        for (const Vec2& q : p) c += q;
        return c / double(k);
    }
    return c / a;
}

/// Drop repeated and collinear corners (within `tol`), which clipping can
/// leave and which would make a triangle look like a quad to the split rule.
void cleanPolygon(std::vector<Vec2>& p, double tol) {
    bool changed = true;
    while (changed && p.size() > 3) {
        changed = false;
        for (std::size_t i = 0; i < p.size() && p.size() > 3; ++i) {
            const Vec2 a = p[(i + p.size() - 1) % p.size()], b = p[i], c = p[(i + 1) % p.size()];
            const double lac = glm::length(c - a);
            // Distance of b from the line a-c.
            const bool dup = glm::length(b - a) <= tol || glm::length(c - b) <= tol;
            const bool collinear = lac > 0.0 && std::abs(cross2(c - a, b - a)) / lac <= tol;
            if (dup || collinear) {
                p.erase(p.begin() + std::ptrdiff_t(i));
                changed = true;
                break;
            }
        }
    }
}

/// The part of convex `p` with dot(x - o, d) <= 0 (sign = +1) or >= 0 (sign = -1),
/// d a unit vector. A corner within `tol` of the line lies on it and is kept
/// on both sides: its distance's sign is rounding alone (a shadow line through
/// a box corner), and it must not decide where the child polygons start.
std::vector<Vec2> clipHalfPlane(std::span<const Vec2> p, Vec2 o, Vec2 d, double sign, double tol) {
    std::vector<Vec2> out;
    const std::size_t k = p.size();
    auto side = [&](Vec2 x) {
        const double h = sign * glm::dot(x - o, d);
        return std::abs(h) <= tol ? 0.0 : h;
    };
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 a = p[i], b = p[(i + 1) % k];
        const double da = side(a), db = side(b);
        if (da <= 0.0) out.push_back(a);
        if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
            const double t = da / (da - db);
            out.push_back(a + t * (b - a));
        }
    }
    return out;
}

/// Signed distance of q inside convex polygon p (positive inside): the
/// smallest distance to an edge line, negative when outside one.
double insideness(std::span<const Vec2> p, Vec2 q) {
    double m = kInf;
    const std::size_t k = p.size();
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 a = p[i], b = p[(i + 1) % k];
        const double len = glm::length(b - a);
        if (len <= 0.0) continue;
        m = std::min(m, cross2(b - a, q - a) / len);
    }
    return m;
}

}  // namespace

ElementTree::ElementTree(const Scene& scene) : scene_(&scene) {
    patchCount_ = int(scene.patches.size());
    tol_ = 1e-9 * std::max(scene.diameter(), 1e-300);
    const std::size_t n = scene.patches.size();
    patch_.reserve(4 * n);
    root_.resize(n);
    for (int p = 0; p < patchCount_; ++p) {
        root_[p] = size();
        std::vector<Vec2> poly = scene.patches[p].local;
        if (signedArea2d(poly) < 0.0) std::reverse(poly.begin(), poly.end());
        add(p, -1, 0, hashSeed(0x68726164ULL, std::uint64_t(p)), poly);
    }
}

ElementTree::ElementTree(const Scene& scene, const ClusterBvh& bvh) : scene_(&scene) {
    patchCount_ = int(scene.patches.size());
    tol_ = 1e-9 * std::max(scene.diameter(), 1e-300);
    const std::size_t n = scene.patches.size();
    patch_.reserve(4 * n);
    root_.assign(n, -1);
    clusterOf_.assign(n, -1);
    memberOrder_ = bvh.order;
    if (bvh.nodes.empty()) return;
    // Breadth first: (bvh node, parent cluster, level); children of one
    // node are appended together.
    struct Item {
        int node, parent, level;
    };
    std::vector<Item> queue{{0, -1, 0}};
    auto addNode = [&](const Item& it) {
        const ClusterBvh::Node& nd = bvh.nodes[it.node];
        const int id = size();
        if (nd.patch >= 0) {
            root_[nd.patch] = id;
            clusterOf_[nd.patch] = it.parent;
            std::vector<Vec2> poly = scene.patches[nd.patch].local;
            if (signedArea2d(poly) < 0.0) std::reverse(poly.begin(), poly.end());
            add(nd.patch, -1, 0, hashSeed(0x68726164ULL, std::uint64_t(nd.patch)), poly);
            return;
        }
        ++clusterCount_;
        patch_.push_back(-1);
        parent_.push_back(it.parent);
        firstChild_.push_back(-1);
        childCount_.push_back(0);
        // Only informative for a cluster (which always opens): capped.
        level_.push_back(std::uint8_t(std::min(it.level, 200)));
        key_.push_back(hashSeed(0x636c7573ULL, std::uint64_t(it.node)));
        polyOffset_.push_back(std::uint32_t(poly_.size()));
        double a = 0.0;
        for (int i = nd.begin; i < nd.end; ++i) a += scene.patches[bvh.order[i]].area;
        area_.push_back(a);
        centroid_.push_back(0.5 * (nd.lo + nd.hi));
        boxLo_.resize(std::size_t(id) + 1);
        boxHi_.resize(std::size_t(id) + 1);
        memberBegin_.resize(std::size_t(id) + 1);
        memberEnd_.resize(std::size_t(id) + 1);
        boxLo_[id] = nd.lo;
        boxHi_[id] = nd.hi;
        memberBegin_[id] = nd.begin;
        memberEnd_[id] = nd.end;
    };
    std::vector<int> ids{size()};  // element id of queue[i]
    addNode(queue[0]);
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
        const ClusterBvh::Node& nd = bvh.nodes[queue[qi].node];
        if (nd.patch >= 0) continue;
        const int self = ids[qi];
        firstChild_[self] = size();
        childCount_[self] = 2;
        for (int k = 0; k < 2; ++k) {
            const Item child{nd.child[k], self, queue[qi].level + 1};
            ids.push_back(size());
            addNode(child);
            queue.push_back(child);
        }
    }
}

void ElementTree::add(int patch, int parent, int level, std::uint64_t key,
                      std::span<const Vec2> poly) {
    HRAD_ASSERT(poly.size() >= 3, "element with {} corners", poly.size());
    HRAD_ASSERT(level < 255, "element tree deeper than 254 levels");
    patch_.push_back(patch);
    parent_.push_back(parent);
    firstChild_.push_back(-1);
    childCount_.push_back(0);
    level_.push_back(std::uint8_t(level));
    key_.push_back(key);
    poly_.insert(poly_.end(), poly.begin(), poly.end());
    polyOffset_.push_back(std::uint32_t(poly_.size()));
    area_.push_back(area2d(poly));
    centroid_.push_back(scene_->patches[patch].frame.toWorld(centroid2d(poly)));
}

void ElementTree::polygon(int e, std::vector<Vec3>& out) const {
    const Frame& f = scene_->patches[patch_[e]].frame;
    out.clear();
    for (const Vec2& q : polygon2d(e)) out.push_back(f.toWorld(q));
}

std::vector<Vec3> ElementTree::polygon(int e) const {
    std::vector<Vec3> out;
    polygon(e, out);
    return out;
}

int ElementTree::subdivide(int e) {
    if (childCount_[e] > 0) return childCount_[e];
    // Copy: add() may reallocate the pool the span points into.
    const std::vector<Vec2> p(polygon2d(e).begin(), polygon2d(e).end());
    std::vector<std::vector<Vec2>> kids;
    if (p.size() == 4 || p.size() == 3) {
        const RegularSplit<Vec2> split = regularSplit<Vec2>(p);
        for (std::size_t k = 0; k < 4; ++k) kids.emplace_back(split[k].begin(), split[k].end());
        // The hierarchy starts a triangle's middle child at the midpoint of
        // edge 1-2 (the same triangle; its corner order seeds its children's
        // rays, so it stays as the trees have always been built).
        if (p.size() == 3) std::rotate(kids[3].begin(), kids[3].begin() + 1, kids[3].end());
    } else {
        // Across the longest extent: the cut is perpendicular to the diameter.
        // Diagonals within 1e-9 of each other (of a symmetric polygon) differ
        // by rounding alone, differently at every scale: the first wins.
        double best = -1.0;
        Vec2 d(1.0, 0.0);
        for (std::size_t i = 0; i < p.size(); ++i)
            for (std::size_t j = i + 1; j < p.size(); ++j) {
                const double l = glm::length(p[j] - p[i]);
                if (l > (1.0 + 1e-9) * best) {
                    best = l;
                    d = (p[j] - p[i]) / l;
                }
            }
        const Vec2 c = centroid2d(p);
        kids = {clipHalfPlane(p, c, d, 1.0, tol_), clipHalfPlane(p, c, d, -1.0, tol_)};
        for (auto& k : kids) cleanPolygon(k, tol_);
    }
    const int first = size();
    const int lvl = level_[e] + 1;
    const std::uint64_t key = key_[e];
    const int pa = patch_[e];
    for (std::size_t i = 0; i < kids.size(); ++i)
        add(pa, e, lvl, hashSeed(key, std::uint64_t(i) + 1), kids[i]);
    firstChild_[e] = first;
    childCount_[e] = std::uint8_t(kids.size());
    return int(kids.size());
}

int ElementTree::splitByLine(int e, Vec2 normal, double offset, double minArea) {
    if (childCount_[e] > 0) return 0;
    const std::vector<Vec2> p(polygon2d(e).begin(), polygon2d(e).end());
    double lo = kInf, hi = -kInf;
    for (const Vec2& q : p) {
        const double d = glm::dot(normal, q) - offset;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
    }
    if (!(lo < -tol_ && hi > tol_)) return 0;
    // clipHalfPlane keeps dot(x - o, d) <= 0 for sign +1: o on the line.
    const Vec2 o = offset * normal;
    std::vector<Vec2> a = clipHalfPlane(p, o, normal, 1.0, tol_),
                      b = clipHalfPlane(p, o, normal, -1.0, tol_);
    cleanPolygon(a, tol_);
    cleanPolygon(b, tol_);
    if (a.size() < 3 || b.size() < 3) return 0;
    if (area2d(a) <= std::max(minArea, tol_ * tol_) || area2d(b) <= std::max(minArea, tol_ * tol_))
        return 0;
    const int first = size();
    const int lvl = level_[e] + 1;
    const std::uint64_t key = key_[e];
    const int pa = patch_[e];
    // Distinct from the regular children's keys (1..4).
    add(pa, e, lvl, hashSeed(key, 0x5350ULL + 1), a);
    add(pa, e, lvl, hashSeed(key, 0x5350ULL + 2), b);
    firstChild_[e] = first;
    childCount_[e] = 2;
    return 2;
}

namespace {

/// Does the open segment s-t pass through the interior of convex `poly`
/// (counter-clockwise) by more than `tol`? Clips the segment against every
/// edge's inner half-plane shrunk by `tol`.
bool segmentCrossesInterior(std::span<const Vec2> poly, Vec2 s, Vec2 t, double tol) {
    double t0 = 0.0, t1 = 1.0;
    const Vec2 d = t - s;
    const std::size_t k = poly.size();
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % k];
        const double len = glm::length(b - a);
        if (len <= 0.0) continue;
        // Inside: cross(b - a, x - a) / len > tol.
        const double f0 = cross2(b - a, s - a) / len - tol;
        const double fd = cross2(b - a, d) / len;
        if (fd == 0.0) {
            if (f0 <= 0.0) return false;
            continue;
        }
        const double th = -f0 / fd;
        if (fd > 0.0)
            t0 = std::max(t0, th);
        else
            t1 = std::min(t1, th);
        if (t0 >= t1) return false;
    }
    return (t1 - t0) * glm::length(d) > tol;
}

}  // namespace

int ElementTree::splitAlongSegments(int p, std::span<const std::array<Vec2, 2>> segments,
                                    double minArea) {
    // Lines of the segments, and the leaves each one crosses now: found by
    // descending only into nodes whose polygon, grown by tol, the segment
    // touches (a child lies inside its parent, so a segment missing a node
    // misses its subtree).
    const std::size_t n = segments.size();
    std::vector<Vec2> normal(n);
    std::vector<double> offset(n);
    std::vector<std::pair<int, std::uint32_t>> leafSeg;  // (leaf, segment)
    std::vector<int> stack;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& seg = segments[i];
        const Vec2 dir = seg[1] - seg[0];
        const double len = glm::length(dir);
        if (!(len > tol_)) continue;
        normal[i] = Vec2(-dir.y / len, dir.x / len);
        offset[i] = glm::dot(normal[i], seg[0]);
        stack.assign(1, root(p));
        while (!stack.empty()) {
            const int e = stack.back();
            stack.pop_back();
            if (childCount_[e] == 0) {
                if (segmentCrossesInterior(polygon2d(e), seg[0], seg[1], tol_))
                    leafSeg.emplace_back(e, std::uint32_t(i));
                continue;
            }
            if (!segmentCrossesInterior(polygon2d(e), seg[0], seg[1], -tol_)) continue;
            for (int c = firstChild_[e] + childCount_[e] - 1; c >= firstChild_[e]; --c)
                stack.push_back(c);
        }
    }
    // Stable: each leaf's segments stay in the given (significance) order.
    std::stable_sort(leafSeg.begin(), leafSeg.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });

    // Each crossed leaf becomes the root of an autopartition (a BSP whose
    // cuts are the segments' own lines; Paterson and Yao 1990): a node's
    // segments are those crossing its interior, its cut the line of one of
    // them, chosen for balance and few segments cut in two (Naylor's
    // heuristic, cost |L - R| + 2 S over the segments wholly left, wholly
    // right and straddling), and each child keeps the segments that cross
    // its own interior. Taking the segments one by one in their given order
    // instead cuts a floor under thousands of nearly parallel shadow lines
    // into a chain as deep as the lines are many. Candidates are all of a
    // node's segments when few, else kCandidates of them evenly spaced in
    // the given order (the most significant first): the cost of a node is
    // then linear in its segments and a patch's split O(n log n).
    constexpr std::size_t kCandidates = 16;
    int splits = 0;
    struct Node {
        int e;
        std::vector<std::uint32_t> segs;
    };
    std::vector<Node> work;
    std::vector<std::uint32_t> kept;
    std::vector<std::size_t> candidates;
    for (std::size_t b = 0; b < leafSeg.size();) {
        std::size_t end = b;
        while (end < leafSeg.size() && leafSeg[end].first == leafSeg[b].first) ++end;
        work.clear();
        work.push_back({leafSeg[b].first, {}});
        for (std::size_t j = b; j < end; ++j) work.back().segs.push_back(leafSeg[j].second);
        b = end;
        while (!work.empty()) {
            Node node = std::move(work.back());
            work.pop_back();
            std::vector<std::uint32_t>& segs = node.segs;
            if (level_[node.e] >= kMaxSplitLevel) {
                bspDepthLimited_ += std::int64_t(segs.size());
                continue;
            }
            const std::size_t k = segs.size();
            candidates.clear();
            if (k <= kCandidates)
                for (std::size_t c = 0; c < k; ++c) candidates.push_back(c);
            else
                for (std::size_t c = 0; c < kCandidates; ++c)
                    candidates.push_back(c * (k - 1) / (kCandidates - 1));
            std::vector<std::pair<std::int64_t, std::size_t>> ranked;  // (cost, position)
            for (const std::size_t c : candidates) {
                const std::uint32_t s = segs[c];
                std::int64_t left = 0, right = 0, straddle = 0;
                for (const std::uint32_t t : segs) {
                    if (t == s) continue;
                    double d0 = glm::dot(normal[s], segments[t][0]) - offset[s];
                    double d1 = glm::dot(normal[s], segments[t][1]) - offset[s];
                    if (std::abs(d0) <= tol_) d0 = 0.0;
                    if (std::abs(d1) <= tol_) d1 = 0.0;
                    if ((d0 < 0.0 && d1 > 0.0) || (d0 > 0.0 && d1 < 0.0))
                        ++straddle;
                    else if (d0 < 0.0 || d1 < 0.0)
                        ++left;
                    else if (d0 > 0.0 || d1 > 0.0)
                        ++right;
                }
                ranked.emplace_back(std::abs(left - right) + 2 * straddle, c);
            }
            std::sort(ranked.begin(), ranked.end());
            // The best line that the element takes (splitByLine refuses a
            // child of at most minArea).
            bool split = false;
            for (const auto& [cost, c] : ranked) {
                const std::uint32_t s = segs[c];
                if (splitByLine(node.e, normal[s], offset[s], minArea) == 0) continue;
                split = true;
                break;
            }
            if (!split) {
                // None of the sampled lines cuts it: drop them and go on
                // with the rest (every segment is tried once at a node).
                if (k > kCandidates) {
                    kept.clear();
                    std::size_t ci = 0;
                    for (std::size_t j = 0; j < k; ++j) {
                        if (ci < candidates.size() && candidates[ci] == j) {
                            ++ci;
                            continue;
                        }
                        kept.push_back(segs[j]);
                    }
                    work.push_back({node.e, kept});
                }
                continue;
            }
            ++splits;
            for (int c = firstChild_[node.e] + 1; c >= firstChild_[node.e]; --c) {
                Node child{c, {}};
                const auto poly = polygon2d(c);
                for (const std::uint32_t t : segs)
                    if (segmentCrossesInterior(poly, segments[t][0], segments[t][1], tol_))
                        child.segs.push_back(t);
                if (!child.segs.empty()) work.push_back(std::move(child));
            }
        }
    }
    return splits;
}

std::vector<int> ElementTree::patchLeaves(int p) const {
    std::vector<int> out, stack{root(p)};
    while (!stack.empty()) {
        const int e = stack.back();
        stack.pop_back();
        if (childCount_[e] == 0) {
            out.push_back(e);
            continue;
        }
        for (int c = firstChild_[e] + childCount_[e] - 1; c >= firstChild_[e]; --c)
            stack.push_back(c);
    }
    return out;
}

int ElementTree::locate(int p, Vec3 x) const {
    const Vec2 q = scene_->patches[p].frame.toLocal(x);
    int e = root(p);
    while (childCount_[e] > 0) {
        int best = firstChild_[e];
        double bestIn = -kInf;
        for (int c = firstChild_[e]; c < firstChild_[e] + childCount_[e]; ++c) {
            const double in = insideness(polygon2d(c), q);
            if (in > bestIn) {
                bestIn = in;
                best = c;
            }
        }
        e = best;
    }
    return e;
}

std::vector<int> ElementTree::leaves() const {
    std::vector<int> out;
    for (int e = 0; e < size(); ++e)
        if (childCount_[e] == 0) out.push_back(e);
    return out;
}

int ElementTree::maxLevel() const {
    int m = 0;
    for (std::size_t e = 0; e < level_.size(); ++e)
        if (patch_[e] >= 0) m = std::max(m, int(level_[e]));
    return m;
}

std::size_t ElementTree::bytes() const {
    return patch_.capacity() * sizeof(int) * 3 + childCount_.capacity() * 2 +
           area_.capacity() * sizeof(double) + centroid_.capacity() * sizeof(Vec3) +
           key_.capacity() * sizeof(std::uint64_t) +
           polyOffset_.capacity() * sizeof(std::uint32_t) + poly_.capacity() * sizeof(Vec2);
}

}  // namespace hrad::hierarchy
