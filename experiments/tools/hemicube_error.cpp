// hrad_hemicube_error: the data of the hemicube figure. The hemicube form
// factor (Cohen and Greenberg 1985) from a differential area to a square,
// against Lambert's closed form for the same unoccluded pair, for a range of
// hemicube resolutions and three placements of the square (parallel above,
// parallel and off to the side, perpendicular). The hemicube's error comes
// from sampling the square's outline at pixel centres (aliasing) and from the
// delta form factors' point approximation; it should fall about as 1/res.
//
// Output CSV columns: placement, resolution, rays, hemicube, analytic,
// relative_error, total_delta_form_factor.
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using namespace hrad;

namespace {

struct Placement {
    std::string name;
    std::vector<Vec3> square;  ///< counter-clockwise seen from the receiver
};

/// The receiver is a small square at the origin facing +z; the source squares
/// face it. Their sides are not aligned with the hemicube's pixel grid in
/// every case, so the aliasing error is typical rather than zero.
std::vector<Placement> placements() {
    return {
        {"parallel", {{-0.5, -0.5, 1.0}, {-0.5, 0.5, 1.0}, {0.5, 0.5, 1.0}, {0.5, -0.5, 1.0}}},
        {"offset", {{0.4, 0.1, 0.6}, {0.4, 0.7, 0.6}, {1.0, 0.7, 0.6}, {1.0, 0.1, 0.6}}},
        {"perpendicular", {{0.3, 0.7, 0.0}, {0.3, 0.7, 1.0}, {-0.4, 0.7, 1.0}, {-0.4, 0.7, 0.0}}},
    };
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Hemicube form-factor error against Lambert's analytic value, by resolution (CSV)"};
    std::string out;
    std::vector<int> resolutions = {4, 8, 16, 32, 64, 128, 256, 512};
    app.add_option("-o,--out", out, "Output CSV")->required();
    app.add_option("--resolutions", resolutions, "Hemicube resolutions (top face pixels)")
        ->check(CLI::Range(2, 8192))
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    try {
        std::ofstream csv(out);
        if (!csv) throw Error(fmt::format("cannot write {}", out));
        csv << "placement,resolution,rays,hemicube,analytic,relative_error,"
               "total_delta_form_factor\n";
        csv.precision(10);
        const Vec3 p(0.0), n(0.0, 0.0, 1.0);
        const double r = 1e-3;
        for (const Placement& pl : placements()) {
            Scene scene;
            scene.materials.push_back(Material{"grey", Color(0.5), Color(0.0)});
            const int receiver =
                scene.addPatch({{-r, -r, 0.0}, {r, -r, 0.0}, {r, r, 0.0}, {-r, r, 0.0}}, 0);
            const int source = scene.addPatch(pl.square, 0);
            const Visibility vis(scene);
            const double exact = pointPolygonFormFactor(p, n, pl.square);
            for (int res : resolutions) {
                const Hemicube hc(res);
                std::vector<double> ff(scene.patches.size(), 0.0);
                hemicubePatchFormFactors(hc, vis, p, n, receiver, ff);
                csv << pl.name << ',' << res << ',' << hc.pixels().size() << ',' << ff[source]
                    << ',' << exact << ',' << std::abs(ff[source] - exact) / exact << ','
                    << hc.totalDeltaFormFactor() << '\n';
            }
        }
        std::printf("hrad_hemicube_error: %zu placements x %zu resolutions -> %s\n",
                    placements().size(), resolutions.size(), out.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrad_hemicube_error: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
