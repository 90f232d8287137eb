#include <hrad/core/mgf_color.h>

#include <glm/common.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <array>

namespace hrad {

namespace {

// CIE 1931 2-degree colour-matching functions xbar, ybar, zbar at 10 nm from
// 380 to 780 nm (CIE 15:2004, table T.4).
constexpr int kCmfCount = 41;
constexpr std::array<std::array<double, 3>, kCmfCount> kCmf{{
    {0.001368, 0.000039, 0.006450}, {0.004243, 0.000120, 0.020050}, {0.014310, 0.000396, 0.067850},
    {0.043510, 0.001210, 0.207400}, {0.134380, 0.004000, 0.645600}, {0.283900, 0.011600, 1.385600},
    {0.348280, 0.023000, 1.747060}, {0.336200, 0.038000, 1.772110}, {0.290800, 0.060000, 1.669200},
    {0.195360, 0.090980, 1.287640}, {0.095640, 0.139020, 0.812950}, {0.032010, 0.208020, 0.465180},
    {0.004900, 0.323000, 0.272000}, {0.009300, 0.503000, 0.158200}, {0.063270, 0.710000, 0.078250},
    {0.165500, 0.862000, 0.042160}, {0.290400, 0.954000, 0.020300}, {0.433450, 0.994950, 0.008750},
    {0.594500, 0.995000, 0.003900}, {0.762100, 0.952000, 0.002100}, {0.916300, 0.870000, 0.001650},
    {1.026300, 0.757000, 0.001100}, {1.062200, 0.631000, 0.000800}, {1.002600, 0.503000, 0.000340},
    {0.854450, 0.381000, 0.000190}, {0.642400, 0.265000, 0.000050}, {0.447900, 0.175000, 0.000020},
    {0.283500, 0.107000, 0.000000}, {0.164900, 0.061000, 0.000000}, {0.087400, 0.032000, 0.000000},
    {0.046770, 0.017000, 0.000000}, {0.022700, 0.008210, 0.000000}, {0.011359, 0.004102, 0.000000},
    {0.005790, 0.002091, 0.000000}, {0.002899, 0.001047, 0.000000}, {0.001440, 0.000520, 0.000000},
    {0.000690, 0.000249, 0.000000}, {0.000332, 0.000120, 0.000000}, {0.000166, 0.000060, 0.000000},
    {0.000083, 0.000030, 0.000000}, {0.000042, 0.000015, 0.000000},
}};
constexpr double kCmfMin = 380.0, kCmfStep = 10.0;

Vec3 cmf(double lambda) {
    const double t = (lambda - kCmfMin) / kCmfStep;
    if (t < 0 || t > kCmfCount - 1) return Vec3(0.0);
    const int i = std::min(int(t), kCmfCount - 2);
    const double f = t - i;
    const auto& a = kCmf[i];
    const auto& b = kCmf[i + 1];
    return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
}

/// RGB -> XYZ for the Rec. 709 primaries and white point E: the columns are
/// the primaries' XYZ, scaled so that RGB (1,1,1) is XYZ (1,1,1).
glm::dmat3 rgbToXyzMatrix() {
    const Vec3 r = cieXyToXyz(0.64, 0.33), g = cieXyToXyz(0.30, 0.60), b = cieXyToXyz(0.15, 0.06);
    const glm::dmat3 p(r, g, b);
    const Vec3 s = glm::inverse(p) * Vec3(1.0);
    return glm::dmat3(s.x * r, s.y * g, s.z * b);
}

const glm::dmat3& toXyz() {
    static const glm::dmat3 m = rgbToXyzMatrix();
    return m;
}
const glm::dmat3& toRgb() {
    static const glm::dmat3 m = glm::inverse(toXyz());
    return m;
}

}  // namespace

Vec3 cieXyToXyz(double x, double y) {
    return {x / y, 1.0, (1.0 - x - y) / y};
}

Color xyzToLinearRgb(Vec3 xyz) {
    return toRgb() * xyz;
}

Vec3 linearRgbToXyz(Color rgb) {
    return toXyz() * rgb;
}

Color desaturateIntoGamut(Color rgb, double maxChannel) {
    const double y = std::max(linearRgbToXyz(rgb).y, 0.0);
    const double cap = std::max(maxChannel, y);
    double t = 1;  // the share of the original colour kept
    for (int c = 0; c < 3; ++c) {
        if (rgb[c] < 0) t = std::min(t, y / (y - rgb[c]));
        if (rgb[c] > cap) t = std::min(t, (cap - y) / (rgb[c] - y));
    }
    if (t == 1) return rgb;
    const Color grey(y);
    return glm::clamp(grey + t * (rgb - grey), Color(0.0), Color(cap));
}

Vec3 spectrumToXyz(double lambdaMin, double lambdaMax, std::span<const double> values) {
    const int n = int(values.size());
    const double step = (lambdaMax - lambdaMin) / (n - 1);
    auto value = [&](double lambda) {
        const double t = (lambda - lambdaMin) / step;
        if (t < 0 || t > n - 1) return 0.0;
        const int i = std::min(int(t), n - 2);
        const double f = t - i;
        return values[i] + f * (values[i + 1] - values[i]);
    };
    // 1 nm steps: fine enough for spectra sampled more densely than the
    // colour-matching table.
    Vec3 xyz(0.0);
    for (double lambda = kCmfMin; lambda <= 780.0; lambda += 1.0)
        xyz += value(lambda) * cmf(lambda);
    return xyz;
}

Vec3 blackbodyXyz(double kelvin) {
    constexpr double c2 = 1.4388e-2;  // second radiation constant, m K
    Vec3 xyz(0.0);
    for (double lambda = kCmfMin; lambda <= 780.0; lambda += 1.0) {
        const double l = lambda * 1e-9;
        // Planck's law up to a constant factor, relative to 560 nm so that
        // low temperatures do not underflow.
        const double l0 = 560e-9;
        const double b =
            std::pow(l0 / l, 5) * std::expm1(c2 / (l0 * kelvin)) / std::expm1(c2 / (l * kelvin));
        xyz += b * cmf(lambda);
    }
    return xyz / xyz.y;
}

}  // namespace hrad
