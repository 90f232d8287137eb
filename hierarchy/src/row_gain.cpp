// The form-factor sum of every leaf over its own and its ancestors' links
// (the row sum of the hierarchical operator), and the gain rho times that
// sum: what a leaf would receive and reflect if every element had
// radiosity 1. A gain above 1 at some leaf is what lets a solve diverge
// (the operator's infinity norm bounds its spectral radius), so the
// divergence check names the leaf with the largest one.
#include <hrad/core/scene_checks.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include "bases/bases.h"

#include <fmt/format.h>

#include <tbb/parallel_for.h>

#include <algorithm>

namespace hrad::hierarchy {

namespace {

template <class Basis>
std::vector<LeafGain> leafGainsIn(HierarchyState& st) {
    const ElementTree& t = st.tree;
    const int np = t.patchCount();
    const std::vector<Color> B = st.B, coefB = st.coefB, H = st.H, coefH = st.coefH;
    std::fill(st.B.begin(), st.B.end(), Color(1.0));
    std::fill(st.coefB.begin(), st.coefB.end(), Color(0.0));
    tbb::parallel_for(tbb::blocked_range<int>(0, t.size(), 256),
                      [&](const tbb::blocked_range<int>& r) {
                          for (int e = r.begin(); e != r.end(); ++e) Basis::gather(st, e);
                      });
    std::vector<Color> Hc;
    st.clusterIrradiance(Hc);
    if (!Hc.empty())
        for (int p = 0; p < np; ++p) st.H[t.root(p)] += Hc[p];
    std::vector<std::vector<LeafGain>> perPatch(static_cast<std::size_t>(np));
    tbb::parallel_for(0, np, [&](int p) {
        struct Item {
            int e;
            typename Basis::Down d;
        };
        std::vector<Item> stack{{t.root(p), {}}};
        while (!stack.empty()) {
            const Item it = stack.back();
            stack.pop_back();
            const typename Basis::Down d = Basis::descend(st, it.e, it.d, t.parent(it.e));
            if (t.isLeaf(it.e)) {
                if (st.isHidden(it.e)) continue;
                const Color h = d.h;  // the mean (the linear push: at the centroid)
                const double f = std::max({h.x, h.y, h.z});
                const double g = maxComponent(st.reflectance(it.e) * h);
                perPatch[std::size_t(p)].push_back({it.e, f, g});
                continue;
            }
            for (int c = t.firstChild(it.e) + t.childCount(it.e) - 1; c >= t.firstChild(it.e); --c)
                stack.push_back({c, d});
        }
    });
    st.B = B;
    st.coefB = coefB;
    st.H = H;
    st.coefH = coefH;
    std::vector<LeafGain> out;
    for (auto& v : perPatch) out.insert(out.end(), v.begin(), v.end());
    return out;
}

}  // namespace

std::vector<LeafGain> HierarchyState::leafGains() {
    std::vector<LeafGain> out;
    withBasis(opts, [&](auto basis) { out = leafGainsIn<decltype(basis)>(*this); });
    return out;
}

std::string HierarchyState::largestGainNote() {
    const std::vector<LeafGain> g = leafGains();
    const auto best = std::max_element(g.begin(), g.end(), [](const LeafGain& a, const LeafGain& b) {
        return a.gain < b.gain;
    });
    if (best == g.end() || !(best->gain >= 1.0)) return {};
    const int e = best->leaf;
    return fmt::format(
        "; the largest reflectance times form-factor sum of an element is {:.3g} (sum {:.3g}) at "
        "{} (level {}), whose largest links are: {}",
        best->gain, best->formFactorSum, patchSource(scene, tree.patch(e)), tree.level(e),
        describeLeafLinks(e, 4));
}

std::string HierarchyState::describeLeafLinks(int leaf, int most) const {
    struct Row {
        int receiver, source;
        double f;
        int vis;
    };
    std::vector<Row> rows;
    for (int a = leaf; a >= 0; a = tree.parent(a))
        for (std::uint32_t l = links.offset[a]; l < links.offset[a + 1]; ++l)
            rows.push_back({a, links.source[l], double(links.formFactor[l]),
                            int(links.visibility[l])});
    std::sort(rows.begin(), rows.end(), [](const Row& x, const Row& y) { return x.f > y.f; });
    std::string s;
    static const char* kVis[] = {"hidden", "partly visible", "visible"};
    for (int i = 0; i < int(rows.size()) && i < most; ++i) {
        const Row& r = rows[std::size_t(i)];
        const int sp = tree.patch(r.source);
        s += fmt::format("{}F {:.3g} from {} ({}{})", i ? "; " : "", r.f,
                         sp >= 0 ? patchSource(scene, sp) : std::string("a cluster"),
                         kVis[std::min(r.vis, 2)],
                         r.receiver != leaf ? fmt::format(", received {} level(s) up",
                                                          tree.level(leaf) - tree.level(r.receiver))
                                            : std::string());
    }
    return s;
}

}  // namespace hrad::hierarchy
