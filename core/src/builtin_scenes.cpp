#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/obj_loader.h>

namespace hrad {

namespace detail {
extern const char* const kCornellObj;
extern const char* const kCornellMtl;
}  // namespace detail

std::vector<std::string> builtinSceneNames() {
    return {"cornell", "furnace"};
}

bool isBuiltinScene(const std::string& name) {
    for (const auto& n : builtinSceneNames())
        if (n == name) return true;
    return false;
}

Scene furnaceScene(double size, Color rho, Color emission) {
    Scene s;
    s.materials.push_back(Material{"furnace", rho, emission});
    s.groups.push_back("cube");
    const double a = size;
    // Each face counter-clockwise seen from inside the cube.
    const Vec3 c[8] = {{0, 0, 0}, {a, 0, 0}, {a, a, 0}, {0, a, 0},
                       {0, 0, a}, {a, 0, a}, {a, a, a}, {0, a, a}};
    const int faces[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                             {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 5, 6, 2}};
    for (const auto& f : faces) s.addPatch({c[f[0]], c[f[1]], c[f[2]], c[f[3]]}, 0, 0);
    s.files.push_back("furnace (built-in)");
    Camera cam;
    cam.position = Vec3(0.5 * a, 0.5 * a, 0.05 * a);
    cam.target = Vec3(0.5 * a, 0.5 * a, a);
    cam.verticalFovDeg = 90.0;
    s.camera = cam;
    return s;
}

Scene builtinScene(const std::string& name) {
    if (name == "cornell") {
        Scene s;
        parseMtl(detail::kCornellMtl, "cornell_box.mtl (built-in)", s);
        parseObj(detail::kCornellObj, "cornell_box.obj (built-in)", {}, s);
        Camera cam;
        cam.position = Vec3(278, 273, -800);
        cam.target = Vec3(278, 273, 0);
        cam.up = Vec3(0, 1, 0);
        cam.verticalFovDeg = 39.3077;  // 2 atan(12.5 / 35): the published 35 mm lens, 25 mm film
        cam.width = cam.height = 512;
        s.camera = cam;
        validateScene(s);
        return s;
    }
    if (name == "furnace") return furnaceScene();
    throw Error(fmt::format("unknown built-in scene '{}'", name));
}

}  // namespace hrad
