// `hrad image-error`: relative RMSE of a linear HDR image against a reference
// image, printed and optionally written as JSON.
#include "commands.h"

#include <hrad/core/difference_image.h>
#include <hrad/core/image.h>
#include <hrad/core/output_dir.h>
#include <hrad/evaluation/image_error.h>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace hrad::cli {
using namespace hrad::evaluation;

Command addImageErrorCommand(CLI::App& app) {
    struct Args {
        std::string image, reference, out, diff;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand(
        "image-error",
        "Error of a linear HDR image (EXR or PFM) against a reference image of the same size: "
        "RMSE, relative RMSE (sqrt(sum (a-r)^2 / sum r^2) over pixels and channels), and "
        "relative L1/L2/max per channel and for luminance");
    sub->add_option("image", a->image, "The image to judge (.exr or .pfm)")->required();
    sub->add_option("reference", a->reference, "The reference image (.exr or .pfm)")->required();
    sub->add_option("-o,--out", a->out, "Also write the numbers as JSON to this file");
    sub->add_option("--diff-image", a->diff,
                    "Write the relative difference of luminance (a-r)/(r+eps) as a false-colour "
                    "PNG with a colour bar; default beside --out (NAME_diff.png), none without");
    return {sub, [a] {
                const Image img = readImage(a->image), ref = readImage(a->reference);
                const ImageError e = imageError(img, ref);
                nlohmann::json j = e.toJson();
                j["image"] = a->image;
                j["reference"] = a->reference;
                std::string diff = a->diff;
                if (diff.empty() && !a->out.empty())
                    diff = (std::filesystem::path(a->out).parent_path() /
                            (std::filesystem::path(a->out).stem().string() + "_diff.png"))
                               .string();
                if (!diff.empty()) {
                    j["difference_image"] = {{"file", diff},
                                             {"range", writeRelativeDifferencePng(diff, img, ref)}};
                }
                if (!a->out.empty()) writeTextFile(a->out, j.dump(2) + "\n");
                std::printf(
                    "image-error: %d x %d, relative RMSE %.6g, RMSE %.6g, luminance "
                    "relative L2 %.6g\n",
                    e.width, e.height, e.relativeRmse, e.rmse, e.norms.luminance.l2);
                if (!diff.empty())
                    std::printf("  relative difference image (colour bar +-%g%%): %s\n",
                                100.0 * j["difference_image"]["range"].get<double>(), diff.c_str());
                return 0;
            }};
}

}  // namespace hrad::cli
