#include "solution_image.h"

namespace hrad::cli {

bool parseResolution(const std::string& s, int& w, int& h) {
    if (s.empty()) return false;
    const auto x = s.find_first_of("xX");
    int pw = 0, ph = 0;
    try {
        std::size_t used = 0;
        if (x == std::string::npos) {
            pw = ph = std::stoi(s, &used);
            if (used != s.size()) return false;
        } else {
            pw = std::stoi(s.substr(0, x), &used);
            if (used != x) return false;
            ph = std::stoi(s.substr(x + 1), &used);
            if (used != s.size() - x - 1) return false;
        }
    } catch (const std::exception&) {
        return false;
    }
    if (pw < 1 || ph < 1 || pw > 16384 || ph > 16384) return false;
    w = pw;
    h = ph;
    return true;
}

const CLI::Validator kResolution(
    [](std::string& s) {
        int w, h;
        return parseResolution(s, w, h) ? std::string()
                                        : "expected WIDTHxHEIGHT or N, each within 1..16384";
    },
    "WxH");

Camera solutionCamera(const Scene& scene, const std::string& resolution) {
    Camera cam = scene.camera ? *scene.camera : scene.defaultCamera();
    parseResolution(resolution, cam.width, cam.height);
    return cam;
}

ShadeFn solutionShade(const SolutionField& field, bool smooth) {
    return [&field, smooth](int patch, Vec3 p) {
        return (smooth ? field.smooth(patch, p) : field.flat(patch, p)) * kInvPi;
    };
}

}  // namespace hrad::cli
