// The only translation unit that talks to Embree.
#include <hrad/core/error.h>
#include <hrad/core/two_sided.h>
#include <hrad/core/visibility.h>

#include <embree3/rtcore.h>

#include <cstdio>
#include <vector>

namespace hrad {

namespace {

/// Intersection context extended with the patches each ray must ignore: its
/// own source and receiver (Embree passes the context to the filter), as
/// surfaces: the two sides of a two-sided surface are one triangle set, of
/// the front patch's id, so a ray never meets its own point's other side.
struct IgnoreContext {
    RTCIntersectContext base;
    const int* triPatch;
    const int* ignore;  ///< two patch ids per ray, indexed by ray id
};

void ignoreFilter(const RTCFilterFunctionNArguments* args) {
    const auto* ctx = reinterpret_cast<const IgnoreContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        const unsigned id = RTCRayN_id(args->ray, args->N, i);
        const int patch = ctx->triPatch[prim];
        if (patch == ctx->ignore[2 * id] || patch == ctx->ignore[2 * id + 1]) args->valid[i] = 0;
    }
}

void embreeError(void*, RTCError code, const char* str) {
    // Never throw through Embree's C frames: report here, check the device after.
    std::fprintf(stderr, "hrad: Embree error %d: %s\n", int(code), str ? str : "");
}

}  // namespace

struct Visibility::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<int> triPatch;  ///< per triangle: its patch (the front of a two-sided pair)
    std::vector<int> surface;   ///< per patch: surfaceOf(), the patch its triangles carry
    int surfaceOf(int p) const { return p >= 0 ? surface[p] : p; }
    // Embree works in single precision, whose products overflow near 1e19
    // and underflow near 1e-19: every point is handed to it as
    // (p - centre) * scale, which maps the scene into the unit ball whatever
    // its units. The scale is 1 / radius, not the nearest power of two: a
    // scene in any unit then maps onto the same unit-ball scene up to double
    // rounding (1e-16), far below float's, so Embree sees the same floats and
    // a ray that grazes a silhouette edge (as rays from elements bounded by
    // discontinuities do) falls on the same side at every scale. Such
    // coordinates are not exact in float, so the scene is built robust
    // (RTC_SCENE_FLAG_ROBUST): a ray through a shared edge or corner still
    // hits one of its triangles.
    Vec3 centre{0.0};
    double scale = 1.0;
    Vec3 toUnit(Vec3 p) const { return (p - centre) * scale; }
};

namespace {

/// Farthest ray origin, in scene radii from the scene's centre, whose ray
/// still lands within 1e-8 radii after it is moved to the scene in double.
constexpr double kMaxOriginRadii = 1e8;

/// Refuse a ray Embree cannot trace (its ray.valid() check aborts the
/// process on non-finite values) or cannot resolve (an origin so far away
/// that double rounding moves the ray by more than the ray offset).
void checkRay(const Vec3& org, const Vec3& dir, double tnear, double tfar) {
    const bool finite = std::isfinite(org.x) && std::isfinite(org.y) && std::isfinite(org.z) &&
                        std::isfinite(dir.x) && std::isfinite(dir.y) && std::isfinite(dir.z) &&
                        glm::length(dir) > 0.0 && !std::isnan(tnear) && !std::isnan(tfar);
    if (!finite)
        throw Error(
            fmt::format("a ray with origin ({:g}, {:g}, {:g}) and direction ({:g}, {:g}, "
                        "{:g}) (scene radii from the scene's centre) is not finite",
                        org.x, org.y, org.z, dir.x, dir.y, dir.z));
    const double far = std::max({std::abs(org.x), std::abs(org.y), std::abs(org.z)});
    if (far > kMaxOriginRadii)
        throw Error(
            fmt::format("a ray starts {:.3g} scene radii from the scene's centre: beyond "
                        "{:g}, rays cannot resolve the scene",
                        far, kMaxOriginRadii));
}

}  // namespace

Visibility::Visibility(const Scene& scene) : impl_(std::make_unique<Impl>()), scene_(scene) {
    epsilon_ = 1e-6 * std::max(scene.diameter(), 1e-300);
    {
        const Bounds3 b = scene.bounds();
        const double r = 0.5 * b.diagonal();
        if (scene.patches.size() && std::isfinite(r) && r > 0) {
            impl_->centre = b.center();
            impl_->scale = 1.0 / r;
        }
    }
    impl_->device = rtcNewDevice("threads=0");
    if (!impl_->device) throw Error("could not create the Embree device");
    rtcSetDeviceErrorFunction(impl_->device, embreeError, nullptr);
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION | RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

    // Patches are convex: a fan of triangles each, in the unit-ball frame;
    // the back of a two-sided surface shares its front's triangles.
    impl_->surface.resize(scene.patches.size());
    for (std::size_t pi = 0; pi < scene.patches.size(); ++pi)
        impl_->surface[pi] = hrad::surfaceOf(scene, int(pi));
    std::size_t nv = 0, nt = 0;
    for (const Patch& p : scene.patches) {
        if (p.back) continue;
        nv += p.vertices.size();
        nt += p.vertices.size() - 2;
    }
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           std::max<size_t>(nv, 1)));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), std::max<size_t>(nt, 1)));
    impl_->triPatch.reserve(nt);
    unsigned base = 0;
    std::size_t t = 0;
    for (std::size_t pi = 0; pi < scene.patches.size(); ++pi) {
        const Patch& p = scene.patches[pi];
        if (p.back) continue;
        for (std::size_t k = 0; k < p.vertices.size(); ++k) {
            const Vec3 u = impl_->toUnit(p.vertices[k]);
            vb[3 * (base + k) + 0] = float(u.x);
            vb[3 * (base + k) + 1] = float(u.y);
            vb[3 * (base + k) + 2] = float(u.z);
        }
        for (std::size_t k = 1; k + 1 < p.vertices.size(); ++k, ++t) {
            ib[3 * t + 0] = base;
            ib[3 * t + 1] = base + unsigned(k);
            ib[3 * t + 2] = base + unsigned(k + 1);
            impl_->triPatch.push_back(int(pi));
        }
        base += unsigned(p.vertices.size());
    }
    if (nt == 0) {  // an empty scene still gets a valid (degenerate) geometry
        vb[0] = vb[1] = vb[2] = 0.f;
        ib[0] = ib[1] = ib[2] = 0;
        impl_->triPatch.push_back(-2);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(impl_->scene);
    if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
        throw Error("Embree could not build the visibility scene");
}

Visibility::~Visibility() {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    if (impl_->device) rtcReleaseDevice(impl_->device);
}

namespace {

/// A segment query as an Embree ray in the unit-ball frame: unit direction,
/// tnear and tfar in those units, both ends moved inwards by `eps` (scene
/// units).
inline void setupSegment(RTCRay& r, Vec3 centre, double scale, const SegmentQuery& q, double eps,
                         unsigned id) {
    const Vec3 from = (q.from - centre) * scale;
    const Vec3 d = (q.to - centre) * scale - from;
    const double len = glm::length(d);
    const Vec3 dir = len > 0 ? d / len : Vec3(0, 0, 1);
    const double e = eps * scale;
    checkRay(from, dir, e, len - e);
    r.org_x = float(from.x);
    r.org_y = float(from.y);
    r.org_z = float(from.z);
    r.dir_x = float(dir.x);
    r.dir_y = float(dir.y);
    r.dir_z = float(dir.z);
    r.tnear = float(e);
    r.tfar = float(std::max(len - e, e));
    r.time = 0.f;
    r.mask = 0xFFFFFFFFu;
    r.id = id;
    r.flags = 0;
}

}  // namespace

bool Visibility::occluded(const SegmentQuery& q) const {
    std::uint8_t b = 0;
    occluded(std::span<const SegmentQuery>(&q, 1), std::span<std::uint8_t>(&b, 1));
    return b != 0;
}

void Visibility::occluded(std::span<const SegmentQuery> queries,
                          std::span<std::uint8_t> blocked) const {
    HRAD_ASSERT(blocked.size() >= queries.size());
    constexpr std::size_t kChunk = 256;
    RTCRay rays[kChunk];
    int ignore[2 * kChunk];
    bool degenerate[kChunk];
    for (std::size_t start = 0; start < queries.size(); start += kChunk) {
        const std::size_t m = std::min(kChunk, queries.size() - start);
        for (std::size_t i = 0; i < m; ++i) {
            const SegmentQuery& q = queries[start + i];
            setupSegment(rays[i], impl_->centre, impl_->scale, q, epsilon_, unsigned(i));
            // Shorter than both offsets together: nothing can lie between.
            degenerate[i] = glm::length(q.to - q.from) <= 2 * epsilon_;
            if (degenerate[i]) rays[i].tnear = rays[i].tfar = 0.5f;
            ignore[2 * i] = impl_->surfaceOf(q.fromPatch);
            ignore[2 * i + 1] = impl_->surfaceOf(q.toPatch);
        }
        IgnoreContext ctx;
        rtcInitIntersectContext(&ctx.base);
        ctx.base.filter = ignoreFilter;
        ctx.triPatch = impl_->triPatch.data();
        ctx.ignore = ignore;
        rtcOccluded1M(impl_->scene, &ctx.base, rays, unsigned(m), sizeof(RTCRay));
        for (std::size_t i = 0; i < m; ++i)
            blocked[start + i] = !degenerate[i] && rays[i].tfar < 0.f ? 1 : 0;
    }
    rays_.fetch_add(queries.size(), std::memory_order_relaxed);
}

RayHit Visibility::intersect(Vec3 origin, Vec3 dir, int ignore, double tMax) const {
    // In the unit-ball frame with a unit direction; t converts back by
    // toScene. An origin outside the ball starts where the ray enters it
    // (computed in double), so a distant camera stays within float range.
    const double dirLen = glm::length(dir);
    Vec3 o = impl_->toUnit(origin);
    const Vec3 d = dirLen > 0 ? dir / dirLen : dir;
    checkRay(o, d, 0.0, tMax);
    const double toScene = 1.0 / (impl_->scale * dirLen);
    double tStart = 0.0;
    constexpr double kBall = 2.0;  // the scene lies within radius 1
    if (glm::dot(o, o) > kBall * kBall) {
        const double b = glm::dot(o, d);
        const double disc = b * b - (glm::dot(o, o) - kBall * kBall);
        if (b >= 0 || disc < 0) return RayHit{};  // leaves or misses the ball
        tStart = -b - std::sqrt(disc);
        o += tStart * d;
    }
    const double tFarUnit = tMax / toScene - tStart;
    if (!(tFarUnit > 0)) return RayHit{};
    RTCRayHit rh;
    rh.ray.org_x = float(o.x);
    rh.ray.org_y = float(o.y);
    rh.ray.org_z = float(o.z);
    rh.ray.dir_x = float(d.x);
    rh.ray.dir_y = float(d.y);
    rh.ray.dir_z = float(d.z);
    rh.ray.tnear = 0.f;
    rh.ray.tfar = std::isfinite(tFarUnit) && tFarUnit < 1e30
                      ? float(tFarUnit)
                      : std::numeric_limits<float>::infinity();
    rh.ray.time = 0.f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    const int ignoreSurface = impl_->surfaceOf(ignore);
    int ign[2] = {ignoreSurface, ignoreSurface};
    IgnoreContext ctx;
    rtcInitIntersectContext(&ctx.base);
    ctx.base.filter = ignoreFilter;
    ctx.triPatch = impl_->triPatch.data();
    ctx.ignore = ign;
    rtcIntersect1(impl_->scene, &ctx.base, &rh);
    rays_.fetch_add(1, std::memory_order_relaxed);
    RayHit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.patch = impl_->triPatch[rh.hit.primID];
    if (h.patch < 0) return RayHit{};
    h.t = (tStart + double(rh.ray.tfar)) * toScene;
    // Re-project the hit onto the patch plane in double precision.
    const Patch& p = scene_.patches[h.patch];
    const Vec3 n = p.frame.n;
    const double denom = glm::dot(dir, n);
    if (p.twin >= 0 && denom > 0) h.patch = p.twin;  // the side facing the ray
    if (std::abs(denom) > 0) {
        const double t = glm::dot(p.frame.origin - origin, n) / denom;
        if (std::isfinite(t) && t > 0) h.t = t;
    }
    h.point = origin + h.t * dir;
    return h;
}

}  // namespace hrad
