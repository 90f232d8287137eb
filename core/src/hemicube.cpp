// The hemicube of Cohen and Greenberg (1985): pixel directions and delta
// form factors. The per-pixel loop is in form_factor_hemicube.inl.
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>

namespace hrad {

Hemicube::Hemicube(int resolution) : res_(resolution) {
    HRAD_ASSERT(resolution >= 2 && resolution % 2 == 0,
                "hemicube resolution must be even and at least 2, got {}", resolution);
    const int half = res_ / 2;
    const double h = 2.0 / res_;  // pixel side on the cube of half-side 1
    const double dA = h * h;
    pixels_.reserve(std::size_t(res_) * res_ + 4 * std::size_t(res_) * half);

    // Top face z = 1: delta F = dA / (pi (x^2 + y^2 + 1)^2) (Cohen and
    // Greenberg 1985, eq. 5), at pixel centres.
    for (int j = 0; j < res_; ++j) {
        const double y = -1.0 + (j + 0.5) * h;
        for (int i = 0; i < res_; ++i) {
            const double x = -1.0 + (i + 0.5) * h;
            const double q = x * x + y * y + 1.0;
            pixels_.push_back({glm::normalize(Vec3(x, y, 1.0)), dA / (kPi * q * q)});
        }
    }
    // Side faces, e.g. x = 1 with (a, z) in [-1, 1] x [0, 1]:
    // delta F = z dA / (pi (a^2 + z^2 + 1)^2) (eq. 6).
    for (int face = 0; face < 4; ++face) {
        for (int j = 0; j < half; ++j) {
            const double z = (j + 0.5) * h;
            for (int i = 0; i < res_; ++i) {
                const double a = -1.0 + (i + 0.5) * h;
                const double q = a * a + z * z + 1.0;
                Vec3 d;
                switch (face) {
                    case 0:
                        d = Vec3(1.0, a, z);
                        break;
                    case 1:
                        d = Vec3(-1.0, -a, z);
                        break;
                    case 2:
                        d = Vec3(-a, 1.0, z);
                        break;
                    default:
                        d = Vec3(a, -1.0, z);
                        break;
                }
                pixels_.push_back({glm::normalize(d), z * dA / (kPi * q * q)});
            }
        }
    }
}

double Hemicube::totalDeltaFormFactor() const {
    double s = 0.0;
    for (const Pixel& p : pixels_) s += p.dff;
    return s;
}

void hemicubePatchFormFactors(const Hemicube& hc, const Visibility& vis, Vec3 p, Vec3 n, int patch,
                              std::span<double> out) {
    HRAD_ASSERT(out.size() >= vis.scene().patches.size(),
                "hemicube output has {} slots for {} patches", out.size(),
                vis.scene().patches.size());
    // A one-sided patch seen from behind still hides what lies beyond it but
    // receives nothing, as in pointPolygonFormFactor.
    const Scene& scene = vis.scene();
    hc.cast(vis, p, n, patch, [&](int hitPatch, Vec3 x, double dff) {
        const Patch& q = scene.patches[hitPatch];
        if (glm::dot(x - p, q.frame.n) < 0.0 || scene.material(q).twoSided) out[hitPatch] += dff;
    });
}

}  // namespace hrad
