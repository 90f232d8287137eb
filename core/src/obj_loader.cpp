#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_checks.h>

#include "polygon_input.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace hrad {

namespace {

/// Splits text into logical lines (a line ending in '\\' continues on the
/// next) and lines into whitespace-separated tokens, keeping the number of
/// the first physical line for messages. '#' starts a comment.
class LineReader {
  public:
    LineReader(std::string_view text, const std::string& name) : text_(text), name_(name) {
        // A UTF-8 byte order mark is allowed before the first statement.
        if (text_.substr(0, 3) == "\xEF\xBB\xBF") text_.remove_prefix(3);
    }
    bool next() {
        if (pos_ >= text_.size()) return false;
        line_ = physical_ + 1;
        joined_.clear();
        std::string_view l;
        bool continued = false;
        do {
            std::size_t end = text_.find('\n', pos_);
            if (end == std::string_view::npos) end = text_.size();
            std::string_view part = text_.substr(pos_, end - pos_);
            pos_ = end + 1;
            ++physical_;
            if (part.size() + joined_.size() > kMaxLineBytes)
                throw InputError(name_, line_,
                                 fmt::format("line longer than {} bytes", kMaxLineBytes));
            while (!part.empty() && part.back() == '\r') part.remove_suffix(1);
            continued = !part.empty() && part.back() == '\\';
            if (continued) part.remove_suffix(1);
            if (pos_ >= text_.size()) continued = false;  // a '\\' on the last line
            if (continued || !joined_.empty()) {
                joined_.append(part);
                joined_.push_back(' ');
                l = joined_;
            } else {
                l = part;
            }
        } while (continued);
        const std::size_t hash = l.find('#');
        if (hash != std::string_view::npos) l = l.substr(0, hash);
        tokens_.clear();
        std::size_t i = 0;
        while (i < l.size()) {
            while (i < l.size() && isSpace(l[i])) ++i;
            std::size_t j = i;
            while (j < l.size() && !isSpace(l[j])) ++j;
            if (j > i) tokens_.push_back(l.substr(i, j - i));
            i = j;
        }
        return true;
    }
    int line() const { return line_; }
    const std::vector<std::string_view>& tokens() const { return tokens_; }

  private:
    static bool isSpace(char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
    }
    std::string_view text_;
    const std::string& name_;
    std::size_t pos_ = 0;
    int line_ = 0, physical_ = 0;
    std::string joined_;
    std::vector<std::string_view> tokens_;
};

double parseNumber(std::string_view tok, const std::string& file, int line, const char* what) {
    double v = 0.0;
    const char* b = tok.data();
    const char* e = tok.data() + tok.size();
    if (b != e && *b == '+') ++b;
    auto [ptr, ec] = std::from_chars(b, e, v);
    if (ec == std::errc::result_out_of_range)
        throw InputError(file, line, fmt::format("{} '{}' is out of range", what, tok));
    if (ec != std::errc() || ptr != e)
        throw InputError(file, line, fmt::format("{} '{}' is not a number", what, tok));
    if (!std::isfinite(v))
        throw InputError(file, line, fmt::format("{} '{}' is not finite", what, tok));
    return v;
}

Color parseColor(const std::vector<std::string_view>& t, const std::string& file, int line) {
    if (t.size() != 2 && t.size() != 4)
        throw InputError(file, line,
                         fmt::format("'{}' needs 1 or 3 values, got {}", t[0], t.size() - 1));
    if (t.size() == 2) {
        const double v = parseNumber(t[1], file, line, "value");
        return Color(v);
    }
    return {parseNumber(t[1], file, line, "value"), parseNumber(t[2], file, line, "value"),
            parseNumber(t[3], file, line, "value")};
}

void checkMaterial(const Material& m, const std::string& file, int line) {
    for (int c = 0; c < 3; ++c) {
        if (!(m.reflectance[c] >= 0.0 && m.reflectance[c] < 1.0))
            throw InputError(file, line,
                             fmt::format("material '{}': reflectance Kd {} is outside [0,1) in "
                                         "channel {} (a reflectance of 1 or more creates energy)",
                                         m.name, m.reflectance[c], c));
        if (!(m.emission[c] >= 0.0))
            throw InputError(file, line,
                             fmt::format("material '{}': emission Ke {} is negative in channel {}",
                                         m.name, m.emission[c], c));
    }
}

int findMaterial(const Scene& scene, std::string_view name) {
    for (std::size_t i = 0; i < scene.materials.size(); ++i)
        if (scene.materials[i].name == name) return int(i);
    return -1;
}

void warn(Scene& scene, const std::string& msg) {
    warnInput(scene, msg);
}

/// Remove consecutive duplicates (and a closing repeat of the first vertex).
std::vector<int> distinctLoop(std::vector<int> idx, const std::vector<Vec3>& v) {
    std::vector<int> out;
    for (int i : idx)
        if (out.empty() || v[out.back()] != v[i]) out.push_back(i);
    while (out.size() > 1 && v[out.front()] == v[out.back()]) out.pop_back();
    return out;
}

/// Read the MTL file an OBJ's `mtllib` names, relative to the OBJ's folder
/// `dir`. It must lie within `dir` or opts.mtlRoot unless
/// opts.mtlAnywhere: a scene from elsewhere must not make hrad read any file
/// on the machine. The same library named again is not read again.
void loadMtlLibrary(const std::string& lib, const std::filesystem::path& dir,
                    const std::string& name, int line, Scene& scene, const ObjOptions& opts) {
    namespace fs = std::filesystem;
    const fs::path mp = dir / lib;
    std::error_code ec;
    const fs::path real = fs::weakly_canonical(mp, ec);
    if (!opts.mtlAnywhere) {
        const auto inside = [&](const fs::path& folder) {
            std::error_code e;
            const fs::path rel = real.lexically_relative(fs::weakly_canonical(folder, e));
            return !e && !rel.empty() && *rel.begin() != "..";
        };
        if (ec || !(inside(dir) || (!opts.mtlRoot.empty() && inside(opts.mtlRoot))))
            throw InputError(
                name, line,
                fmt::format("material library '{}' lies outside the scene's folder ('{}'{}; a "
                            "scene file's [[mesh]] mtllib_anywhere = true allows it)",
                            lib, fs::weakly_canonical(dir, ec).string(),
                            opts.mtlRoot.empty()
                                ? std::string()
                                : fmt::format(" or the scene file's '{}'",
                                              fs::weakly_canonical(opts.mtlRoot, ec).string())));
    }
    if (!fs::is_regular_file(mp, ec))
        throw InputError(name, line, fmt::format("material library '{}' not found", mp.string()));
    const std::string key = real.string();
    if (std::find(scene.materialFiles.begin(), scene.materialFiles.end(), key) !=
        scene.materialFiles.end())
        return;
    scene.materialFiles.push_back(key);
    parseMtl(readTextFile(mp, "material library"), mp.string(), scene);
}

}  // namespace

void requireRegularFile(const std::filesystem::path& path, const std::string& what) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec && ec.value() == ELOOP)
        throw InputError(path.string(), 0, fmt::format("{}: symlink loop", what));
    if (ec || !fs::exists(st))
        throw InputError(path.string(), 0, fmt::format("{} not found", what));
    if (fs::is_directory(st))
        throw InputError(path.string(), 0, fmt::format("{} is a directory, not a file", what));
}

std::string readTextFile(const std::filesystem::path& path, const std::string& what) {
    requireRegularFile(path, what);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string(), 0, fmt::format("cannot read {}", what));
    // In chunks, so that binary data (a device, an image under the wrong
    // name) is refused within the first one rather than after reading it all.
    constexpr std::size_t kChunk = 1 << 16;
    std::string text;
    while (in) {
        const std::size_t at = text.size();
        text.resize(at + kChunk);
        in.read(text.data() + at, std::streamsize(kChunk));
        text.resize(at + std::size_t(in.gcount()));
        if (text.find('\0', at) != std::string::npos)
            throw InputError(path.string(), 0, fmt::format("binary data: not a text {}", what));
        if (text.size() > kMaxInputFileBytes)
            throw InputError(path.string(), 0,
                             fmt::format("{} larger than {} GiB", what, kMaxInputFileBytes >> 30));
    }
    return text;
}

void parseMtl(std::string_view text, const std::string& name, Scene& scene) {
    LineReader r(text, name);
    int current = -1, currentLine = 0;
    auto finish = [&] {
        if (current >= 0) checkMaterial(scene.materials[current], name, currentLine);
    };
    while (r.next()) {
        const auto& t = r.tokens();
        if (t.empty()) continue;
        if (t[0] == "newmtl") {
            finish();
            if (t.size() < 2) throw InputError(name, r.line(), "'newmtl' needs a material name");
            const std::string mname(t[1]);
            if (findMaterial(scene, mname) >= 0)
                throw InputError(name, r.line(),
                                 fmt::format("material '{}' is defined twice", mname));
            scene.materials.push_back(Material{mname});
            current = int(scene.materials.size()) - 1;
            currentLine = r.line();
        } else if (t[0] == "Kd" || t[0] == "Ke") {
            if (current < 0)
                throw InputError(name, r.line(), fmt::format("'{}' before any 'newmtl'", t[0]));
            const Color c = parseColor(t, name, r.line());
            (t[0] == "Kd" ? scene.materials[current].reflectance
                          : scene.materials[current].emission) = c;
            currentLine = r.line();
            checkMaterial(scene.materials[current], name, currentLine);
        }
        // Other MTL statements (Ka, Ks, Ns, d, illum, maps) do not concern a
        // diffuse radiosity solution and are ignored.
    }
    finish();
}

void parseObj(std::string_view text, const std::string& name, const std::filesystem::path& dir,
              Scene& scene, const ObjOptions& opts) {
    LineReader r(text, name);
    std::vector<Vec3> v;
    std::vector<int> vLine;
    int material = -1;
    int group = -1;
    bool warnedNoMaterial = false;
    PolygonSplitLog split;
    std::set<std::string> warnedKeys;
    const int fileIndex = int(scene.files.size());
    scene.files.push_back(name);
    const std::size_t patchesBefore = scene.patches.size();

    auto groupIndex = [&](std::string_view g) {
        for (std::size_t i = 0; i < scene.groups.size(); ++i)
            if (scene.groups[i] == g) return int(i);
        scene.groups.emplace_back(g);
        return int(scene.groups.size()) - 1;
    };

    while (r.next()) {
        const auto& t = r.tokens();
        if (t.empty()) continue;
        const std::string_view key = t[0];
        if (key == "v") {
            if (t.size() < 4 || t.size() > 5)
                throw InputError(name, r.line(), "a vertex 'v' needs 3 coordinates");
            const Vec3 p(parseNumber(t[1], name, r.line(), "coordinate"),
                         parseNumber(t[2], name, r.line(), "coordinate"),
                         parseNumber(t[3], name, r.line(), "coordinate"));
            if (std::abs(p.x) > kMaxCoordinate || std::abs(p.y) > kMaxCoordinate ||
                std::abs(p.z) > kMaxCoordinate)
                throw InputError(
                    name, r.line(),
                    fmt::format("vertex coordinate beyond {:g}: out of range", kMaxCoordinate));
            v.push_back(p);
            vLine.push_back(r.line());
        } else if (key == "f") {
            if (t.size() < 4)
                throw InputError(
                    name, r.line(),
                    fmt::format("face with {} vertices: a polygon needs at least 3", t.size() - 1));
            if (t.size() - 1 > kMaxPolygonVertices)
                throw InputError(name, r.line(),
                                 fmt::format("face with {} vertices: at most {} per polygon (split "
                                             "it into smaller faces)",
                                             t.size() - 1, kMaxPolygonVertices));
            std::vector<int> idx;
            for (std::size_t k = 1; k < t.size(); ++k) {
                std::string_view tok = t[k].substr(0, t[k].find('/'));
                long long i = 0;
                auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), i);
                if (ec == std::errc::result_out_of_range)
                    throw InputError(name, r.line(),
                                     fmt::format("vertex index '{}' is out of range", tok));
                if (ec != std::errc() || ptr != tok.data() + tok.size() || tok.empty())
                    throw InputError(name, r.line(),
                                     fmt::format("vertex index '{}' is not an integer", t[k]));
                const long long n = static_cast<long long>(v.size());
                const long long resolved = i > 0 ? i - 1 : n + i;
                if (i == 0 || resolved < 0 || resolved >= n)
                    throw InputError(
                        name, r.line(),
                        fmt::format("vertex index {} is out of range (1..{} or -1..-{} "
                                    "defined so far)",
                                    i, n, n));
                idx.push_back(int(resolved));
            }
            if (material < 0) {
                material = findMaterial(scene, "default");
                if (material < 0) {
                    scene.materials.push_back(Material{"default", Color(0.5)});
                    material = int(scene.materials.size()) - 1;
                }
                if (!warnedNoMaterial)
                    warn(scene,
                         fmt::format("{}:{}: face without 'usemtl': using material 'default' "
                                     "(reflectance 0.5, no emission)",
                                     name, r.line()));
                warnedNoMaterial = true;
            }
            idx = distinctLoop(std::move(idx), v);
            if (idx.size() < 3)
                throw InputError(name, r.line(), "polygon has fewer than 3 distinct vertices");
            std::vector<Vec3> poly;
            for (int i : idx) poly.push_back(v[i]);
            addInputPolygon(scene, poly, material, group, name, r.line(), fileIndex,
                            {opts.planarityTolerance, opts.minRelativeArea}, split);
        } else if (key == "usemtl") {
            if (t.size() < 2) throw InputError(name, r.line(), "'usemtl' needs a material name");
            material = findMaterial(scene, t[1]);
            if (material < 0)
                throw InputError(name, r.line(),
                                 fmt::format("material '{}' is not defined (missing from the MTL "
                                             "files loaded so far)",
                                             t[1]));
        } else if (key == "mtllib") {
            if (t.size() < 2) throw InputError(name, r.line(), "'mtllib' needs a file name");
            if (dir.empty()) continue;  // built-in scenes load their materials first
            for (std::size_t k = 1; k < t.size(); ++k)
                loadMtlLibrary(std::string(t[k]), dir, name, r.line(), scene, opts);
        } else if (key == "o" || key == "g") {
            group = groupIndex(t.size() > 1 ? t[1] : std::string_view("default"));
        } else if (key == "vt" || key == "vn" || key == "vp" || key == "s" || key == "l" ||
                   key == "p") {
            // Texture coordinates, normals, smoothing groups, lines and points
            // play no part in a radiosity solution.
        } else if (warnedKeys.insert(std::string(key)).second) {
            warn(scene,
                 fmt::format("{}:{}: unknown OBJ statement '{}' ignored", name, r.line(), key));
        }
    }
    if (scene.patches.size() == patchesBefore)
        throw InputError(name, 0, "no polygons (faces) in the file: the scene is empty");
    warnConcaveSplits(scene, name, split);
}

void loadObj(const std::filesystem::path& path, Scene& scene, const ObjOptions& opts) {
    const std::string text = readTextFile(path, "scene file");
    std::filesystem::path dir = path.parent_path();
    if (dir.empty()) dir = ".";
    parseObj(text, path.string(), dir, scene, opts);
}

void validateScene(Scene& scene) {
    if (scene.patches.empty()) throw Error("the scene is empty: no polygons");
    removeCoincidentDuplicates(scene);
    cutCoplanarOverlaps(scene);
    for (const Material& m : scene.materials) checkMaterial(m, "materials", 0);
    if (!scene.hasEmitter())
        warn(scene, "no emitter in the scene (no material with Ke > 0): the solution is zero");
    const double d = scene.diameter();
    if (!(d > 0) || !std::isfinite(d)) throw Error("the scene has no extent");
    if (d < kMinSceneDiameter)
        throw InputError(
            scene.files.empty() ? std::string("scene") : scene.files.front(), 0,
            fmt::format("the scene's diameter {:g} is below {:g}: products of its areas "
                        "would underflow double precision (scale it up)",
                        d, kMinSceneDiameter));
    warnGeometryDefects(scene);
}

}  // namespace hrad
