#include <hrad/core/error.h>
#include <hrad/core/image.h>
#include <hrad/evaluation/image_error.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

using namespace hrad;
using namespace hrad::evaluation;

namespace {

Image constantImage(int w, int h, Color c) {
    Image img(w, h);
    for (Color& p : img.pixels) p = c;
    return img;
}

}  // namespace

TEST(ImageError, OnePixelOff) {
    // Reference 2 everywhere, one pixel of four at 3: sum d^2 = 3 over the
    // channels, sum r^2 = 48, so relative RMSE = sqrt(3/48) = 1/4 and
    // RMSE = sqrt(3/12) = 1/2.
    const Image ref = constantImage(2, 2, Color(2.0));
    Image img = ref;
    img.at(1, 0) = Color(3.0);
    const ImageError e = imageError(img, ref);
    EXPECT_NEAR(e.relativeRmse, 0.25, 1e-15);
    EXPECT_NEAR(e.rmse, 0.5, 1e-15);
    EXPECT_NEAR(e.norms.luminance.l2, 0.25, 1e-12);  // a grey error is the same in luminance
    EXPECT_NEAR(e.norms.channel[0].max, 0.5, 1e-15);
    EXPECT_EQ(e.width, 2);
    EXPECT_EQ(e.norms.count, 4u);
}

TEST(ImageError, ChannelsAreSeparate) {
    // Only red differs, by 1 on one pixel of four with reference 1.
    const Image ref = constantImage(4, 1, Color(1.0));
    Image img = ref;
    img.at(2, 0).x = 2.0;
    const ImageError e = imageError(img, ref);
    EXPECT_NEAR(e.norms.channel[0].l2, 0.5, 1e-15);  // sqrt(1/4)
    EXPECT_EQ(e.norms.channel[1].l2, 0.0);
    EXPECT_EQ(e.norms.channel[2].l1, 0.0);
    EXPECT_NEAR(e.relativeRmse, std::sqrt(1.0 / 12.0), 1e-15);
    EXPECT_EQ(imageError(ref, ref).relativeRmse, 0.0);
}

TEST(ImageError, SizeMismatchAndNonFiniteAreErrors) {
    EXPECT_THROW(imageError(constantImage(2, 3, Color(1.0)), constantImage(3, 2, Color(1.0))),
                 Error);
    Image bad = constantImage(2, 2, Color(1.0));
    bad.at(0, 1).y = std::nan("");
    EXPECT_THROW(imageError(bad, constantImage(2, 2, Color(1.0))), Error);
}

TEST(ImageError, ExrAndPfmRoundTrip) {
    // Values exact in half precision; a non-square image catches transposed rows.
    Image img(3, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) img.at(x, y) = Color(x + 0.5, y + 0.25, 4.0 * x + y);
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("hrad-image-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    writeExr(dir / "a.exr", img);
    writePfm(dir / "a.pfm", img);
    for (const char* name : {"a.exr", "a.pfm"}) {
        const Image back = readImage(dir / name);
        ASSERT_EQ(back.width, 3) << name;
        ASSERT_EQ(back.height, 2) << name;
        for (std::size_t i = 0; i < img.pixels.size(); ++i)
            EXPECT_EQ(back.pixels[i], img.pixels[i]) << name << " pixel " << i;
    }
    EXPECT_THROW(readImage(dir / "a.png"), Error);
    EXPECT_THROW(readImage(dir / "missing.exr"), Error);
    std::filesystem::remove_all(dir);
}
