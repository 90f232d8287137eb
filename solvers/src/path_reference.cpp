#include <hrad/core/error.h>
#include <hrad/core/sampling.h>
#include <hrad/solvers/path_reference.h>

#include <tbb/parallel_for.h>

namespace hrad::solvers {

int findPatch(const Scene& scene, Vec3 position, Vec3 normal) {
    const double tol = 1e-6 * scene.diameter();
    int best = -1;
    double bestDist = kInf;
    for (std::size_t i = 0; i < scene.patches.size(); ++i) {
        const Patch& p = scene.patches[i];
        if (glm::dot(p.frame.n, normal) < 0.5) continue;
        const double h = std::abs(p.frame.height(position));
        if (h > tol || h >= bestDist) continue;
        if (!pointInConvex2d(p.local, p.frame.toLocal(position), tol)) continue;
        best = int(i);
        bestDist = h;
    }
    return best;
}

namespace {

/// Emitters sampled in proportion to their power (luminance of E * A).
struct EmitterSampler {
    std::vector<int> patches;
    std::vector<double> cdf;
    std::vector<PolygonSampler> samplers;
    std::vector<double> patchPick;  ///< per scene patch: probability of being picked

    explicit EmitterSampler(const Scene& s) : patchPick(s.patches.size(), 0.0) {
        double acc = 0;
        for (std::size_t i = 0; i < s.patches.size(); ++i) {
            const double w = luminance(s.exitance(int(i))) * s.patches[i].area;
            if (w <= 0) continue;
            acc += w;
            patches.push_back(int(i));
            cdf.push_back(acc);
            samplers.emplace_back(s.patches[i].vertices);
        }
        for (double& c : cdf) c /= acc;
        for (std::size_t k = 0; k < patches.size(); ++k)
            patchPick[patches[k]] = cdf[k] - (k ? cdf[k - 1] : 0.0);
    }
    /// Solid-angle density of reaching a point of `patch` at distance^2 r2 and
    /// cosine cy by emitter sampling.
    double pdfSolidAngle(const Scene& s, int patch, double r2, double cy) const {
        const double pick = patchPick[patch];
        return pick > 0 && cy > 0 ? pick / s.patches[patch].area * r2 / cy : 0.0;
    }
    bool empty() const { return patches.empty(); }
    /// Index into `patches` and its probability.
    std::pair<std::size_t, double> pick(double u) const {
        std::size_t k = std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin();
        k = std::min(k, cdf.size() - 1);
        return {k, cdf[k] - (k ? cdf[k - 1] : 0.0)};
    }
};

Vec3 cosineDirection(const Frame& f, double u1, double u2) {
    const double r = std::sqrt(u1), phi = 2 * kPi * u2;
    const double x = r * std::cos(phi), y = r * std::sin(phi), z = std::sqrt(std::max(0.0, 1 - u1));
    return x * f.u + y * f.v + z * f.n;
}

/// Irradiance H at x (normal n, on patch `patch`) from one path: direct light
/// by next-event estimation, indirect by a cosine-sampled bounce whose hit
/// contributes its reflected radiosity (emission excluded, already counted).
Color irradianceSample(const Scene& s, const Visibility& vis, const EmitterSampler& em, Vec3 x,
                       Vec3 n, int patch, const PathReferenceOptions& o, Rng& rng) {
    Color H(0.0), throughput(1.0);
    for (int depth = 0;; ++depth) {
        // Next-event estimation: irradiance from a point on an emitter.
        Color direct(0.0);
        for (int k = 0; k < o.lightSamples; ++k) {
            const auto [e, pdfPick] = em.pick(rng.uniform());
            const int lp = em.patches[e];
            const Vec3 y = em.samplers[e].sample(rng.uniform(), rng.uniform());
            const Vec3 d = y - x;
            const double r2 = glm::dot(d, d);
            if (r2 <= 0) continue;
            const Vec3 w = d / std::sqrt(r2);
            const double cx = glm::dot(n, w);
            const Material& lm = s.material(s.patches[lp]);
            double cy = -glm::dot(s.patches[lp].frame.n, w);
            if (lm.twoSided) cy = std::abs(cy);
            if (cx <= 0 || cy <= 0 || lp == patch) continue;
            if (vis.occluded({x, y, patch, lp})) continue;
            // Radiance Le over solid angle: Le cos_x / p_light, weighted against
            // cosine sampling by the power heuristic (Veach and Guibas 1995).
            const double pl = pdfPick / em.samplers[e].area() * r2 / cy;
            const double pb = cx * kInvPi;
            const double nl = double(o.lightSamples) * pl;
            direct += lm.emission * (cx / pl) * (nl * nl / (nl * nl + pb * pb));
        }
        H += throughput * direct / double(o.lightSamples);

        // Bounce.
        const Frame f = Frame::fromNormal(x, n);
        const Vec3 w = cosineDirection(f, rng.uniform(), rng.uniform());
        const RayHit h = vis.intersect(x + n * vis.epsilon(), w, patch);
        if (h.patch < 0) break;
        const Patch& hp = s.patches[h.patch];
        Vec3 hn = hp.frame.n;
        const Material& hm = s.material(hp);
        if (glm::dot(hn, w) > 0) {
            if (!hm.twoSided) break;  // the back of a one-sided surface reflects nothing
            hn = -hn;
        }
        if (hm.isEmitter()) {
            // Emission reached by the cosine-sampled direction: irradiance pi * Le,
            // with the power-heuristic weight of this strategy.
            const double r2 = glm::dot(h.point - x, h.point - x);
            const double cy = -glm::dot(hn, w) / glm::length(w);
            const double pb = glm::dot(n, w) / glm::length(w) * kInvPi;
            const double pl = em.pdfSolidAngle(s, h.patch, r2, cy) * double(o.lightSamples);
            H += throughput * kPi * hm.emission * (pb * pb / (pb * pb + pl * pl));
        }
        // Cosine sampling: irradiance = pi * E[L]; L at the hit is rho/pi * H(hit).
        throughput *= hm.reflectance;
        if (depth >= o.rouletteDepth) {
            const double q = std::min(0.95, maxComponent(throughput));
            if (q <= 0 || rng.uniform() >= q) break;
            throughput /= q;
        }
        if (maxComponent(throughput) <= 0) break;
        x = h.point;
        n = hn;
        patch = h.patch;
    }
    return H;
}

}  // namespace

std::vector<PointEstimate> pathTraceRadiosity(const Scene& scene, const Visibility& vis,
                                              std::vector<SurfacePoint> points,
                                              const PathReferenceOptions& opts) {
    const EmitterSampler em(scene);
    std::vector<PointEstimate> out(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        SurfacePoint& p = points[i];
        if (p.patch < 0) p.patch = findPatch(scene, p.position, glm::normalize(p.normal));
        if (p.patch < 0)
            throw Error(fmt::format("point {} ({}, {}, {}) lies on no patch of the scene", i + 1,
                                    p.position.x, p.position.y, p.position.z));
    }
    tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
        const SurfacePoint& p = points[i];
        const Patch& patch = scene.patches[p.patch];
        const Color E = scene.exitance(p.patch);
        const Color rho = scene.reflectance(p.patch);
        Rng rng(hashSeed(opts.seed, i));
        Color sum(0.0), sum2(0.0);
        int n = 0;
        if (!em.empty()) {
            while (n < opts.maxPaths) {
                const Color H =
                    irradianceSample(scene, vis, em, p.position, patch.frame.n, p.patch, opts, rng);
                sum += H;
                sum2 += H * H;
                ++n;
                if (n >= opts.minPaths && (n & (n - 1)) == 0) {  // check at powers of two
                    if (opts.targetRelError <= 0) break;
                    const Color mean = sum / double(n);
                    const Color var = glm::max(sum2 / double(n) - mean * mean, Color(0.0));
                    const double se = luminance(rho * glm::sqrt(var / double(n)));
                    const double b = luminance(E + rho * mean);
                    if (b <= 0 || se <= opts.targetRelError * b) break;
                }
            }
        }
        PointEstimate& r = out[i];
        r.paths = n;
        if (n > 0) {
            const Color mean = sum / double(n);
            const Color var = glm::max(sum2 / double(n) - mean * mean, Color(0.0));
            r.radiosity = E + rho * mean;
            r.standardError = rho * glm::sqrt(var / double(std::max(1, n - 1)));
        } else {
            r.radiosity = E;
        }
    });
    return out;
}

std::vector<SurfacePoint> samplePatchPoints(const Scene& scene, int perPatch, std::uint64_t seed) {
    std::vector<SurfacePoint> pts;
    std::vector<Vec3> tmp;
    for (std::size_t i = 0; i < scene.patches.size(); ++i) {
        const Patch& p = scene.patches[i];
        Rng rng(hashSeed(seed, i));
        stratifiedPoints(PolygonSampler(p.vertices), perPatch, rng, tmp);
        for (const Vec3& x : tmp) pts.push_back({x, p.frame.n, int(i)});
    }
    return pts;
}

}  // namespace hrad::solvers
