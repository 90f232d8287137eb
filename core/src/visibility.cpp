// The only translation unit that talks to Embree.
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>

#include <embree3/rtcore.h>

#include <cstdio>
#include <vector>

namespace hrad {

namespace {

/// Intersection context extended with the patches each ray must ignore: its
/// own source and receiver (Embree passes the context to the filter).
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
    std::vector<int> triPatch;
};

Visibility::Visibility(const Scene& scene) : impl_(std::make_unique<Impl>()), scene_(scene) {
    epsilon_ = 1e-6 * std::max(scene.diameter(), 1e-300);
    impl_->device = rtcNewDevice("threads=0");
    if (!impl_->device) throw Error("could not create the Embree device");
    rtcSetDeviceErrorFunction(impl_->device, embreeError, nullptr);
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

    // Patches are convex: a fan of triangles each. Vertices are stored
    // relative to nothing (Embree is single precision; scenes far from the
    // origin should be centred by the loader's user).
    std::size_t nv = 0, nt = 0;
    for (const Patch& p : scene.patches) {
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
        for (std::size_t k = 0; k < p.vertices.size(); ++k) {
            vb[3 * (base + k) + 0] = float(p.vertices[k].x);
            vb[3 * (base + k) + 1] = float(p.vertices[k].y);
            vb[3 * (base + k) + 2] = float(p.vertices[k].z);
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

inline void setupSegment(RTCRay& r, const SegmentQuery& q, double eps, unsigned id) {
    const Vec3 d = q.to - q.from;
    const double len = glm::length(d);
    r.org_x = float(q.from.x);
    r.org_y = float(q.from.y);
    r.org_z = float(q.from.z);
    r.dir_x = float(d.x);
    r.dir_y = float(d.y);
    r.dir_z = float(d.z);
    const double e = len > 0 ? eps / len : 1.0;
    r.tnear = float(e);
    r.tfar = float(1.0 - e);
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
            setupSegment(rays[i], q, epsilon_, unsigned(i));
            // Shorter than both offsets together: nothing can lie between.
            degenerate[i] = glm::length(q.to - q.from) <= 2 * epsilon_;
            if (degenerate[i]) rays[i].tnear = rays[i].tfar = 0.5f;
            ignore[2 * i] = q.fromPatch;
            ignore[2 * i + 1] = q.toPatch;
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
    RTCRayHit rh;
    rh.ray.org_x = float(origin.x);
    rh.ray.org_y = float(origin.y);
    rh.ray.org_z = float(origin.z);
    rh.ray.dir_x = float(dir.x);
    rh.ray.dir_y = float(dir.y);
    rh.ray.dir_z = float(dir.z);
    rh.ray.tnear = 0.f;
    rh.ray.tfar = std::isfinite(tMax) ? float(tMax) : std::numeric_limits<float>::infinity();
    rh.ray.time = 0.f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    int ign[2] = {ignore, ignore};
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
    h.t = rh.ray.tfar;
    // Re-project the hit onto the patch plane in double precision.
    const Patch& p = scene_.patches[h.patch];
    const Vec3 n = p.frame.n;
    const double denom = glm::dot(dir, n);
    if (std::abs(denom) > 0) {
        const double t = glm::dot(p.frame.origin - origin, n) / denom;
        if (std::isfinite(t) && t > 0) h.t = t;
    }
    h.point = origin + h.t * dir;
    return h;
}

}  // namespace hrad
