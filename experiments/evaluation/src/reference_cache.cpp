#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/vtk_io.h>
#include <hrad/evaluation/reference_cache.h>

#include <openssl/evp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <type_traits>

#include <unistd.h>

#ifndef HRAD_VERSION
#define HRAD_VERSION "unknown"
#endif

namespace hrad::evaluation {

namespace {

namespace fs = std::filesystem;

/// Bumped whenever the cache entry's layout or the meaning of the key changes
/// (1: the private binary .hsol; 2: .vtp with a .json note).
constexpr std::uint32_t kCacheFormat = 2;

std::string sha256Hex(const std::string& bytes) {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    if (EVP_Digest(bytes.data(), bytes.size(), md, &n, EVP_sha256(), nullptr) != 1)
        throw Error("SHA-256 digest failed (OpenSSL)");
    std::string hex;
    hex.reserve(2 * n);
    for (unsigned int i = 0; i < n; ++i) hex += fmt::format("{:02x}", md[i]);
    return hex;
}

template <class T>
void put(std::string& out, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void putVector(std::string& out, const std::vector<T>& v) {
    put(out, std::uint64_t(v.size()));
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

std::string readBytes(const fs::path& file) {
    std::ifstream f(file, std::ios::binary);
    if (!f) throw Error(fmt::format("{}: cannot read", file.string()));
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

/// The cell arrays that toPolyData() derives from the scene, not the solution.
bool derivedFromScene(const std::string& name) {
    return name == "emission" || name == "reflectance" || name == "side";
}

const DataArray* findArray(const std::vector<DataArray>& arrays, const std::string& name) {
    for (const DataArray& a : arrays)
        if (a.name == name) return &a;
    return nullptr;
}

/// The entry of `key` at `vtp` with its note `json`; an Error saying what
/// does not hold.
MeshSolution loadEntry(const fs::path& vtp, const fs::path& json, const std::string& key,
                       const Scene& scene) {
    std::error_code ec;
    if (!fs::is_regular_file(json, ec))
        throw Error(fmt::format("{}: the note of the cache entry is missing", json.string()));
    nlohmann::json note;
    try {
        note = nlohmann::json::parse(readBytes(json));
    } catch (const nlohmann::json::exception&) {
        throw Error(
            fmt::format("{}: the note of the cache entry is not valid JSON", json.string()));
    }
    if (!note.is_object() || note.value("format", 0u) != kCacheFormat)
        throw Error(fmt::format("{}: a cache entry of another format", json.string()));
    if (note.value("key", std::string()) != key)
        throw Error(fmt::format("{}: a cache entry of another key", json.string()));
    if (note.value("vtp_sha256", std::string()) != sha256Hex(readBytes(vtp)))
        throw Error(
            fmt::format("{}: checksum mismatch: the entry is truncated or damaged", vtp.string()));
    MeshSolution s = readCacheEntry(readVtp(vtp), scene, vtp.string());
    s.method = note.value("method", std::string());
    if (note.contains("stats") && note["stats"].is_object()) s.stats = note["stats"];
    return s;
}

}  // namespace

fs::path defaultCacheDir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "hrad";
    if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "hrad";
    return ".hrad-cache";
}

std::string sceneDigest(const Scene& scene) {
    std::string b;
    put(b, std::uint64_t(scene.patches.size()));
    for (const Patch& p : scene.patches) {
        putVector(b, p.vertices);
        put(b, std::int32_t(p.material));
        put(b, std::int32_t(p.group));
    }
    put(b, std::uint64_t(scene.materials.size()));
    for (const Material& m : scene.materials) {
        put(b, m.reflectance);
        put(b, m.emission);
        put(b, std::uint8_t(m.twoSided));
    }
    return sha256Hex(b);
}

std::string cacheKey(const Scene& scene, const CacheRequest& request) {
    const nlohmann::json keyJson = {{"format", kCacheFormat},
                                    {"version", HRAD_VERSION},
                                    {"scene", sceneDigest(scene)},
                                    {"parameters", request.parameters}};
    return sha256Hex(keyJson.dump());
}

PolyData cacheEntry(const Scene& scene, const MeshSolution& sol) {
    return toPolyData(scene, sol);
}

MeshSolution readCacheEntry(const PolyData& data, const Scene& scene, const std::string& file) {
    auto fail = [&](const std::string& what) {
        throw Error(fmt::format("{}: truncated or damaged cache entry: {}", file, what));
    };
    const std::size_t n = data.cellCount();
    if (data.lines) fail("polylines instead of polygons");
    if (data.offsets.empty() || data.offsets.front() != 0 ||
        data.offsets.back() != data.connectivity.size() ||
        !std::is_sorted(data.offsets.begin(), data.offsets.end()))
        fail("inconsistent cell offsets");
    for (std::uint32_t c : data.connectivity)
        if (c >= data.points.size()) fail("a cell references a point that does not exist");
    for (const Vec3& p : data.points)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            fail("a vertex is not finite");

    auto array = [&](const std::vector<DataArray>& arrays, const char* name, int components,
                     std::size_t tuples) -> const DataArray& {
        const DataArray* a = findArray(arrays, name);
        if (!a) fail(fmt::format("no array '{}'", name));
        if (a->components != components || a->values.size() != tuples * components)
            fail(fmt::format("array '{}' has the wrong size", name));
        return *a;
    };
    auto colors = [](const DataArray& a) {
        std::vector<Color> c(a.values.size() / 3);
        for (std::size_t i = 0; i < c.size(); ++i)
            c[i] = Color(a.values[3 * i], a.values[3 * i + 1], a.values[3 * i + 2]);
        return c;
    };

    MeshSolution s;
    s.vertices = data.points;
    s.cornerOffset = data.offsets;
    s.corners = data.connectivity;
    const DataArray& patch = array(data.cellData, "patch_id", 1, n);
    const DataArray& level = array(data.cellData, "level", 1, n);
    s.patch.reserve(n);
    s.level.reserve(n);
    for (std::size_t e = 0; e < n; ++e) {
        const double p = patch.values[e];
        if (!(p >= 0 && p < double(scene.patches.size()) && p == std::floor(p)))
            fail("a patch_id is not a patch of the scene");
        s.patch.push_back(int(p));
        s.level.push_back(int(level.values[e]));
    }
    s.area = array(data.cellData, "area", 1, n).values;
    s.radiosity = colors(array(data.cellData, "radiosity", 3, n));
    s.vertexRadiosity = colors(array(data.pointData, "radiosity", 3, data.points.size()));
    for (const DataArray& a : data.cellData) {
        if (a.name == "patch_id" || a.name == "level" || a.name == "area" ||
            a.name == "radiosity" || derivedFromScene(a.name))
            continue;
        if (a.components < 1 || a.values.size() != n * std::size_t(a.components))
            fail(fmt::format("array '{}' has the wrong size", a.name));
        s.extraCellData.push_back(a);
    }
    // Every value read back must be a number: a NaN in a reference would
    // make every error against it NaN or, worse, look like agreement.
    auto finite = [](const std::vector<double>& v) {
        return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    if (!finite(s.area)) fail("an area is not finite");
    for (const auto* c : {&s.radiosity, &s.vertexRadiosity})
        for (const Color& x : *c)
            if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z))
                fail("a radiosity value is not finite");
    for (const DataArray& a : s.extraCellData)
        if (!finite(a.values))
            fail(fmt::format("array '{}' has a value that is not finite", a.name));
    return s;
}

nlohmann::json ReferenceSolution::toJson() const {
    return {{"key", key},
            {"cache_file", file.empty()
                               ? nlohmann::json(nullptr)
                               : nlohmann::json(fs::absolute(file).lexically_normal().string())},
            {"from_cache", fromCache},
            {"elements", solution.size()}};
}

ReferenceSolution cachedSolve(const Scene& scene, const CacheRequest& request,
                              const CacheOptions& cache,
                              const std::function<MeshSolution()>& solve) {
    ReferenceSolution out;
    out.key = cacheKey(scene, request);
    fs::path note;
    if (!cache.noCache) {
        const fs::path dir = cache.dir.empty() ? defaultCacheDir() : fs::path(cache.dir);
        const std::string stem = request.method + "-" + out.key.substr(0, 24);
        out.file = dir / (stem + ".vtp");
        note = dir / (stem + ".json");
        std::error_code ec;
        if (fs::is_regular_file(out.file, ec)) {
            try {
                out.solution = loadEntry(out.file, note, out.key, scene);
                out.fromCache = true;
                log().info("reference {}: loaded from the cache {}", request.spec,
                           out.file.string());
                return out;
            } catch (const Error& e) {
                log().warn("reference {}: {}; solving again", request.spec, e.what());
            }
        }
    }

    log().info("reference {}: solving with method {}", request.spec, request.method);
    const auto t0 = std::chrono::steady_clock::now();
    out.solution = solve();
    if (out.solution.vertexRadiosity.size() != out.solution.vertices.size())
        out.solution.reconstructVertexRadiosity();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (cache.noCache) {
        out.file.clear();
        return out;
    }
    try {
        fs::create_directories(out.file.parent_path());
        // The .vtp goes to a temporary name first, so that its checksum is of
        // the bytes that end up in place.
        const fs::path tmp = out.file.string() + fmt::format(".{}.tmp", ::getpid());
        writeVtp(tmp, cacheEntry(scene, out.solution));
        const std::string checksum = sha256Hex(readBytes(tmp));
        fs::rename(tmp, out.file);
        // A readable note beside it: what the key stands for, and the checksum.
        const nlohmann::json noteJson = {{"format", kCacheFormat},
                                         {"key", out.key},
                                         {"vtp_sha256", checksum},
                                         {"spec", request.spec},
                                         {"method", out.solution.method},
                                         {"version", HRAD_VERSION},
                                         {"scene_digest", sceneDigest(scene)},
                                         {"scene_files", scene.files},
                                         {"parameters", request.parameters},
                                         {"elements", out.solution.size()},
                                         {"solve_seconds", seconds},
                                         {"stats", out.solution.stats}};
        writeTextFile(note, noteJson.dump(2) + "\n");
        log().info("reference {}: stored in the cache {}", request.spec, out.file.string());
    } catch (const std::exception& e) {
        log().warn("reference {}: cannot store it in the cache: {}", request.spec, e.what());
        out.file.clear();
    }
    return out;
}

}  // namespace hrad::evaluation
