// Assembly of the uniform mesh's form-factor matrix by quadrature or hemicube.
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/element_geometry.h>
#include <hrad/solvers/form_factor_matrix.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <numeric>

namespace hrad::solvers {

std::string_view toString(FormFactorMethod m) {
    return m == FormFactorMethod::Hemicube ? "hemicube" : "quadrature";
}

FormFactorMethod parseFormFactorMethod(std::string_view name) {
    if (name == "quadrature") return FormFactorMethod::Quadrature;
    if (name == "hemicube") return FormFactorMethod::Hemicube;
    throw Error(fmt::format("unknown form-factor method '{}' (use quadrature or hemicube)", name));
}

nlohmann::json FormFactorOptions::toJson() const {
    return fieldsJson(*this);
}

double FormFactorMatrix::rowSum(std::size_t i) const {
    double s = 0.0;
    for (std::uint64_t k = rowOffset[i]; k < rowOffset[i + 1]; ++k) s += value[k];
    return s;
}

double FormFactorMatrix::at(std::size_t i, std::size_t j) const {
    const auto first = column.begin() + std::ptrdiff_t(rowOffset[i]);
    const auto last = column.begin() + std::ptrdiff_t(rowOffset[i + 1]);
    const auto it = std::lower_bound(first, last, std::uint32_t(j));
    return it != last && *it == j ? value[std::size_t(it - column.begin())] : 0.0;
}

std::size_t csrBytes(std::size_t n, std::size_t nonzeros) {
    return (n + 1) * sizeof(std::uint64_t) + nonzeros * (sizeof(std::uint32_t) + sizeof(double));
}

std::size_t FormFactorMatrix::bytes() const {
    return csrBytes(n, nonzeros());
}

void throwMemoryLimit(std::string_view what, std::size_t elements, std::size_t bytes,
                      std::size_t limit) {
    constexpr double GiB = double(std::size_t(1) << 30);
    throw Error(fmt::format(
        "{} for {} elements needs about {:.2f} GiB, above the memory limit of {:.2f} GiB: use "
        "fewer elements (fewer elements per patch or a larger max edge) or raise --max-memory",
        what, elements, double(bytes) / GiB, double(limit) / GiB));
}

FormFactorMatrix transposed(const FormFactorMatrix& f) {
    FormFactorMatrix t;
    t.n = f.n;
    t.rays = f.rays;
    t.formFactors = f.formFactors;
    t.pairs = f.pairs;
    std::vector<std::uint64_t> count(f.n + 1, 0);
    for (std::uint32_t c : f.column) ++count[c + 1];
    std::partial_sum(count.begin(), count.end(), count.begin());
    t.rowOffset = count;
    t.column.resize(f.nonzeros());
    t.value.resize(f.nonzeros());
    // Rows of f in ascending order, so every row of t comes out sorted.
    for (std::size_t i = 0; i < f.n; ++i)
        for (std::uint64_t k = f.rowOffset[i]; k < f.rowOffset[i + 1]; ++k) {
            const std::uint64_t dst = count[f.column[k]]++;
            t.column[dst] = std::uint32_t(i);
            t.value[dst] = f.value[k];
        }
    return t;
}

namespace {

using Clock = std::chrono::steady_clock;

std::size_t usableBytes(const FormFactorOptions& opts) {
    return opts.memoryLimit > opts.reservedBytes ? opts.memoryLimit - opts.reservedBytes : 0;
}

// Peak storage of the quadrature assembly for `pairs` candidate pairs: the
// upper-triangle pair list (column, F_ij, F_ji) and the final CSR, which
// holds at most two entries per pair.
std::size_t quadratureBytes(std::size_t n, std::size_t pairs, int extraCopies) {
    return (n + 1) * sizeof(std::uint64_t) + pairs * (sizeof(std::uint32_t) + 2 * sizeof(double)) +
           std::size_t(1 + extraCopies) * csrBytes(n, 2 * pairs);
}

// A lower bound on the candidate pairs from patch pairs that face each other
// wholly (every vertex strictly in front of the other's plane): all their
// element pairs pass the culling. Lets a hopeless request fail at once,
// without the O(n^2) count.
std::size_t lowerBoundPairs(const Scene& scene, const UniformMesh& mesh, double tol) {
    const std::size_t np = scene.patches.size();
    std::vector<std::size_t> count(np, 0);
    for (int p : mesh.patch) ++count[std::size_t(p)];
    auto wholly = [&](const Patch& a, const Patch& b) {
        for (const Vec3& v : b.vertices)
            if (a.frame.height(v) <= tol) return false;
        return true;
    };
    std::size_t pairs = 0;
    for (std::size_t p = 0; p < np; ++p)
        for (std::size_t q = p + 1; q < np; ++q)
            if (wholly(scene.patches[p], scene.patches[q]) &&
                wholly(scene.patches[q], scene.patches[p]))
                pairs += count[p] * count[q];
    return pairs;
}

FormFactorMatrix assembleQuadrature(const Scene& scene, const Visibility& vis,
                                    const UniformMesh& mesh, const FormFactorOptions& opts,
                                    const ProgressCallback& progress) {
    const ElementSet el = elementSet(scene, mesh);
    const std::size_t n = el.size();
    const std::size_t limit = usableBytes(opts);
    {
        const std::size_t lower = lowerBoundPairs(scene, mesh, el.planeTolerance);
        if (quadratureBytes(n, lower, opts.extraCopies) > limit)
            throwMemoryLimit("the form-factor matrix", n,
                             quadratureBytes(n, lower, opts.extraCopies) + opts.reservedBytes,
                             opts.memoryLimit);
    }

    // Upper triangle of the candidate pairs (i < j facing each other), by rows.
    std::vector<std::uint64_t> upOffset(n + 1, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            std::uint64_t c = 0;
            for (std::size_t j = i + 1; j < n; ++j) c += mayInteract(el, i, j);
            upOffset[i + 1] = c;
        }
    });
    std::partial_sum(upOffset.begin(), upOffset.end(), upOffset.begin());
    const std::size_t pairs = upOffset[n];
    if (quadratureBytes(n, pairs, opts.extraCopies) > limit)
        throwMemoryLimit("the form-factor matrix", n,
                         quadratureBytes(n, pairs, opts.extraCopies) + opts.reservedBytes,
                         opts.memoryLimit);

    std::vector<std::uint32_t> upCol(pairs);
    std::vector<double> upFij(pairs), upFji(pairs);
    ProgressReporter report(progress, "form factors", pairs, "pairs");
    const std::uint64_t rays0 = vis.raysCast();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            std::uint64_t k = upOffset[i];
            const auto pi = el.polygon(i);
            for (std::size_t j = i + 1; j < n; ++j) {
                if (!mayInteract(el, i, j)) continue;
                const auto pj = el.polygon(j);
                const double fij = polygonFormFactor(pi, el.normal[i], pj, opts.quadratureOrder,
                                                     opts.quadratureTolerance);
                const double fji = polygonFormFactor(pj, el.normal[j], pi, opts.quadratureOrder,
                                                     opts.quadratureTolerance);
                double v = 1.0;
                if (opts.shadowRays > 0 && (fij > 0.0 || fji > 0.0))
                    v = weightedVisibleFraction(vis, pi, el.normal[i], el.patch[i], pj,
                                                el.normal[j], el.patch[j], opts.shadowRays,
                                                hashSeed(i, j));
                upCol[k] = std::uint32_t(j);
                upFij[k] = fij * v;
                upFji[k] = fji * v;
                ++k;
            }
            report.advance(upOffset[i + 1] - upOffset[i]);
        }
    });
    report.finish();

    // Full rows: row r holds (i, F_ri) for i < r (the lower part, from the
    // pair lists of earlier rows) and then (j, F_rj) for j > r; zeros dropped.
    FormFactorMatrix f;
    f.n = n;
    f.pairs = pairs;
    f.formFactors = 2 * pairs;
    f.rays = vis.raysCast() - rays0;
    std::vector<std::uint64_t> count(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint64_t k = upOffset[i]; k < upOffset[i + 1]; ++k) {
            count[i + 1] += upFij[k] != 0.0;
            count[upCol[k] + 1] += upFji[k] != 0.0;
        }
    std::partial_sum(count.begin(), count.end(), count.begin());
    f.rowOffset = count;
    f.column.resize(count[n]);
    f.value.resize(count[n]);
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint64_t k = upOffset[i]; k < upOffset[i + 1]; ++k) {
            if (upFij[k] != 0.0) {
                f.column[count[i]] = upCol[k];
                f.value[count[i]++] = upFij[k];
            }
            if (upFji[k] != 0.0) {
                const std::size_t j = upCol[k];
                f.column[count[j]] = std::uint32_t(i);
                f.value[count[j]++] = upFji[k];
            }
        }
    return f;
}

FormFactorMatrix assembleHemicube(const Scene& scene, const Visibility& vis,
                                  const UniformMesh& mesh, const FormFactorOptions& opts,
                                  const ProgressCallback& progress) {
    const std::size_t n = mesh.size();
    const Hemicube hc(opts.hemicubeResolution);
    // Row lists and the final CSR, each with at most min(n, pixels) entries per row.
    const std::size_t perRow = std::min(n, hc.pixels().size());
    const std::size_t bytes = std::size_t(2 + opts.extraCopies) * csrBytes(n, n * perRow);
    if (bytes > usableBytes(opts))
        throwMemoryLimit("the hemicube form-factor matrix", n, bytes + opts.reservedBytes,
                         opts.memoryLimit);

    struct Scratch {
        std::vector<double> acc;
        std::vector<std::uint32_t> touched;
    };
    tbb::enumerable_thread_specific<Scratch> scratch([n] {
        return Scratch{std::vector<double>(n, 0.0), {}};
    });
    std::vector<std::vector<std::pair<std::uint32_t, double>>> rows(n);
    ProgressReporter report(progress, "form factors (hemicubes)", n, "elements");
    const std::uint64_t rays0 = vis.raysCast();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const auto& r) {
        Scratch& s = scratch.local();
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            // The pixel loop of Hemicube::cast, oriented by the patch's own
            // frame: the pixel grid follows the element's edges, and no frame
            // is derived from the normal alone inside a TBB task (where Embree
            // leaves flush-to-zero on, which breaks Frame::fromNormal's
            // denormal threshold when no hint is given).
            const int p = mesh.patch[i];
            const Frame& fr = scene.patches[p].frame;
            const Vec3 origin = mesh.centroid[i] + fr.n * vis.epsilon();
            for (const Hemicube::Pixel& px : hc.pixels()) {
                const Vec3 d = px.dir.x * fr.u + px.dir.y * fr.v + px.dir.z * fr.n;
                const RayHit h = vis.intersect(origin, d, p);
                if (h.patch < 0) continue;
                const int j = mesh.locate(scene, h.patch, h.point);
                if (j < 0 || std::size_t(j) == i) continue;
                if (s.acc[j] == 0.0) s.touched.push_back(std::uint32_t(j));
                s.acc[j] += px.dff;
            }
            std::sort(s.touched.begin(), s.touched.end());
            auto& row = rows[i];
            row.reserve(s.touched.size());
            for (std::uint32_t j : s.touched) {
                row.emplace_back(j, s.acc[j]);
                s.acc[j] = 0.0;
            }
            s.touched.clear();
            report.advance(1);
        }
    });
    report.finish();

    FormFactorMatrix f;
    f.n = n;
    f.formFactors = n;
    f.rays = vis.raysCast() - rays0;
    f.rowOffset.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) f.rowOffset[i + 1] = f.rowOffset[i] + rows[i].size();
    f.column.reserve(f.rowOffset[n]);
    f.value.reserve(f.rowOffset[n]);
    for (auto& row : rows) {
        for (const auto& [j, v] : row) {
            f.column.push_back(j);
            f.value.push_back(v);
        }
        std::vector<std::pair<std::uint32_t, double>>().swap(row);
    }
    f.pairs = f.nonzeros();
    return f;
}

}  // namespace

FormFactorMatrix assembleFormFactors(const Scene& scene, const Visibility& vis,
                                     const UniformMesh& mesh, const FormFactorOptions& opts,
                                     const ProgressCallback& progress) {
    if (opts.quadratureOrder < 1) throw Error("quadrature order must be at least 1");
    if (!(opts.quadratureTolerance > 0.0)) throw Error("quadrature tolerance must be positive");
    if (opts.shadowRays < 0) throw Error("shadow rays per pair must not be negative");
    if (opts.hemicubeResolution < 2) throw Error("hemicube resolution must be at least 2");
    if (mesh.size() >= std::size_t(std::numeric_limits<std::uint32_t>::max()))
        throw Error(
            fmt::format("{} elements are too many for 32-bit element indices", mesh.size()));
    const auto t0 = Clock::now();
    FormFactorMatrix f = opts.method == FormFactorMethod::Hemicube
                             ? assembleHemicube(scene, vis, mesh, opts, progress)
                             : assembleQuadrature(scene, vis, mesh, opts, progress);
    f.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return f;
}

}  // namespace hrad::solvers
