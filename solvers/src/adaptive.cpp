// Adaptive subdivision with substructuring (Cohen, Greenberg, Immel, Brock 1986).
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/subdivision.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/adaptive.h>
#include <hrad/solvers/form_factor_matrix.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <numeric>

namespace hrad::solvers {

nlohmann::json AdaptiveOptions::toJson() const {
    nlohmann::json j = fieldsJson(*this);
    j["coarse"] = fieldsJson(coarse);
    return j;
}

namespace {

constexpr std::uint64_t kNoRow = ~std::uint64_t(0);

// Every element of the substructuring ever created, flat, with its row of
// the element-to-patch matrix; a leaf has firstChild < 0. Split by the
// regular rule of core/subdivision.h, as the hierarchy's elements are.
struct SubstructureElements {
    std::vector<std::array<Vec3, 4>> corner;
    std::vector<std::uint8_t> cornerCount;
    std::vector<int> coarse, parent, firstChild, level;
    std::vector<std::uint64_t> key;  ///< stable per element: seeds its shadow rays
    std::vector<double> area;
    std::vector<Color> radiosity;
    std::vector<std::uint64_t> rowBegin, rowEnd;  ///< element-to-patch row in the pool

    std::size_t size() const { return coarse.size(); }
    std::span<const Vec3> polygon(std::size_t e) const {
        return {corner[e].data(), std::size_t(cornerCount[e])};
    }
    int add(std::span<const Vec3> poly, int coarsePatch, int par, int lvl, std::uint64_t k,
            Color b) {
        HRAD_ASSERT(poly.size() == 3 || poly.size() == 4, "element with {} corners", poly.size());
        std::array<Vec3, 4> c{};
        std::copy(poly.begin(), poly.end(), c.begin());
        corner.push_back(c);
        cornerCount.push_back(std::uint8_t(poly.size()));
        coarse.push_back(coarsePatch);
        parent.push_back(par);
        firstChild.push_back(-1);
        level.push_back(lvl);
        key.push_back(k);
        area.push_back(polygonArea(poly));
        radiosity.push_back(b);
        rowBegin.push_back(kNoRow);
        rowEnd.push_back(kNoRow);
        return int(size() - 1);
    }
    /// Split leaf e into four; children start with the parent's radiosity.
    void split(std::size_t e) {
        const std::array<Vec3, 4> c = corner[e];
        const int nc = cornerCount[e];
        const int first = int(size());
        const RegularSplit<Vec3> kids =
            regularSplit<Vec3>(std::span<const Vec3>(c.data(), std::size_t(nc)));
        for (int k = 0; k < 4; ++k)
            add(kids[std::size_t(k)], coarse[e], int(e), level[e] + 1,
                hashSeed(key[e], std::uint64_t(k) + 1), radiosity[e]);
        firstChild[e] = first;
    }
    double longestEdge(std::size_t e) const {
        double m = 0.0;
        const int nc = cornerCount[e];
        for (int k = 0; k < nc; ++k)
            m = std::max(m, glm::length(corner[e][(k + 1) % nc] - corner[e][k]));
        return m;
    }
};

}  // namespace

namespace {

using Row = std::vector<std::pair<std::uint32_t, double>>;

/// One substructuring solve (Cohen, Greenberg, Immel and Brock 1986): the
/// coarse patches and their radiosity system, the element tree below them
/// with a row of element-to-patch form factors per element, and the result
/// as it grows pass by pass.
class Substructuring {
  public:
    Substructuring(const Scene& scene, const Visibility& vis, const AdaptiveOptions& opts,
                   const ProgressCallback& progress)
        : scene_(scene),
          vis_(vis),
          opts_(opts),
          progress_(progress),
          diameter_(scene.diameter()),
          coarseMesh_(buildUniformMesh(scene, opts.coarse)),
          patches_(elementSet(scene, coarseMesh_)),
          np_(patches_.size()) {
        for (std::size_t p = 0; p < np_; ++p)
            HRAD_ASSERT(coarseMesh_.cornerCount(p) == 3 || coarseMesh_.cornerCount(p) == 4,
                        "coarse element {} has {} corners", p, coarseMesh_.cornerCount(p));
        {
            // Element-to-patch rows of every element ever created (interior
            // nodes included, at most 4/3 of the leaves) and the patch matrix.
            const std::size_t maxRows = opts.maxElements + opts.maxElements / 3 + np_;
            const std::size_t bytes =
                maxRows * np_ * (sizeof(std::uint32_t) + sizeof(double)) + csrBytes(np_, np_ * np_);
            if (bytes > opts.memoryLimit)
                throwMemoryLimit("the element-to-patch form factors", opts.maxElements, bytes,
                                 opts.memoryLimit);
        }
        patchSys_ = radiositySystem(scene, coarseMesh_);
        for (std::size_t p = 0; p < np_; ++p)
            tree_.add(patches_.polygon(p), int(p), -1, 0, hashSeed(p, 0x5eedULL),
                      patchSys_.emission[p]);
        for (int l = 0; l < opts.initialLevels; ++l) {
            const std::size_t count = tree_.size();
            for (std::size_t e = 0; e < count; ++e)
                if (tree_.firstChild[e] < 0) tree_.split(e);
        }
        patchB_ = patchSys_.emission;
        res_.patches = np_;
        rays0_ = vis.raysCast();
        tol_ = patches_.planeTolerance;
    }

    /// The refine-solve loop (see solveSubstructured).
    AdaptiveResult run(const PassCallback& onPass) {
        for (int pass = 0; pass < opts_.maxPasses; ++pass) {
            collectLeaves();
            res_.elementsPerPass.push_back(leaves_.size());
            computeFreshRows(pass);
            solvePatches(patchMatrix());
            gatherElements();
            res_.passes = pass + 1;
            if (onPass) {
                snapshot();
                onPass(pass, res_);
            }
            if (pass + 1 == opts_.maxPasses) break;
            if (!subdivide()) break;
        }
        collectLeaves();
        snapshot();
        return std::move(res_);
    }

  private:
    Color emissionOf(std::size_t e) const { return patchSys_.emission[tree_.coarse[e]]; }
    Color reflectanceOf(std::size_t e) const { return patchSys_.reflectance[tree_.coarse[e]]; }

    void collectLeaves() {
        leaves_.clear();
        for (std::size_t e = 0; e < tree_.size(); ++e)
            if (tree_.firstChild[e] < 0) leaves_.push_back(e);
    }

    /// The result as it stands: leaves, their radiosity, energy balance.
    void snapshot() {
        AdaptiveResult& r = res_;
        r.elements = ElementSet{};
        r.elements.planeTolerance = tol_;
        r.level.clear();
        r.coarsePatch.clear();
        r.radiosity.clear();
        r.energy = EnergyBalance{};
        r.storedFactors = 0;
        for (std::size_t e : leaves_) {
            const int c = tree_.coarse[e];
            r.elements.add(tree_.polygon(e), patches_.normal[c], patches_.patch[c]);
            r.level.push_back(tree_.level[e]);
            r.coarsePatch.push_back(c);
            r.radiosity.push_back(tree_.radiosity[e]);
            Color h(0.0);
            double rowSum = 0.0;
            for (std::uint64_t k = tree_.rowBegin[e]; k < tree_.rowEnd[e]; ++k) {
                h += poolVal_[k] * patchB_[poolCol_[k]];
                rowSum += poolVal_[k];
            }
            r.storedFactors += tree_.rowEnd[e] - tree_.rowBegin[e];
            const double a = tree_.area[e];
            r.energy.emitted += a * emissionOf(e);
            r.energy.absorbed += a * (Color(1.0) - reflectanceOf(e)) * h;
            r.energy.escaped += a * (1.0 - rowSum) * tree_.radiosity[e];
        }
        r.energy.finish();
        r.patchRadiosity = patchB_;
        r.rays = vis_.raysCast() - rays0_;
    }

    /// Rows F_eQ of the leaves that have none yet (new elements only).
    void computeFreshRows(int pass) {
        std::vector<std::size_t> fresh;
        for (std::size_t e : leaves_)
            if (tree_.rowBegin[e] == kNoRow) fresh.push_back(e);
        std::vector<Row> rows(fresh.size());
        std::vector<std::uint64_t> evaluated(fresh.size(), 0);
        ProgressReporter report(progress_, fmt::format("form factors (pass {})", pass),
                                fresh.size(), "elements");
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, fresh.size(), 1), [&](const auto& r) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                const std::size_t e = fresh[k];
                const int c = tree_.coarse[e];
                const auto pe = tree_.polygon(e);
                const Vec3 ne = patches_.normal[c];
                const int se = patches_.patch[c];
                for (std::size_t q = 0; q < np_; ++q) {
                    if (int(q) == c || patches_.patch[q] == se) continue;
                    const auto pq = patches_.polygon(q);
                    if (!mayInteract(pe, ne, pq, patches_.normal[q], tol_)) continue;
                    ++evaluated[k];
                    double f = polygonFormFactor(pe, ne, pq, opts_.quadratureOrder,
                                                 opts_.quadratureTolerance);
                    if (f > 0.0 && opts_.shadowRays > 0)
                        f *= weightedVisibleFraction(vis_, pe, ne, se, pq, patches_.normal[q],
                                                     patches_.patch[q], opts_.shadowRays,
                                                     hashSeed(tree_.key[e], q));
                    if (f > 0.0) rows[k].emplace_back(std::uint32_t(q), f);
                }
                report.advance(1);
            }
        });
        report.finish();
        for (std::size_t k = 0; k < fresh.size(); ++k) {
            const std::size_t e = fresh[k];
            tree_.rowBegin[e] = poolCol_.size();
            for (const auto& [q, f] : rows[k]) {
                poolCol_.push_back(q);
                poolVal_.push_back(f);
            }
            tree_.rowEnd[e] = poolCol_.size();
            res_.formFactors += evaluated[k];
        }
    }

    /// Patch-to-patch factors: area-weighted averages of the element rows.
    FormFactorMatrix patchMatrix() const {
        std::vector<std::vector<std::size_t>> leavesOf(np_);
        for (std::size_t e : leaves_) leavesOf[tree_.coarse[e]].push_back(e);
        FormFactorMatrix fp;
        fp.n = np_;
        std::vector<Row> patchRows(np_);
        tbb::enumerable_thread_specific<std::vector<double>> scratch(
            [n = np_] { return std::vector<double>(n, 0.0); });
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, np_), [&](const auto& r) {
            std::vector<double>& acc = scratch.local();
            for (std::size_t p = r.begin(); p != r.end(); ++p) {
                double ap = 0.0;
                for (std::size_t e : leavesOf[p]) ap += tree_.area[e];
                for (std::size_t e : leavesOf[p])
                    for (std::uint64_t k = tree_.rowBegin[e]; k < tree_.rowEnd[e]; ++k)
                        acc[poolCol_[k]] += tree_.area[e] / ap * poolVal_[k];
                for (std::size_t q = 0; q < np_; ++q)
                    if (acc[q] != 0.0) {
                        patchRows[p].emplace_back(std::uint32_t(q), acc[q]);
                        acc[q] = 0.0;
                    }
            }
        });
        fp.rowOffset.assign(np_ + 1, 0);
        for (std::size_t p = 0; p < np_; ++p) {
            fp.rowOffset[p + 1] = fp.rowOffset[p] + patchRows[p].size();
            for (const auto& [q, f] : patchRows[p]) {
                fp.column.push_back(q);
                fp.value.push_back(f);
            }
        }
        return fp;
    }

    /// Patch system by Gauss-Seidel, warm-started from the previous pass.
    void solvePatches(const FormFactorMatrix& fp) {
        SolverOptions gs;
        gs.tolerance = opts_.tolerance;
        gs.maxIterations = opts_.maxIterations;
        SolveResult patchSolve = solveGaussSeidel(fp, patchSys_, gs, patchB_);
        patchB_ = std::move(patchSolve.radiosity);
        res_.history.insert(res_.history.end(), patchSolve.history.begin(),
                            patchSolve.history.end());
        res_.iterations += patchSolve.iterations;
        res_.residual = patchSolve.residual;
    }

    /// Element radiosities gathered from the patches.
    void gatherElements() {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, leaves_.size(), 256), [&](const auto& rg) {
                for (std::size_t k = rg.begin(); k != rg.end(); ++k) {
                    const std::size_t e = leaves_[k];
                    Color h(0.0);
                    for (std::uint64_t m = tree_.rowBegin[e]; m < tree_.rowEnd[e]; ++m)
                        h += poolVal_[m] * patchB_[poolCol_[m]];
                    tree_.radiosity[e] = emissionOf(e) + reflectanceOf(e) * h;
                }
            });
    }

    /// Per element, the largest luminance difference to a leaf that touches
    /// it on the same scene patch.
    std::vector<double> neighbourDifferences() const {
        std::vector<double> diff(tree_.size(), 0.0);
        std::vector<std::vector<std::size_t>> onPatch(scene_.patches.size());
        for (std::size_t e : leaves_) onPatch[patches_.patch[tree_.coarse[e]]].push_back(e);
        std::vector<Vec2> lo(tree_.size()), hi(tree_.size());
        const double eps = 1e-7 * diameter_;
        for (std::size_t s = 0; s < onPatch.size(); ++s) {
            auto& list = onPatch[s];
            const Frame& fr = scene_.patches[s].frame;
            for (std::size_t e : list) {
                lo[e] = Vec2(kInf);
                hi[e] = Vec2(-kInf);
                for (const Vec3& v : tree_.polygon(e)) {
                    const Vec2 q = fr.toLocal(v);
                    lo[e] = glm::min(lo[e], q);
                    hi[e] = glm::max(hi[e], q);
                }
            }
            std::sort(list.begin(), list.end(), [&](std::size_t a, std::size_t b) {
                return lo[a].x < lo[b].x || (lo[a].x == lo[b].x && a < b);
            });
            for (std::size_t ia = 0; ia < list.size(); ++ia) {
                const std::size_t a = list[ia];
                for (std::size_t ib = ia + 1; ib < list.size(); ++ib) {
                    const std::size_t b = list[ib];
                    if (lo[b].x > hi[a].x + eps) break;
                    if (lo[b].y > hi[a].y + eps || lo[a].y > hi[b].y + eps) continue;
                    const double d =
                        std::abs(luminance(tree_.radiosity[a]) - luminance(tree_.radiosity[b]));
                    diff[a] = std::max(diff[a], d);
                    diff[b] = std::max(diff[b], d);
                }
            }
        }
        return diff;
    }

    /// Subdivision criterion: split the leaves whose luminance differs from
    /// a neighbour's by more than the threshold times the mean luminance,
    /// largest difference first, within the element budget. False when
    /// nothing was split (converged).
    bool subdivide() {
        double areaSum = 0.0, lumSum = 0.0;
        for (std::size_t e : leaves_) {
            areaSum += tree_.area[e];
            lumSum += tree_.area[e] * luminance(tree_.radiosity[e]);
        }
        const double ref = areaSum > 0.0 ? lumSum / areaSum : 0.0;
        if (ref <= 0.0) return false;
        const std::vector<double> diff = neighbourDifferences();
        std::vector<std::size_t> candidates;
        const double minEdge = opts_.minEdgeRelative * diameter_;
        for (std::size_t e : leaves_)
            if (diff[e] > opts_.threshold * ref && tree_.level[e] < opts_.maxLevels &&
                tree_.longestEdge(e) > minEdge)
                candidates.push_back(e);
        if (candidates.empty()) return false;
        std::sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) {
            return diff[a] > diff[b] || (diff[a] == diff[b] && a < b);
        });
        std::size_t count = leaves_.size(), splits = 0;
        for (std::size_t e : candidates) {
            if (count + 3 > opts_.maxElements) {
                res_.budgetReached = true;
                break;
            }
            tree_.split(e);
            count += 3;
            ++splits;
        }
        return splits > 0;
    }

    const Scene& scene_;
    const Visibility& vis_;
    const AdaptiveOptions& opts_;
    const ProgressCallback& progress_;
    const double diameter_;
    const UniformMesh coarseMesh_;  ///< the patches of the substructuring
    const ElementSet patches_;
    const std::size_t np_;
    RadiositySystem patchSys_;
    SubstructureElements tree_;
    std::vector<std::uint32_t> poolCol_;  ///< element-to-patch rows, flat
    std::vector<double> poolVal_;
    std::vector<Color> patchB_;
    AdaptiveResult res_;
    std::uint64_t rays0_ = 0;
    double tol_ = 0.0;
    std::vector<std::size_t> leaves_;
};

}  // namespace

AdaptiveResult solveSubstructured(const Scene& scene, const Visibility& vis,
                                  const AdaptiveOptions& opts, const PassCallback& onPass,
                                  const ProgressCallback& progress) {
    if (opts.quadratureOrder < 1) throw Error("quadrature order must be at least 1");
    if (opts.shadowRays < 0) throw Error("shadow rays per pair must not be negative");
    if (opts.initialLevels < 0 || opts.maxLevels < opts.initialLevels)
        throw Error("adaptive subdivision needs 0 <= initial levels <= max levels");
    const auto t0 = std::chrono::steady_clock::now();
    AdaptiveResult res = Substructuring(scene, vis, opts, progress).run(onPass);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace hrad::solvers
