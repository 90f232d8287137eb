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

namespace {

/// k of "room-boxes-K" (1 <= K <= 10^6), or -1.
int roomBoxesCount(const std::string& name) {
    const std::string prefix = "room-boxes-";
    if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size() ||
        name.size() > prefix.size() + 7)
        return -1;
    int k = 0;
    for (std::size_t i = prefix.size(); i < name.size(); ++i) {
        if (name[i] < '0' || name[i] > '9') return -1;
        k = 10 * k + (name[i] - '0');
    }
    return k >= 1 && k <= 1'000'000 ? k : -1;
}

/// The decimal number of name[i..j), or -1 if it is not one below 10^9.
long long decimal(const std::string& name, std::size_t i, std::size_t j) {
    if (i >= j || j - i > 9) return -1;
    long long k = 0;
    for (; i < j; ++i) {
        if (name[i] < '0' || name[i] > '9') return -1;
        k = 10 * k + (name[i] - '0');
    }
    return k;
}

/// N and S of "office-N" (S = 1) or "office-N-S", N within the generator's
/// range; N = -1 if the name is not one.
std::pair<int, std::uint64_t> officeSize(const std::string& name) {
    const std::string prefix = "office-";
    if (name.rfind(prefix, 0) != 0) return {-1, 0};
    const std::size_t dash = std::min(name.find('-', prefix.size()), name.size());
    const long long n = decimal(name, prefix.size(), dash);
    const long long seed = dash == name.size() ? 1 : decimal(name, dash + 1, name.size());
    if (n < kOfficeMinPolygons || n > kOfficeMaxPolygons || seed < 0) return {-1, 0};
    return {int(n), std::uint64_t(seed)};
}

}  // namespace

bool isBuiltinScene(const std::string& name) {
    for (const auto& n : builtinSceneNames())
        if (n == name) return true;
    return roomBoxesCount(name) > 0 || officeSize(name).first > 0;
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
    if (const int k = roomBoxesCount(name); k > 0) {
        Scene s = roomWithBoxGrid(k);
        validateScene(s);
        return s;
    }
    if (const auto [n, seed] = officeSize(name); n > 0) {
        Scene s = officeScene(n, seed);
        validateScene(s);
        return s;
    }
    throw Error(fmt::format("unknown built-in scene '{}'", name));
}

namespace {

void addRoomQuad(Scene& s, Vec3 o, Vec3 u, Vec3 v, int material) {
    s.addPatch({o, o + u, o + u + v, o + v}, material);
}

/// A box of side a on the floor at (x0, z0), open at the bottom, material 2.
void addOpenBox(Scene& s, double x0, double z0, double a) {
    const double x1 = x0 + a, z1 = z0 + a;
    addRoomQuad(s, {x0, a, z0}, {0, 0, a}, {a, 0, 0}, 2);  // top
    addRoomQuad(s, {x0, 0, z0}, {0, a, 0}, {a, 0, 0}, 2);  // z = z0, -z
    addRoomQuad(s, {x0, 0, z1}, {a, 0, 0}, {0, a, 0}, 2);  // z = z1, +z
    addRoomQuad(s, {x0, 0, z0}, {0, 0, a}, {0, a, 0}, 2);  // x = x0, -x
    addRoomQuad(s, {x1, 0, z0}, {0, a, 0}, {0, 0, a}, 2);  // x = x1, +x
}

}  // namespace

/// A room 8 x 3 x 8 with a 4 x 4 light in a hole of the ceiling and k
/// identical boxes (0.4 on a side, open at the bottom) spread over an 8 x 8
/// grid of places in bit-reversed order, so that any k is spread evenly.
Scene roomWithBoxes(int k) {
    HRAD_ASSERT(k >= 0 && k <= 64, "roomWithBoxes: k = {} outside [0, 64]", k);
    Scene s;
    s.materials.push_back(Material{"white", Color(0.7), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(2.0)});
    s.materials.push_back(Material{"box", Color(0.5, 0.6, 0.7), Color(0.0)});
    const double w = 8.0, h = 3.0;
    addRoomQuad(s, {0, 0, 0}, {0, 0, w}, {w, 0, 0}, 0);  // floor
    addRoomQuad(s, {0, 0, 0}, {w, 0, 0}, {0, h, 0}, 0);
    addRoomQuad(s, {0, 0, w}, {0, h, 0}, {w, 0, 0}, 0);
    addRoomQuad(s, {0, 0, 0}, {0, h, 0}, {0, 0, w}, 0);
    addRoomQuad(s, {w, 0, 0}, {0, 0, w}, {0, h, 0}, 0);
    const double l0 = 2.0, l1 = 6.0;
    addRoomQuad(s, {0, h, 0}, {w, 0, 0}, {0, 0, l0}, 0);
    addRoomQuad(s, {0, h, l1}, {w, 0, 0}, {0, 0, w - l1}, 0);
    addRoomQuad(s, {0, h, l0}, {l0, 0, 0}, {0, 0, l1 - l0}, 0);
    addRoomQuad(s, {l1, h, l0}, {w - l1, 0, 0}, {0, 0, l1 - l0}, 0);
    addRoomQuad(s, {l0, h, l0}, {l1 - l0, 0, 0}, {0, 0, l1 - l0}, 1);
    auto reverse6 = [](int i) {
        int r = 0;
        for (int b = 0; b < 6; ++b) r |= ((i >> b) & 1) << (5 - b);
        return r;
    };
    const double a = 0.4;
    for (int i = 0; i < k; ++i) {
        const int cell = reverse6(i);
        const double x0 = 0.8 + (cell % 8) * 0.9, z0 = 0.8 + (cell / 8) * 0.9;
        addOpenBox(s, x0, z0, a);
    }
    return s;
}

Scene roomWithBoxGrid(int k) {
    HRAD_ASSERT(k >= 1, "roomWithBoxGrid: k = {} < 1", k);
    int g = 1;
    while (g * g < k) ++g;
    Scene s;
    s.materials.push_back(Material{"white", Color(0.7), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(2.0)});
    s.materials.push_back(Material{"box", Color(0.5, 0.6, 0.7), Color(0.0)});
    const double a = 0.4, pitch = 0.9, margin = 0.8;
    const double w = 2.0 * margin + (g - 1) * pitch + a, h = 3.0;
    addRoomQuad(s, {0, 0, 0}, {0, 0, w}, {w, 0, 0}, 0);  // floor
    addRoomQuad(s, {0, 0, 0}, {w, 0, 0}, {0, h, 0}, 0);
    addRoomQuad(s, {0, 0, w}, {0, h, 0}, {w, 0, 0}, 0);
    addRoomQuad(s, {0, 0, 0}, {0, h, 0}, {0, 0, w}, 0);
    addRoomQuad(s, {w, 0, 0}, {0, 0, w}, {0, h, 0}, 0);
    const double l0 = 0.25 * w, l1 = 0.75 * w;
    addRoomQuad(s, {0, h, 0}, {w, 0, 0}, {0, 0, l0}, 0);
    addRoomQuad(s, {0, h, l1}, {w, 0, 0}, {0, 0, w - l1}, 0);
    addRoomQuad(s, {0, h, l0}, {l0, 0, 0}, {0, 0, l1 - l0}, 0);
    addRoomQuad(s, {l1, h, l0}, {w - l1, 0, 0}, {0, 0, l1 - l0}, 0);
    addRoomQuad(s, {l0, h, l0}, {l1 - l0, 0, 0}, {0, 0, l1 - l0}, 1);
    for (int i = 0; i < k; ++i) {
        const double x0 = margin + (i % g) * pitch, z0 = margin + (i / g) * pitch;
        addOpenBox(s, x0, z0, a);
    }
    s.files.push_back(fmt::format("room-boxes-{} (built-in)", k));
    return s;
}

Scene flatGrid(int n) {
    HRAD_ASSERT(n >= 1 && n <= 4096, "flatGrid: n = {} outside [1, 4096]", n);
    Scene s;
    s.materials.push_back(Material{"white", Color(0.7), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(5.0)});
    const double d = 1.0 / n;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) addRoomQuad(s, {i * d, 0, j * d}, {0, 0, d}, {d, 0, 0}, 0);
    addRoomQuad(s, {0.4, 1, 0.4}, {0.2, 0, 0}, {0, 0, 0.2}, 1);  // lamp, facing down
    return s;
}

}  // namespace hrad
