// Radiosity bounds B_lo <= B <= B_hi over the hierarchy (Lischinski, Smits
// and Greenberg 1994, sec. 5), from the links' ranges [lo_l, hi_l] of the
// point-to-source form factor over their receivers.
//
// At a point x of a leaf, the links of the leaf and its ancestors cover
// disjoint parts of the scene, so their point form factors F_l(x) sum to at
// most 1. Hence
//   H_lo(x) = sum_l lo_l B_lo,s
//   H_hi(x) = max sum_l F_l B_hi,s  over  lo_l <= F_l <= hi_l, sum_l F_l <= 1,
// a fractional knapsack: every link at lo_l, then the remaining budget
// 1 - sum lo_l spent on the brightest sources first. Without the budget the
// sum of the links' maxima (each taken at a different x) overshoots many
// times. An element's links with slack (hi > lo) are kept sorted by source
// brightness; a leaf merges the sorted lists of its path lazily, so the cost
// is that of the few links the budget reaches. The pull takes the minimum and
// maximum over children, so an element's bounds hold at every point of it.
//
// The slack links of every element are listed once per solve. Their order is
// brought up to date in a sweep only when a leaf below actually spends a
// binding budget, and starting from the previous sweep's order: B_hi changes
// little between sweeps, so an insertion sort that touches few links does it
// (a full sort when the order has moved a lot). The order is a strict total
// order (brightness, then link index), so the result is the same as a full
// sort for any thread count.
//
// Jacobi sweeps (all sources at the previous sweep's bounds). For the
// conservative variant they start from B_lo = E and B_hi = max E / (1 - max
// rho): both sequences are then monotone, so every sweep gives valid bounds.
// Estimated ranges prove nothing, and their sweeps start from B, which is
// close to both bounds.
#include <hrad/hierarchy/hierarchy_state.h>

#include <tbb/parallel_for.h>

#include <algorithm>

namespace hrad::hierarchy {

namespace {

inline double absSum(Color c) {
    return std::abs(c.x) + std::abs(c.y) + std::abs(c.z);
}

constexpr int kMaxSteps = 48;

/// Subtrees of at least this many elements have their children visited in
/// parallel (BoundsSweep::visit): a fixed size, so that the order of the
/// sums does not depend on the thread count.
constexpr std::uint32_t kParallelSubtree = 1024;

/// Slack lists of at least this many links are sorted at the start of a
/// sweep, in parallel (solveRadiosityBounds).
constexpr std::uint32_t kLongSlackList = 256;

struct BoundsSweep {
    HierarchyState& st;
    const std::vector<Color>& loOld;
    const std::vector<Color>& hiOld;
    /// Per channel, each element's slack links, [slackOffset[e],
    /// slackOffset[e+1]), by descending B_hi,s once brought up to date.
    std::vector<std::uint32_t>* order;
    const std::vector<std::uint32_t>& slackOffset;
    /// Per channel and element: the sweep its order was last sorted for.
    std::vector<int>* sortedSweep;
    /// Per channel, beside `order`: each slack link's hiOld[source][c] and
    /// its slack upper - lower, filled when its element is sorted, so that
    /// the knapsack reads its lists in sequence rather than through the
    /// link and source indices.
    std::vector<double>* sortedHi;
    std::vector<double>* sortedExtra;
    int sweep;
    std::vector<Color>& loNew;
    std::vector<Color>& hiNew;
    /// Per element, the elements of its subtree (itself included).
    const std::vector<std::uint32_t>& subtree;

    /// Sort element e's slack links of channel c by descending hiOld of
    /// their source (ties by link index), from the order they are in now.
    void sortSlack(int e, int c) {
        if (sortedSweep[c][e] == sweep) return;
        sortedSweep[c][e] = sweep;
        const LinkSet& L = st.links;
        std::uint32_t* o = order[c].data() + slackOffset[e];
        const std::uint32_t n = slackOffset[e + 1] - slackOffset[e];
        auto before = [&](std::uint32_t x, std::uint32_t y) {
            const double bx = hiOld[L.source[x]][c], by = hiOld[L.source[y]][c];
            return bx > by || (bx == by && x < y);
        };
        // Insertion sort while it stays cheap, else a full sort.
        std::size_t moves = 0;
        const std::size_t limit = 4 * std::size_t(n) + 16;
        for (std::uint32_t i = 1; i < n; ++i) {
            const std::uint32_t x = o[i];
            std::uint32_t j = i;
            while (j > 0 && before(x, o[j - 1])) {
                o[j] = o[j - 1];
                --j;
                ++moves;
            }
            o[j] = x;
            if (moves > limit) {
                std::sort(o, o + n, before);
                break;
            }
        }
        double* hi = sortedHi[c].data() + slackOffset[e];
        double* extra = sortedExtra[c].data() + slackOffset[e];
        for (std::uint32_t i = 0; i < n; ++i) {
            hi[i] = hiOld[L.source[o[i]]][c];
            extra[i] = double(L.upper[o[i]]) - double(L.lower[o[i]]);
        }
    }

    struct Sums {
        Color hlo{0.0}, hbase{0.0}, hextra{0.0};
        double loSum = 0.0, extraSum = 0.0;
        /// The patch's cluster ancestors' links (lower bound 0) as one item.
        HierarchyState::ClusterUpper cluster;
    };
    std::vector<int> path;
    std::vector<std::uint32_t> pos, end;
    /// Brightness hiOld[source][c] of the link at pos[i], -inf once list i
    /// is spent: -inf never beats the best so far (which starts at -inf),
    /// so a spent list is skipped as if tested for.
    std::vector<double> head;

    /// The knapsack's fill of `budget` for channel c, the cluster item
    /// (capacity clusterK at brightness clusterBright) among the links.
    double spend(int c, double budget, double clusterK, double clusterBright) {
        // The lists of the path's elements that have slack links, in path
        // order (ties go to the first, as over the whole path).
        pos.clear();
        end.clear();
        for (const int e : path) {
            if (slackOffset[std::size_t(e) + 1] == slackOffset[std::size_t(e)]) continue;
            sortSlack(e, c);
            pos.push_back(slackOffset[std::size_t(e)]);
            end.push_back(slackOffset[std::size_t(e) + 1]);
        }
        const std::size_t d = pos.size();
        head.resize(d);
        const double* hi = sortedHi[c].data();
        const double* slack = sortedExtra[c].data();
        auto brightness = [&](std::size_t i) { return pos[i] == end[i] ? -kInf : hi[pos[i]]; };
        for (std::size_t i = 0; i < d; ++i) head[i] = brightness(i);
        double h = 0.0;
        int steps = 0;
        while (budget > 0.0) {
            // The brightest item (the cluster item first, then the first
            // list, on ties), the brightest of the items before it and of
            // the lists after it.
            int best = -1;
            double bb = clusterK > 0.0 ? clusterBright : -kInf;
            double before = bb, after = -kInf;
            for (std::size_t i = 0; i < d; ++i) {
                if (head[i] > bb) {
                    before = bb;
                    after = -kInf;
                    bb = head[i];
                    best = int(i);
                } else if (best >= 0) {
                    after = std::max(after, head[i]);
                }
            }
            if (best < 0 && !(clusterK > 0.0)) break;
            if (++steps > kMaxSteps) {
                // Spend the rest at the brightest remaining source: still an
                // upper bound, in bounded time for leaves with long paths.
                h += budget * bb;
                break;
            }
            if (best < 0) {
                const double take = std::min(budget, clusterK);
                h += take * bb;
                budget -= take;
                clusterK = 0.0;
                continue;
            }
            // Take from list `best` while its next link stays the brightest
            // item (the others are unchanged), without a new scan.
            for (;;) {
                const double extra = slack[pos[best]++];
                head[std::size_t(best)] = brightness(std::size_t(best));
                const double take = std::min(budget, extra);
                h += take * bb;
                budget -= take;
                const double next = head[std::size_t(best)];
                if (!(budget > 0.0) || !(next > before && next >= after)) break;
                bb = next;
                if (++steps > kMaxSteps) {
                    h += budget * bb;
                    return h;
                }
            }
        }
        return h;
    }

    void visit(int e, Sums down, double& change) {
        const ElementTree& t = st.tree;
        const LinkSet& L = st.links;
        Sums s = down;
        // An element holding hidden area: its links' ranges are those of
        // its exposed part already (HierarchyState::exposedArea).
        for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) {
            const double lo = L.lower[l], hi = L.upper[l];
            const int src = L.source[l];
            s.hlo += lo * loOld[src];
            s.hbase += lo * hiOld[src];
            s.loSum += lo;
            if (hi > lo) {
                s.hextra += (hi - lo) * hiOld[src];
                s.extraSum += hi - lo;
            }
        }
        path.push_back(e);
        if (t.isLeaf(e)) {
            Color hhi = s.hbase;
            const double budget = std::max(0.0, 1.0 - s.loSum);
            if (s.extraSum + s.cluster.k <= budget) {
                hhi += s.hextra + s.cluster.h;  // the budget does not bind
            } else {
                for (int c = 0; c < 3; ++c)
                    hhi[c] += spend(c, budget, s.cluster.k, s.cluster.bright[c]);
            }
            const Color rho = st.isHidden(e) ? Color(0.0) : st.reflectance(e);
            loNew[e] = st.emission(e) + rho * s.hlo;
            hiNew[e] = st.emission(e) + rho * hhi;
            change += t.area(e) * (absSum(loNew[e] - loOld[e]) + absSum(hiNew[e] - hiOld[e]));
        } else {
            const int first = t.firstChild(e), nc = t.childCount(e);
            if (subtree[std::size_t(e)] >= kParallelSubtree) {
                // A large subtree (the floor under a room of boxes holds
                // most of the scene's elements, and one patch was one task)
                // is visited by its children in parallel. The path's lists
                // are sorted first, so that the children only read them;
                // sortSlack gives the same order whenever it runs. Each
                // child's change is summed apart and added in child order:
                // the same sum for any thread count.
                for (const int a : path)
                    if (slackOffset[std::size_t(a) + 1] > slackOffset[std::size_t(a)])
                        for (int c = 0; c < 3; ++c) sortSlack(a, c);
                std::vector<double> part(std::size_t(nc), 0.0);
                tbb::parallel_for(0, nc, [&](int k) {
                    BoundsSweep sub{st,     loOld,    hiOld, order, slackOffset, sortedSweep,
                                    sortedHi, sortedExtra, sweep, loNew, hiNew,  subtree,
                                    path,   {},       {},    {}};
                    sub.visit(first + k, s, part[std::size_t(k)]);
                });
                for (const double x : part) change += x;
            } else {
                for (int c = first; c < first + nc; ++c) visit(c, s, change);
            }
            Color lo(kInf), hi(-kInf);
            // Over the exposed children when some are hidden.
            const bool exposed = st.exposedScale(e) != 1.0;
            for (int c = first; c < first + nc; ++c) {
                if (exposed && !(st.exposedArea[std::size_t(c)] > 0.0)) continue;
                lo = glm::min(lo, loNew[c]);
                hi = glm::max(hi, hiNew[c]);
            }
            loNew[e] = lo;
            hiNew[e] = hi;
        }
        path.pop_back();
    }
};

}  // namespace

int HierarchyState::solveRadiosityBounds() {
    const int np = tree.patchCount();
    const int n = tree.size();
    if (!(emittedSum > 0.0)) {
        std::fill(Blo.begin(), Blo.end(), Color(0.0));
        std::fill(Bhi.begin(), Bhi.end(), Color(0.0));
        boundsSolved = true;
        return 0;
    }
    if (!boundsSolved && opts.bounds == BoundVariant::Estimated) {
        // Estimated ranges give no proof anyway: start from the solution,
        // which is close, rather than from far above.
        Blo = B;
        Bhi = B;
    } else if (!boundsSolved) {
        Color emax(0.0), rmax(0.0);
        for (int p = 0; p < np; ++p) {
            emax = glm::max(emax, emit[p]);
            rmax = glm::max(rmax, rho[p]);
        }
        const Color up = emax / glm::max(Color(1.0) - rmax, Color(1e-6));
        for (int e = 0; e < n; ++e) {
            Blo[e] = emission(e);
            Bhi[e] = up;
        }
    }
    // Every element's slack links (hi > lo), once per solve: links without
    // slack take no budget.
    std::vector<std::uint32_t> slackOffset(static_cast<std::size_t>(n) + 1, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
        for (int e = r.begin(); e != r.end(); ++e) {
            std::uint32_t k = 0;
            for (std::uint32_t l = links.offset[e]; l < links.offset[e + 1]; ++l)
                k += links.upper[l] > links.lower[l] ? 1 : 0;
            slackOffset[e + 1] = k;
        }
    });
    for (int e = 0; e < n; ++e) slackOffset[e + 1] += slackOffset[e];
    std::vector<std::uint32_t> order[3];
    order[0].resize(slackOffset[n]);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
        for (int e = r.begin(); e != r.end(); ++e) {
            std::uint32_t k = slackOffset[e];
            for (std::uint32_t l = links.offset[e]; l < links.offset[e + 1]; ++l)
                if (links.upper[l] > links.lower[l]) order[0][k++] = l;
        }
    });
    order[1] = order[0];
    order[2] = order[0];
    std::vector<int> sortedSweep[3];
    for (auto& s : sortedSweep) s.assign(static_cast<std::size_t>(n), -1);
    std::vector<double> sortedHi[3], sortedExtra[3];
    for (int c = 0; c < 3; ++c) {
        sortedHi[c].resize(order[0].size());
        sortedExtra[c].resize(order[0].size());
    }
    // Subtree sizes (children have larger ids than their parents).
    std::vector<std::uint32_t> subtree(static_cast<std::size_t>(n), 1);
    for (int e = n - 1; e >= 0; --e)
        if (tree.kind(e) == ElementTree::Kind::Surface && tree.parent(e) >= 0)
            subtree[std::size_t(tree.parent(e))] += subtree[std::size_t(e)];
    std::vector<Color> loNew(static_cast<std::size_t>(n)), hiNew(static_cast<std::size_t>(n));
    std::vector<double> change(std::size_t(np), 0.0);
    // Bounds need less precision than the radiosity itself. The slack order
    // is brought up to date every sweep: with a stale order the knapsack is
    // filled out of order, which is not an upper bound and makes the sweeps
    // oscillate.
    // Links received by clusters: an upper bound per patch, in the budget as
    // one item at the brightest of their sources, and no lower bound.
    // Outside the budget their upper factors can sum past 1 / rho, and the
    // sweeps of B_hi then grow without end.
    const std::vector<float> upperShare = clusterUpperShares();
    std::vector<ClusterUpper> Hc;
    const bool exact = opts.bounds == BoundVariant::Conservative;
    const double tol = std::max(opts.solveTolerance, exact ? 1e-5 : 1e-4);
    // The long slack lists (the upper elements of a large patch: a room's
    // floor holds links to most of its boxes) are on almost every path, so
    // they are sorted at the start of each sweep, all lists and channels in
    // parallel, rather than by the first leaf below them, one after
    // another; sortSlack gives the same order whenever it runs.
    // (Only the patches' elements: a cluster's links enter the budget as
    // one item, clusterIrradianceUpper, and its list is never read.)
    std::vector<std::pair<int, int>> longLists;
    for (int e = 0; e < n; ++e)
        if (tree.kind(e) == ElementTree::Kind::Surface &&
            slackOffset[std::size_t(e) + 1] - slackOffset[std::size_t(e)] >= kLongSlackList)
            for (int c = 0; c < 3; ++c) longLists.push_back({e, c});
    int it = 0;
    while (it < opts.maxIterations) {
        std::fill(change.begin(), change.end(), 0.0);
        clusterIrradianceUpper(upperShare, Bhi, Hc);
        tbb::parallel_for(std::size_t(0), longLists.size(), [&](std::size_t k) {
            BoundsSweep sw{*this, Blo,   Bhi,   order,   slackOffset, sortedSweep, sortedHi,
                           sortedExtra, it, loNew, hiNew, subtree, {},          {},
                           {},          {}};
            sw.sortSlack(longLists[k].first, longLists[k].second);
        });
        tbb::parallel_for(0, np, [&](int p) {
            BoundsSweep sw{*this, Blo,   Bhi,   order,   slackOffset, sortedSweep, sortedHi,
                           sortedExtra, it, loNew, hiNew, subtree, {},          {},
                           {},          {}};
            BoundsSweep::Sums down;
            if (!Hc.empty()) down.cluster = Hc[p];
            sw.visit(tree.root(p), down, change[p]);
        });
        Blo.swap(loNew);
        Bhi.swap(hiNew);
        if (!Hc.empty()) clusterPullBounds();
        ++it;
        double total = 0.0;
        for (double c : change) total += c;
        if (total / emittedSum < tol) break;
    }
    boundsSolved = true;
    return it;
}

}  // namespace hrad::hierarchy
