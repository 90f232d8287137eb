#include <hrad/evaluation/error_metrics.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace hrad;
using namespace hrad::evaluation;

TEST(ErrorMetrics, KnownDifferences) {
    const std::vector<Color> ref{Color(1.0), Color(3.0)};
    const std::vector<Color> val{Color(1.5), Color(3.0)};
    const ErrorReport e = relativeErrors(val, ref);
    EXPECT_NEAR(e.channel[0].l1, 0.5 / 4.0, 1e-15);
    EXPECT_NEAR(e.channel[0].l2, std::sqrt(0.25 / 10.0), 1e-15);
    EXPECT_NEAR(e.channel[0].max, 0.5 / 3.0, 1e-15);
    // A grey error is the same in luminance (its weights sum to 1).
    EXPECT_NEAR(e.luminance.l2, e.channel[1].l2, 1e-12);
    EXPECT_EQ(e.count, 2u);
}

TEST(ErrorMetrics, MeanSignedErrorIsTheBiasWithItsSign) {
    // sum (v - r) / sum |r|: a uniformly dark solution keeps its sign, and
    // errors of both signs cancel where l1 adds them.
    const std::vector<Color> ref{Color(1.0), Color(3.0)};
    const std::vector<Color> dark{Color(0.9), Color(2.7)};
    EXPECT_NEAR(relativeErrors(dark, ref).luminance.meanSigned, -0.1, 1e-12);
    const std::vector<Color> mixed{Color(1.3), Color(2.7)};
    const ErrorReport e = relativeErrors(mixed, ref);
    EXPECT_NEAR(e.channel[0].meanSigned, 0.0, 1e-15);
    EXPECT_NEAR(e.channel[0].l1, 0.15, 1e-15);
    EXPECT_NEAR(e.toJson()["r"]["mean_signed"].get<double>(), 0.0, 1e-15);
    // Weighted like the other norms; undefined (NaN) without a reference.
    const std::vector<double> w{0.0, 1.0};
    EXPECT_NEAR(relativeErrors(mixed, ref, w).luminance.meanSigned, -0.1, 1e-12);
    EXPECT_TRUE(std::isnan(relativeErrors({}, {}).luminance.meanSigned));
}

TEST(ErrorMetrics, WeightsAndExactMatch) {
    const std::vector<Color> ref{Color(1.0), Color(2.0)};
    EXPECT_EQ(relativeErrors(ref, ref).luminance.l2, 0.0);
    const std::vector<Color> val{Color(2.0), Color(2.0)};
    const std::vector<double> w{0.0, 1.0};
    EXPECT_EQ(relativeErrors(val, ref, w).channel[2].l1, 0.0);
}

TEST(ErrorMetrics, UndefinedNormsAreNaNNeverZero) {
    // No points: a norm over nothing is undefined.
    const ErrorReport none = relativeErrors({}, {});
    EXPECT_TRUE(std::isnan(none.luminance.l2));
    EXPECT_FALSE(none.defined());
    EXPECT_TRUE(none.toJson()["luminance"]["l2"].is_null());
    // A zero reference matched exactly: 0/0.
    const std::vector<Color> zero{Color(0.0), Color(0.0)};
    EXPECT_TRUE(std::isnan(relativeErrors(zero, zero).channel[0].l1));
    // NaN in the reference or the values is never a perfect match.
    const std::vector<Color> ref{Color(1.0), Color(std::nan(""))};
    const std::vector<Color> val{Color(1.0), Color(1.0)};
    for (const ErrorReport& e : {relativeErrors(val, ref), relativeErrors(ref, val)}) {
        EXPECT_TRUE(std::isnan(e.channel[1].l1));
        EXPECT_TRUE(std::isnan(e.channel[1].l2));
        EXPECT_TRUE(std::isnan(e.channel[1].max));
        EXPECT_FALSE(e.defined());
    }
    // A defined report stays defined and numeric in JSON.
    const std::vector<Color> r2{Color(1.0), Color(2.0)};
    EXPECT_TRUE(relativeErrors(r2, r2).defined());
    EXPECT_EQ(relativeErrors(r2, r2).toJson()["rgb"]["l2"], 0.0);
}
