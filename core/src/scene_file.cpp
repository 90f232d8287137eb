#include <hrad/core/assimp_loader.h>
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/mgf_loader.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/two_sided.h>

#include <toml++/toml.h>

#include <set>

namespace hrad {

namespace {

int lineOf(const toml::node& n) {
    return int(n.source().begin.line);
}

void checkKeys(const toml::table& t, const std::set<std::string>& allowed, const std::string& file,
               const std::string& where) {
    for (const auto& [k, v] : t) {
        if (!allowed.count(std::string(k.str())))
            throw InputError(file, lineOf(v),
                             fmt::format("unknown key '{}' in {}", k.str(), where));
    }
}

double number(const toml::node& n, const std::string& file, const std::string& what) {
    if (auto v = n.value<double>()) {
        if (!std::isfinite(*v))
            throw InputError(file, lineOf(n), fmt::format("{} is not finite", what));
        return *v;
    }
    throw InputError(file, lineOf(n), fmt::format("{} must be a number", what));
}

Vec3 vec3(const toml::node& n, const std::string& file, const std::string& what) {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3)
        throw InputError(file, lineOf(n), fmt::format("{} must be an array of 3 numbers", what));
    return {number((*a)[0], file, what), number((*a)[1], file, what), number((*a)[2], file, what)};
}

Color color(const toml::node& n, const std::string& file, const std::string& what) {
    if (n.is_number()) return Color(number(n, file, what));
    return vec3(n, file, what);
}

const toml::node& required(const toml::table& t, const char* key, const std::string& file,
                           const std::string& where, int line) {
    const toml::node* n = t.get(key);
    if (!n) throw InputError(file, line, fmt::format("{} needs '{}'", where, key));
    return *n;
}

}  // namespace

static bool isMgfPath(const std::filesystem::path& p) {
    std::string ext = p.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".mgf";
}

void loadMeshFile(const std::filesystem::path& path, Scene& scene, const SceneLoadOptions& load,
                  const ObjOptions& obj) {
    if (isMgfPath(path)) {
        MgfOptions mo;
        if (load.mgfDivisions) mo.quarterDivisions = *load.mgfDivisions;
        if (load.mgfClampReflectance) mo.clampReflectance = *load.mgfClampReflectance;
        loadMgf(path, scene, mo);
    } else if (isAssimpPath(path)) {
        loadAssimp(path, scene, obj);
    } else {
        loadObj(path, scene, obj);
    }
}

SceneSource loadSceneFile(const std::filesystem::path& path, const SceneLoadOptions& load) {
    const std::string file = path.string();
    std::error_code ec;
    const std::string text = readTextFile(path, "scene file");
    toml::table root;
    try {
        root = toml::parse(text, file);
    } catch (const toml::parse_error& e) {
        throw InputError(file, int(e.source().begin.line),
                         fmt::format("syntax error: {}", e.description()));
    }
    checkKeys(root, {"mesh", "materials", "camera", "options"}, file, "the scene file");
    SceneSource src;
    Scene& scene = src.scene;
    const std::filesystem::path dir = path.parent_path();

    const toml::array* meshes = root["mesh"].as_array();
    if (!meshes || meshes->empty())
        throw InputError(file, 0, "the scene file names no [[mesh]] (at least one is needed)");
    // The one option that concerns reading the meshes applies before they
    // are read; the command line's value wins.
    SceneLoadOptions meshLoad = load;
    if (const toml::node* d = root["options"]["mgf-divisions"].node();
        d && !meshLoad.mgfDivisions) {
        const auto v = d->value_exact<int64_t>();
        if (!v || *v < 1 || *v > 1000)
            throw InputError(file, lineOf(*d),
                             "option 'mgf-divisions' must be an integer in 1..1000");
        meshLoad.mgfDivisions = int(*v);
    }
    if (const toml::node* c = root["options"]["mgf-clamp-reflectance"].node();
        c && !meshLoad.mgfClampReflectance) {
        const auto v = c->value<double>();
        if (!v || !(*v > 0 && *v < 1))
            throw InputError(file, lineOf(*c),
                             "option 'mgf-clamp-reflectance' must be a number in (0, 1)");
        meshLoad.mgfClampReflectance = *v;
    }
    for (const toml::node& m : *meshes) {
        const toml::table* mt = m.as_table();
        if (!mt) throw InputError(file, lineOf(m), "[[mesh]] must be a table");
        checkKeys(*mt, {"file", "mtllib_anywhere"}, file, "[[mesh]]");
        ObjOptions objOptions;
        objOptions.mtlRoot = dir.empty() ? std::filesystem::path(".") : dir;
        if (const toml::node* any = mt->get("mtllib_anywhere")) {
            const auto b = any->value_exact<bool>();
            if (!b) throw InputError(file, lineOf(*any), "'mtllib_anywhere' must be true or false");
            objOptions.mtlAnywhere = *b;
        }
        const toml::node& f = required(*mt, "file", file, "[[mesh]]", lineOf(m));
        const auto name = f.value<std::string>();
        if (!name) throw InputError(file, lineOf(f), "'file' must be a string");
        const std::filesystem::path mp =
            std::filesystem::path(*name).is_absolute() ? std::filesystem::path(*name) : dir / *name;
        if (!std::filesystem::is_regular_file(mp, ec))
            throw InputError(file, lineOf(f), fmt::format("mesh file '{}' not found", mp.string()));
        loadMeshFile(mp, scene, meshLoad, objOptions);
    }

    if (const toml::table* mats = root["materials"].as_table()) {
        for (const auto& [k, v] : *mats) {
            const toml::table* mt = v.as_table();
            const std::string mname(k.str());
            if (!mt)
                throw InputError(file, lineOf(v),
                                 fmt::format("[materials.{}] must be a table", mname));
            checkKeys(*mt, {"reflectance", "emission", "two_sided"}, file,
                      fmt::format("[materials.{}]", mname));
            Material* target = nullptr;
            for (Material& mm : scene.materials)
                if (mm.name == mname) target = &mm;
            if (!target) {
                scene.materials.push_back(Material{mname});
                target = &scene.materials.back();
            }
            if (const toml::node* r = mt->get("reflectance"))
                target->reflectance = color(*r, file, "reflectance");
            if (const toml::node* e = mt->get("emission"))
                target->emission = color(*e, file, "emission");
            if (const toml::node* ts = mt->get("two_sided")) {
                auto b = ts->value<bool>();
                if (!b) throw InputError(file, lineOf(*ts), "'two_sided' must be true or false");
                target->twoSided = *b;
            }
            for (int c = 0; c < 3; ++c) {
                if (!(target->reflectance[c] >= 0 && target->reflectance[c] < 1))
                    throw InputError(file, lineOf(v),
                                     fmt::format("material '{}': reflectance {} outside [0,1)",
                                                 mname, target->reflectance[c]));
                if (!(target->emission[c] >= 0))
                    throw InputError(file, lineOf(v),
                                     fmt::format("material '{}': negative emission {}", mname,
                                                 target->emission[c]));
            }
        }
    }

    if (const toml::node* cn = root.get("camera")) {
        const toml::table* ct = cn->as_table();
        if (!ct) throw InputError(file, lineOf(*cn), "[camera] must be a table");
        checkKeys(*ct, {"position", "target", "up", "fov", "resolution"}, file, "[camera]");
        Camera cam;
        cam.position =
            vec3(required(*ct, "position", file, "[camera]", lineOf(*cn)), file, "camera position");
        cam.target =
            vec3(required(*ct, "target", file, "[camera]", lineOf(*cn)), file, "camera target");
        if (const toml::node* u = ct->get("up")) cam.up = vec3(*u, file, "camera up");
        if (const toml::node* f = ct->get("fov")) {
            cam.verticalFovDeg = number(*f, file, "camera fov");
            if (!(cam.verticalFovDeg > 0 && cam.verticalFovDeg < 180))
                throw InputError(file, lineOf(*f), "camera fov must be in (0, 180) degrees");
        }
        if (const toml::node* r = ct->get("resolution")) {
            const toml::array* a = r->as_array();
            if (!a || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer())
                throw InputError(file, lineOf(*r),
                                 "camera resolution must be [width, height] integers");
            cam.width = int(*(*a)[0].value<int64_t>());
            cam.height = int(*(*a)[1].value<int64_t>());
            if (cam.width < 1 || cam.height < 1 || cam.width > 16384 || cam.height > 16384)
                throw InputError(file, lineOf(*r), "camera resolution must be within 1..16384");
        }
        // Rays from farther away cannot resolve the scene in double precision
        // once they are moved to it (see Visibility::intersect).
        constexpr double kMaxCameraDiameters = 1e6;
        const double diam = scene.diameter();
        const double away = glm::length(cam.position - scene.bounds().center());
        if (!(away <= kMaxCameraDiameters * diam))
            throw InputError(file, lineOf(*cn),
                             fmt::format("camera position is {:.3g} scene diameters from the "
                                         "scene (diameter {:g}): hrad resolves cameras within {:g} "
                                         "diameters",
                                         away / diam, diam, kMaxCameraDiameters));
        if (glm::length(cam.target - cam.position) == 0)
            throw InputError(file, lineOf(*cn), "camera position and target coincide");
        if (glm::length(glm::cross(cam.target - cam.position, cam.up)) == 0)
            throw InputError(file, lineOf(*cn), "camera up is parallel to the view direction");
        scene.camera = cam;
    }

    if (const toml::node* on = root.get("options")) {
        const toml::table* ot = on->as_table();
        if (!ot) throw InputError(file, lineOf(*on), "[options] must be a table");
        for (const auto& [k, v] : *ot) {
            std::string value;
            if (auto s = v.value_exact<std::string>())
                value = *s;
            else if (auto b = v.value_exact<bool>())
                value = *b ? "true" : "false";
            else if (auto i = v.value_exact<int64_t>())
                value = std::to_string(*i);
            else if (auto d = v.value_exact<double>())
                value = fmt::format("{}", *d);
            else
                throw InputError(
                    file, lineOf(v),
                    fmt::format("option '{}' must be a string, number or boolean", k.str()));
            src.options[std::string(k.str())] = value;
            src.optionLines[std::string(k.str())] = lineOf(v);
        }
    }
    validateScene(scene);
    return src;
}

namespace {

SceneSource loadDeclared(const std::string& nameOrPath, const SceneLoadOptions& load) {
    if (isBuiltinScene(nameOrPath)) return {builtinScene(nameOrPath), {}, {}};
    const std::filesystem::path p(nameOrPath);
    const std::string ext = p.extension().string();
    if (ext == ".toml") return loadSceneFile(p, load);
    if (ext == ".obj" || ext == ".OBJ" || isMgfPath(p) || isAssimpPath(p)) {
        SceneSource src;
        loadMeshFile(p, src.scene, load);
        validateScene(src.scene);
        return src;
    }
    std::error_code ec;
    if (std::filesystem::is_symlink(p, ec)) requireRegularFile(p, "scene file");  // a loop
    if (!std::filesystem::exists(p, ec))
        throw InputError(nameOrPath, 0,
                         fmt::format("no such file, and not a built-in scene (built-in: {})",
                                     fmt::join(builtinSceneNames(), ", ")));
    throw InputError(nameOrPath, 0,
                     fmt::format("unknown scene format: expected .obj, .mgf, .toml or one "
                                 "read through Assimp ({})",
                                 fmt::join(assimpExtensions(), ", ")));
}

}  // namespace

SceneSource loadSceneSource(const std::string& nameOrPath, const SceneLoadOptions& load) {
    SceneSource src = loadDeclared(nameOrPath, load);
    if (load.splitSides) splitTwoSidedSurfaces(src.scene);
    return src;
}

}  // namespace hrad
