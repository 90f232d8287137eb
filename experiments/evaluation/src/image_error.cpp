#include <hrad/core/error.h>
#include <hrad/evaluation/image_error.h>

#include <cmath>

namespace hrad::evaluation {

ImageError imageError(const Image& image, const Image& reference) {
    if (image.width != reference.width || image.height != reference.height)
        throw Error(fmt::format("image is {} x {}, the reference {} x {}", image.width,
                                image.height, reference.width, reference.height));
    for (const Image* img : {&image, &reference})
        for (const Color& c : img->pixels)
            if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
                throw Error(fmt::format("{} has a pixel that is not finite",
                                        img == &image ? "the image" : "the reference"));
    ImageError e;
    e.width = image.width;
    e.height = image.height;
    e.norms = relativeErrors(image.pixels, reference.pixels);
    double sq = 0;
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const Color d = image.pixels[i] - reference.pixels[i];
        sq += glm::dot(d, d);
    }
    e.rmse = image.pixels.empty() ? 0.0 : std::sqrt(sq / (3.0 * double(image.pixels.size())));
    e.relativeRmse = e.norms.rgb.l2;
    return e;
}

nlohmann::json ImageError::toJson() const {
    return {{"width", width},
            {"height", height},
            {"rmse", rmse},
            {"relative_rmse", relativeRmse},
            {"norms", norms.toJson()}};
}

}  // namespace hrad::evaluation
