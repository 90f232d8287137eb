#include "method_reference.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/output.h>

#include <openssl/evp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

#ifndef HRAD_VERSION
#define HRAD_VERSION "unknown"
#endif

namespace hrad::cli {

namespace {

namespace fs = std::filesystem;

/// Bumped whenever the cache file layout or the meaning of the key changes.
constexpr std::uint32_t kCacheFormat = 1;
constexpr char kMagic[] = "hrad-solution\n";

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
void putString(std::string& out, const std::string& s) {
    put(out, std::uint64_t(s.size()));
    out.append(s);
}

class Reader {
  public:
    Reader(const std::string& bytes, const std::string& file) : b_(bytes), file_(file) {}
    template <class T>
    T get() {
        T v;
        need(sizeof(T));
        std::memcpy(&v, b_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        return v;
    }
    template <class T>
    std::vector<T> getVector() {
        const auto n = get<std::uint64_t>();
        if (n > (b_.size() - pos_) / sizeof(T)) fail();
        std::vector<T> v(n);
        std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
        pos_ += n * sizeof(T);
        return v;
    }
    std::string getString() {
        const auto n = get<std::uint64_t>();
        need(n);
        std::string s = b_.substr(pos_, n);
        pos_ += n;
        return s;
    }
    bool atEnd() const { return pos_ == b_.size(); }
    [[noreturn]] void fail() const {
        throw Error(fmt::format("{}: truncated or damaged cached solution", file_));
    }

  private:
    void need(std::size_t n) const {
        if (n > b_.size() - pos_) fail();
    }
    const std::string& b_;
    const std::string& file_;
    std::size_t pos_ = 0;
};

}  // namespace

bool isMethodReference(const std::string& s) {
    const std::string name = s.substr(0, s.find(':'));
    return std::find(methodNames().begin(), methodNames().end(), name) != methodNames().end() &&
           !fs::exists(s);
}

MethodReference parseMethodReference(const std::string& spec, const std::string& what) {
    MethodReference r;
    r.spec = spec;
    const auto colon = spec.find(':');
    const std::string method = spec.substr(0, colon);
    if (std::find(methodNames().begin(), methodNames().end(), method) == methodNames().end())
        throw Error(fmt::format("{} {}: unknown method '{}'", what, spec, method));

    // The rest becomes command-line arguments of a scratch parser with every
    // method option, so a reference accepts exactly what `hrad solve` does.
    std::vector<std::string> args = {"--method", method};
    const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
    if (colon != std::string::npos && rest.empty())
        throw Error(fmt::format("{} {}: nothing after ':'", what, spec));
    std::stringstream ss(rest);
    std::string item;
    for (bool first = true; std::getline(ss, item, ','); first = false) {
        if (first && !item.empty() && item.find_first_not_of("0123456789") == std::string::npos) {
            args.insert(args.end(), {"--elements-per-patch", item});
            continue;
        }
        const auto eq = item.find('=');
        const std::string key = item.substr(0, eq);
        if (key.empty() || key == "method")
            throw Error(
                fmt::format("{} {}: '{}' is not KEY=VALUE with a method option", what, spec, item));
        args.push_back("--" + key);
        if (eq != std::string::npos) args.push_back(item.substr(eq + 1));
    }
    CLI::App parser("reference", "reference");
    addMethodOptions(parser, r.options);
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector in reverse order
    try {
        parser.parse(args);
    } catch (const CLI::ParseError& e) {
        throw Error(
            fmt::format("{} {}: {} (keys are the long names of the method options of "
                        "`hrad solve --help`)",
                        what, spec, e.what()));
    }
    if (r.options.method != method)
        throw Error(fmt::format("{} {}: the method is given before ':'", what, spec));

    // Every method option by its long name with its value (as given, else
    // its default): two spellings of one value give one key.
    r.parameters = fieldValues(r.options);
    return r;
}

void addCacheOptions(CLI::App& app, CacheOptions& o) {
    app.add_option("--cache-dir", o.dir,
                   "Folder of cached reference solutions, keyed by the scene's content, the "
                   "version and every method parameter; default $XDG_CACHE_HOME/hrad or "
                   "~/.cache/hrad")
        ->group("Reference cache");
    app.add_flag("--no-cache", o.noCache,
                 "Solve the reference even if it is cached, and do not store it")
        ->group("Reference cache");
}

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

std::string serializeSolution(const MeshSolution& sol, const std::string& key) {
    std::string b(kMagic);
    put(b, kCacheFormat);
    putString(b, key);
    putString(b, sol.method);
    putVector(b, sol.vertices);
    putVector(b, sol.cornerOffset);
    putVector(b, sol.corners);
    putVector(b, sol.patch);
    putVector(b, sol.level);
    putVector(b, sol.area);
    putVector(b, sol.radiosity);
    putVector(b, sol.vertexRadiosity);
    put(b, std::uint64_t(sol.extraCellData.size()));
    for (const DataArray& a : sol.extraCellData) {
        putString(b, a.name);
        put(b, std::int32_t(a.components));
        putVector(b, a.values);
    }
    putString(b, sol.stats.dump());
    return b;
}

MeshSolution deserializeSolution(const std::string& bytes, const std::string& key,
                                 const std::string& file) {
    Reader r(bytes, file);
    if (bytes.compare(0, sizeof(kMagic) - 1, kMagic) != 0)
        throw Error(fmt::format("{}: not a cached hrad solution", file));
    for (std::size_t i = 0; i + 1 < sizeof(kMagic); ++i) r.get<char>();
    if (r.get<std::uint32_t>() != kCacheFormat)
        throw Error(fmt::format("{}: cached solution of another format", file));
    if (r.getString() != key) throw Error(fmt::format("{}: cached solution of another key", file));
    MeshSolution s;
    s.method = r.getString();
    s.vertices = r.getVector<Vec3>();
    s.cornerOffset = r.getVector<std::uint32_t>();
    s.corners = r.getVector<std::uint32_t>();
    s.patch = r.getVector<int>();
    s.level = r.getVector<int>();
    s.area = r.getVector<double>();
    s.radiosity = r.getVector<Color>();
    s.vertexRadiosity = r.getVector<Color>();
    const auto extra = r.get<std::uint64_t>();
    for (std::uint64_t i = 0; i < extra; ++i) {
        DataArray a;
        a.name = r.getString();
        a.components = r.get<std::int32_t>();
        a.values = r.getVector<double>();
        s.extraCellData.push_back(std::move(a));
    }
    try {
        s.stats = nlohmann::json::parse(r.getString());
    } catch (const nlohmann::json::exception&) {
        r.fail();
    }
    // Consistency: everything a reader indexes must be in range.
    const std::size_t n = s.patch.size();
    bool ok = r.atEnd() && s.cornerOffset.size() == n + 1 && s.level.size() == n &&
              s.area.size() == n && s.radiosity.size() == n &&
              s.vertexRadiosity.size() == s.vertices.size() && s.cornerOffset.front() == 0 &&
              s.cornerOffset.back() == s.corners.size() &&
              std::is_sorted(s.cornerOffset.begin(), s.cornerOffset.end());
    for (std::uint32_t c : s.corners) ok = ok && c < s.vertices.size();
    for (const DataArray& a : s.extraCellData)
        ok = ok && a.components > 0 && a.values.size() == std::size_t(a.components) * n;
    if (!ok) r.fail();
    return s;
}

std::vector<SurfacePoint> readSurfacePoints(const Csv& csv, const std::string& file,
                                            const Scene& scene) {
    const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
    int col[6];
    for (int k = 0; k < 6; ++k) col[k] = csv.column(names[k], file);
    std::vector<SurfacePoint> pts;
    pts.reserve(csv.rows.size());
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        double v[6];
        for (int k = 0; k < 6; ++k)
            v[k] = csvNumber(csv.rows[r][col[k]], file, csv.lines[r], names[k]);
        const Vec3 x(v[0], v[1], v[2]), n(v[3], v[4], v[5]);
        if (glm::length(n) == 0) throw InputError(file, csv.lines[r], "the normal is zero");
        const int patch = findPatch(scene, x, glm::normalize(n));
        if (patch < 0)
            throw InputError(file, csv.lines[r],
                             "the point lies on no patch of the scene (position and normal must "
                             "match a surface)");
        pts.push_back({x, glm::normalize(n), patch});
    }
    return pts;
}

PointValues evaluateAt(const Scene& scene, const MeshSolution& sol,
                       const std::vector<SurfacePoint>& points) {
    const SolutionField field(scene, sol);
    PointValues v;
    v.cell.reserve(points.size());
    v.vertex.reserve(points.size());
    for (const SurfacePoint& p : points) {
        v.cell.push_back(field.flat(p.patch, p.position));
        v.vertex.push_back(field.smooth(p.patch, p.position));
    }
    return v;
}

nlohmann::json ReferenceSolution::toJson() const {
    return {{"key", key},
            {"cache_file", file.empty()
                               ? nlohmann::json(nullptr)
                               : nlohmann::json(fs::absolute(file).lexically_normal().string())},
            {"from_cache", fromCache},
            {"elements", solution.size()}};
}

ReferenceSolution solveReference(const MethodReference& ref, const Scene& scene,
                                 const Visibility& vis, const CacheOptions& cache) {
    ReferenceSolution out;
    const std::string digest = sceneDigest(scene);
    const nlohmann::json keyJson = {{"format", kCacheFormat},
                                    {"version", HRAD_VERSION},
                                    {"scene", digest},
                                    {"parameters", ref.parameters}};
    out.key = sha256Hex(keyJson.dump());
    if (!cache.noCache) {
        const fs::path dir = cache.dir.empty() ? defaultCacheDir() : fs::path(cache.dir);
        out.file = dir / (ref.options.method + "-" + out.key.substr(0, 24) + ".hsol");
        std::error_code ec;
        if (fs::is_regular_file(out.file, ec)) {
            std::ifstream f(out.file, std::ios::binary);
            std::stringstream ss;
            ss << f.rdbuf();
            try {
                out.solution = deserializeSolution(ss.str(), out.key, out.file.string());
                out.fromCache = true;
                log().info("reference {}: loaded from the cache {}", ref.spec, out.file.string());
                return out;
            } catch (const Error& e) {
                log().warn("reference {}: {}; solving again", ref.spec, e.what());
            }
        }
    }

    log().info("reference {}: solving with method {}", ref.spec, ref.options.method);
    const auto t0 = std::chrono::steady_clock::now();
    out.solution = std::move(runMethod(ref.options, scene, vis, {}, logProgress()).evaluated());
    if (out.solution.vertexRadiosity.size() != out.solution.vertices.size())
        out.solution.reconstructVertexRadiosity();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    if (!cache.noCache) {
        try {
            fs::create_directories(out.file.parent_path());
            writeTextFile(out.file, serializeSolution(out.solution, out.key));
            // A readable note beside it: what the key stands for.
            const nlohmann::json note = {{"key", out.key},
                                         {"spec", ref.spec},
                                         {"version", HRAD_VERSION},
                                         {"scene_digest", digest},
                                         {"scene_files", scene.files},
                                         {"parameters", ref.parameters},
                                         {"elements", out.solution.size()},
                                         {"solve_seconds", seconds}};
            fs::path noteFile = out.file;
            noteFile.replace_extension(".json");
            writeTextFile(noteFile, note.dump(2) + "\n");
            log().info("reference {}: stored in the cache {}", ref.spec, out.file.string());
        } catch (const std::exception& e) {
            log().warn("reference {}: cannot store it in the cache: {}", ref.spec, e.what());
            out.file.clear();
        }
    } else {
        out.file.clear();
    }
    return out;
}

}  // namespace hrad::cli
