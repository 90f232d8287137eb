// MGF 2.0 reader. Entity semantics follow Ward's specification ("The
// Materials and Geometry Format", version 2.0, LBNL 1996); see mgf_loader.h
// for what each entity becomes in hrad.
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/mgf_color.h>
#include <hrad/core/mgf_loader.h>

#include "polygon_input.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vector_relational.hpp>

#include <charconv>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

namespace hrad {

namespace {

using Mat4 = glm::dmat4;

/// One entity: its tokens and the physical line it starts on.
struct Entity {
    int line = 0;
    std::vector<std::string> tokens;
};

/// Logical lines of MGF text: any of \n, \r, \r\n ends a line; a backslash
/// right before the end continues the entity on the next line. Blank lines
/// and comments ('#' first) are dropped.
std::vector<Entity> splitEntities(std::string_view text) {
    std::vector<Entity> out;
    std::string cur;
    int line = 1, start = 1;
    auto flush = [&] {
        Entity e{start, {}};
        std::size_t i = 0;
        while (i < cur.size()) {
            while (i < cur.size() && std::isspace(static_cast<unsigned char>(cur[i]))) ++i;
            std::size_t j = i;
            while (j < cur.size() && !std::isspace(static_cast<unsigned char>(cur[j]))) ++j;
            if (j > i) e.tokens.emplace_back(cur, i, j - i);
            i = j;
        }
        if (!e.tokens.empty() && e.tokens[0][0] != '#') out.push_back(std::move(e));
        cur.clear();
    };
    for (std::size_t i = 0; i <= text.size(); ++i) {
        const bool end = i == text.size();
        if (end || text[i] == '\n' || text[i] == '\r') {
            if (!end && text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
            if (!end && !cur.empty() && cur.back() == '\\') {
                cur.back() = ' ';
            } else {
                flush();
                start = line + 1;
            }
            ++line;
            continue;
        }
        cur.push_back(text[i]);
    }
    return out;
}

/// The whole file, or nothing if it cannot be opened.
std::optional<std::string> readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

struct Vertex {
    Vec3 p{0.0};
    Vec3 n{0.0};
};

/// A colour context: CIE XYZ at luminance 1 (the unnamed colour is the
/// equal-energy white, MGF's neutral). A `cspec` without positive luminance
/// (a basis spectrum such as CIE daylight's S1 and S2, which go negative) is
/// kept as a definition; `unusable` says why, and using it is the error.
struct Colour {
    Vec3 xyz{1.0};
    std::string unusable;
};

/// A material context as MGF defines it; the unnamed one is a two-sided
/// perfect absorber.
struct MgfMaterial {
    double rd = 0, td = 0, ed = 0, rs = 0, ts = 0;
    Vec3 rdXyz{1.0}, edXyz{1.0};
    bool ir = false;
    /// 1 or 2 as stated; 0 where the material never says (read one-sided,
    /// see material()).
    int sides = 0;
    bool notedDropped = false;
    bool notedGamut = false;
};

/// The brightest linear RGB channel a reflectance colour is mapped to (below
/// 1, with a margin so that the solvers' convergence rate stays bounded).
constexpr double kMaxChannelReflectance = 0.99;
/// Below this chromaticity y a `cxy` colour has no usable luminance (y = 0 is
/// in MGF's range): it is read as the most saturated colour of its hue.
constexpr double kMinChromaticityY = 1e-6;
/// How many materials a summary warning names before "and N more".
constexpr std::size_t kNamedInSummary = 4;

class Reader {
  public:
    Reader(Scene& scene, const MgfOptions& opts) : scene_(scene), opts_(opts) {
        if (opts_.quarterDivisions < 1)
            throw Error(fmt::format("MGF quarter-circle divisions must be at least 1, got {}",
                                    opts_.quarterDivisions));
        if (!(opts_.clampReflectance >= 0 && opts_.clampReflectance < 1))
            throw Error(fmt::format("MGF reflectance clamp must be in (0, 1) or 0 (off), got {}",
                                    opts_.clampReflectance));
        xf_.push_back(Mat4(1.0));
    }

    void readTop(std::string_view text, const std::string& name, const std::filesystem::path& dir) {
        const std::size_t before = scene_.patches.size();
        Source src = makeSource(text, name, dir);
        run(src, 0, src.entities.size());
        summarise(gamutNotes_,
                  "material colour(s) outside the Rec. 709 gamut, desaturated toward the grey "
                  "of equal luminance (luminance and hue kept)");
        summarise(sidesNotes_,
                  "material(s) without 'sides', read one-sided as RenderPark reads them "
                  "(MGF's default is two-sided; say 'sides 2' for that)");
        if (!clampNotes_.empty())
            summarise(clampNotes_, fmt::format("material(s) with reflectance rd of 1 or more, "
                                               "read as rd {:g} (--mgf-clamp-reflectance)",
                                               opts_.clampReflectance)
                                       .c_str());
        summarise(droppedNotes_,
                  "material(s) with specular or transmitted light, dropped (a diffuse "
                  "radiosity solution has none: that energy is absorbed instead)");
        for (std::size_t f = 0; f < splits_.size(); ++f)
            warnConcaveSplits(scene_, scene_.files[f], splits_[f]);
        if (scene_.patches.size() == before)
            throw InputError(name, 0,
                             "no surfaces (f, fh, sph, cyl, ...) in the file: the scene "
                             "is empty");
    }

  private:
    struct Source {
        std::string name;
        std::filesystem::path dir;
        std::vector<Entity> entities;
        int fileIndex = -1;
        std::string canonical;
    };

    Source makeSource(std::string_view text, const std::string& name,
                      const std::filesystem::path& dir) {
        Source s;
        s.name = name;
        s.dir = dir;
        s.entities = splitEntities(text);
        s.fileIndex = int(scene_.files.size());
        scene_.files.push_back(name);
        std::error_code ec;
        s.canonical = std::filesystem::weakly_canonical(name, ec).string();
        if (ec) s.canonical = name;
        return s;
    }

    // ---- messages ------------------------------------------------------

    /// The open includes, innermost first: "included from y.mgf:3, from
    /// z.mgf:1" ("" in the top file). An 'i' with an array transform names
    /// its instance ("y.mgf:3 [instance 2 of 4]").
    std::string includeChain() const {
        std::string s;
        for (auto it = includes_.rbegin(); it != includes_.rend(); ++it) {
            s += fmt::format("{}{}:{}", s.empty() ? "included from " : ", from ", it->file,
                             it->line);
            if (it->count > 1) s += fmt::format(" [instance {} of {}]", it->instance, it->count);
        }
        return s;
    }
    std::string chain() const {
        const std::string s = includeChain();
        return s.empty() ? s : " (" + s + ")";
    }
    [[noreturn]] void fail(const Source& src, int line, const std::string& what) const {
        throw InputError(src.name, line, what + chain());
    }
    void warn(const Source& src, int line, const std::string& what) {
        warnInput(scene_, fmt::format("{}:{}: {}{}", src.name, line, what, chain()));
    }

    /// A material property that one warning per kind reports for the whole
    /// scene: where it was first met and what it is.
    struct Note {
        std::string where;
        std::string what;
    };
    void note(std::vector<Note>& notes, const Source& src, int line, std::string what) {
        notes.push_back({fmt::format("{}:{}{}", src.name, line, chain()), std::move(what)});
    }
    /// One warning for `notes`: the count, the first place and the first
    /// kNamedInSummary entries.
    void summarise(const std::vector<Note>& notes, const char* kind) {
        if (notes.empty()) return;
        std::vector<std::string> named;
        for (std::size_t k = 0; k < notes.size() && k < kNamedInSummary; ++k)
            named.push_back(notes[k].what);
        std::string more;
        if (notes.size() > kNamedInSummary)
            more = fmt::format(" and {} more", notes.size() - kNamedInSummary);
        warnInput(scene_, fmt::format("{}: {} {}: {}{}", notes[0].where, notes.size(), kind,
                                      fmt::join(named, "; "), more));
    }

    double number(const Source& src, const Entity& e, std::size_t k, const char* what) const {
        if (k >= e.tokens.size())
            fail(src, e.line, fmt::format("'{}' is missing its {}", e.tokens[0], what));
        const std::string& tok = e.tokens[k];
        const char* b = tok.data();
        const char* end = tok.data() + tok.size();
        if (b != end && *b == '+') ++b;
        double v = 0;
        auto [ptr, ec] = std::from_chars(b, end, v);
        if (ec == std::errc::result_out_of_range)
            fail(src, e.line, fmt::format("{} '{}' is out of range", what, tok));
        if (ec != std::errc() || ptr != end)
            fail(src, e.line, fmt::format("{} '{}' is not a number", what, tok));
        if (!std::isfinite(v)) fail(src, e.line, fmt::format("{} '{}' is not finite", what, tok));
        return v;
    }
    void arity(const Source& src, const Entity& e, std::size_t lo, std::size_t hi,
               const char* usage) const {
        const std::size_t n = e.tokens.size() - 1;
        if (n < lo || n > hi)
            fail(src, e.line,
                 fmt::format("'{}' takes {} (got {} arguments)", e.tokens[0], usage, n));
    }

    // ---- contexts ------------------------------------------------------

    /// The get/set rule shared by v, c and m: `x` (the unnamed context,
    /// reset), `x id` (an existing context), `x id =` (a new one with the
    /// unnamed defaults), `x id = base` (a new one copied from `base`).
    template <class T>
    T* context(const Source& src, const Entity& e, std::unordered_map<std::string, T>& table,
               T& unnamed, std::string& currentName, const char* kind) {
        const auto& t = e.tokens;
        if (t.size() > 4 || (t.size() >= 3 && t[2] != "="))
            fail(src, e.line,
                 fmt::format("'{}' takes [id [= [base]]], got '{}'", t[0], fmt::join(t, " ")));
        if (t.size() == 1) {
            unnamed = T{};
            currentName.clear();
            return &unnamed;
        }
        currentName = t[1];
        if (t.size() == 2) {
            auto it = table.find(t[1]);
            if (it == table.end())
                fail(src, e.line, fmt::format("{} '{}' is not defined", kind, t[1]));
            return &it->second;
        }
        T value{};
        if (t.size() == 4) {
            auto it = table.find(t[3]);
            if (it == table.end())
                fail(src, e.line,
                     fmt::format("{} '{}' (the base of '{}') is not defined", kind, t[3], t[1]));
            value = it->second;
        }
        T& slot = table[t[1]];
        slot = value;
        return &slot;
    }

    const Vertex& vertex(const Source& src, const Entity& e, const std::string& name) const {
        auto it = vertices_.find(name);
        if (it == vertices_.end())
            fail(src, e.line, fmt::format("vertex '{}' is not defined", name));
        return it->second;
    }

    double tidy(double v) const { return std::abs(v) < 1e-9 ? 0.0 : v; }

    /// Linear RGB of `intensity` times the colour `xyz`, desaturated into
    /// [0, maxChannel] where it lies outside (noted once per material).
    Color rgbOf(Vec3 xyz, double intensity, double maxChannel, const Source& src, int line,
                bool& noted) {
        const Color c = intensity * xyzToLinearRgb(xyz);
        const Color mapped = desaturateIntoGamut(c, maxChannel);
        // Rounding leaves the pure primaries a few ulps outside.
        const double tol = 1e-12 * std::max(intensity, 1e-300);
        if (!noted && glm::any(glm::greaterThan(glm::abs(mapped - c), Color(tol)))) {
            noted = true;
            note(gamutNotes_, src, line,
                 fmt::format("'{}' ({:.3g}, {:.3g}, {:.3g}) -> ({:.3g}, {:.3g}, {:.3g})",
                             matName_.empty() ? "unnamed" : matName_, tidy(c.x), tidy(c.y),
                             tidy(c.z), tidy(mapped.x), tidy(mapped.y), tidy(mapped.z)));
        }
        return mapped;
    }

    /// The hrad material of the current MGF material, created on first use
    /// and shared by every use with the same values (the unnamed material and
    /// a named one changed after use become further materials "name.2", ...).
    int material(const Source& src, const Entity& e) {
        MgfMaterial& m = *mat_;
        const std::string base = matName_.empty() ? "unnamed" : matName_;
        Material out{base};
        out.reflectance =
            desaturateIntoGamut(m.rd * xyzToLinearRgb(m.rdXyz), kMaxChannelReflectance);
        out.emission =
            desaturateIntoGamut(m.ed / (kMgfWhiteEfficacy * kPi) * xyzToLinearRgb(m.edXyz),
                                std::numeric_limits<double>::infinity());
        // A material that does not state 'sides' is one-sided, as RenderPark
        // reads MGF by default (-force-onesided): the classic scenes are
        // modelled for that, with consistent face orientation. Read
        // two-sided, as the specification's default has it, every thin
        // object and wall back is lit from both sides, and one radiosity
        // for both sides re-emits on each side what both gathered: with
        // reflectances above 0.5 the solution diverges (the cube scene).
        // The unnamed material stays the specification's two-sided absorber.
        out.twoSided = m.sides == 2 || (m.sides == 0 && &m == &unnamedMaterial_);
        if (m.sides == 0 && &m != &unnamedMaterial_ && sidesNoted_.insert(base).second)
            note(sidesNotes_, src, e.line, fmt::format("'{}'", base));
        if (!m.notedDropped && (m.td > 0 || m.rs > 0 || m.ts > 0 || m.ir)) {
            m.notedDropped = true;
            std::vector<std::string> parts;
            if (m.rs > 0) parts.push_back(fmt::format("rs {:g}", m.rs));
            if (m.td > 0) parts.push_back(fmt::format("td {:g}", m.td));
            if (m.ts > 0) parts.push_back(fmt::format("ts {:g}", m.ts));
            std::string what = fmt::format("'{}' {}", base, fmt::join(parts, " "));
            if (parts.size() > 1)
                what += fmt::format(" ({:g} of the incident energy)", m.rs + m.td + m.ts);
            if (m.ir)
                what += parts.empty() ? " index of refraction ir ignored"
                                      : ", index of refraction ir ignored";
            note(droppedNotes_, src, e.line, what);
        }
        auto& ids = created_[base];
        for (int id : ids) {
            const Material& c = scene_.materials[id];
            if (c.reflectance == out.reflectance && c.emission == out.emission &&
                c.twoSided == out.twoSided)
                return id;
        }
        auto taken = [&](const std::string& n) {
            for (const Material& mm : scene_.materials)
                if (mm.name == n) return true;
            return false;
        };
        std::string name = base;
        for (int k = 2; taken(name); ++k) name = fmt::format("{}.{}", base, k);
        out.name = name;
        scene_.materials.push_back(out);
        ids.push_back(int(scene_.materials.size()) - 1);
        return ids.back();
    }

    int group() {
        if (groupValid_) return group_;
        groupValid_ = true;
        if (objects_.empty()) return group_ = -1;
        const std::string path = fmt::format("{}", fmt::join(objects_, "/"));
        auto it = groupIndex_.find(path);
        if (it != groupIndex_.end()) return group_ = it->second;
        scene_.groups.push_back(path);
        group_ = int(scene_.groups.size()) - 1;
        groupIndex_[path] = group_;
        return group_;
    }

    // ---- geometry ------------------------------------------------------

    /// Add a polygon given in the coordinates of the current transform.
    /// Generated polygons (tessellations) that collapse are skipped; a face
    /// of the file that does is an error.
    void polygon(const Source& src, const Entity& e, std::vector<Vec3> pts, bool generated) {
        const Mat4& m = xf_.back();
        for (Vec3& p : pts) {
            p = Vec3(m * glm::dvec4(p, 1.0));
            if (!isFinite(p) || std::abs(p.x) > 1e100 || std::abs(p.y) > 1e100 ||
                std::abs(p.z) > 1e100)
                fail(src, e.line, "transformed vertex beyond 1e100: out of range");
        }
        if (glm::determinant(glm::dmat3(m)) < 0) std::reverse(pts.begin(), pts.end());
        std::vector<Vec3> loop;
        for (const Vec3& p : pts)
            if (loop.empty() || loop.back() != p) loop.push_back(p);
        while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
        if (generated) {
            if (loop.size() < 3) return;
            const double d = polygonDiameter(loop);
            if (!(polygonArea(loop) > opts_.minRelativeArea * d * d)) return;
        } else if (loop.size() < 3) {
            fail(src, e.line, "polygon has fewer than 3 distinct vertices");
        }
        const int mat = material(src, e);
        const std::size_t first = scene_.patches.size();
        addInputPolygon(scene_, loop, mat, group(), src.name, e.line, src.fileIndex,
                        {opts_.planarityTolerance, opts_.minRelativeArea, false}, splitLog(src),
                        chain());
        for (std::size_t p = first; p < scene_.patches.size(); ++p)
            scene_.patches[p].sourceInclude = include_;
    }

    PolygonSplitLog& splitLog(const Source& src) {
        if (splits_.size() <= std::size_t(src.fileIndex)) splits_.resize(src.fileIndex + 1);
        return splits_[src.fileIndex];
    }

    void face(const Source& src, const Entity& e) {
        if (e.tokens.size() < 4)
            fail(src, e.line,
                 fmt::format("face with {} vertices: a polygon needs at least 3",
                             e.tokens.size() - 1));
        std::vector<Vec3> pts;
        for (std::size_t k = 1; k < e.tokens.size(); ++k)
            pts.push_back(vertex(src, e, e.tokens[k]).p);
        polygon(src, e, std::move(pts), false);
    }

    /// fh: an outer contour and holes separated by '-'; each hole is joined
    /// to the outer contour by a seam edge between their closest vertices.
    void faceWithHoles(const Source& src, const Entity& e) {
        std::vector<std::vector<Vec3>> contours(1);
        for (std::size_t k = 1; k < e.tokens.size(); ++k) {
            if (e.tokens[k] == "-") {
                contours.emplace_back();
                continue;
            }
            contours.back().push_back(vertex(src, e, e.tokens[k]).p);
        }
        for (const auto& c : contours)
            if (c.size() < 3) fail(src, e.line, "each contour of 'fh' needs at least 3 vertices");
        std::vector<Vec3> merged = contours[0];
        const Vec3 n = newellNormal(merged);
        for (std::size_t h = 1; h < contours.size(); ++h) {
            std::vector<Vec3> hole = contours[h];
            if (glm::dot(newellNormal(hole), n) > 0) std::reverse(hole.begin(), hole.end());
            std::size_t bi = 0, bj = 0;
            double best = kInf;
            for (std::size_t i = 0; i < merged.size(); ++i)
                for (std::size_t j = 0; j < hole.size(); ++j) {
                    const double d = glm::length(merged[i] - hole[j]);
                    if (d < best) best = d, bi = i, bj = j;
                }
            std::vector<Vec3> out(merged.begin(), merged.begin() + bi + 1);
            for (std::size_t j = 0; j <= hole.size(); ++j)
                out.push_back(hole[(bj + j) % hole.size()]);
            out.insert(out.end(), merged.begin() + bi, merged.end());
            merged = std::move(out);
        }
        polygon(src, e, std::move(merged), false);
    }

    int segments() const { return 4 * opts_.quarterDivisions; }

    /// Unit vectors u, w with u x w = a (a unit).
    static void basis(Vec3 a, Vec3& u, Vec3& w) {
        const Vec3 h = std::abs(a.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
        u = glm::normalize(glm::cross(h, a));
        w = glm::cross(a, u);
    }

    /// Add a tessellated polygon facing away from `inside` (reversed for
    /// inward-facing primitives).
    void orientedPolygon(const Source& src, const Entity& e, std::vector<Vec3> pts, Vec3 inside,
                         bool inward) {
        const Vec3 c = [&] {
            Vec3 s(0.0);
            for (const Vec3& p : pts) s += p;
            return s / double(pts.size());
        }();
        const bool outward = glm::dot(newellNormal(pts), c - inside) >= 0;
        if (outward == inward) std::reverse(pts.begin(), pts.end());
        polygon(src, e, std::move(pts), true);
    }

    /// A truncated cone (or cylinder) from p1 (radius r1) to p2 (radius r2).
    void coneSurface(const Source& src, const Entity& e, Vec3 p1, double r1, Vec3 p2, double r2,
                     bool inward) {
        const Vec3 axis = p2 - p1;
        if (!(glm::length(axis) > 0))
            fail(src, e.line, fmt::format("'{}' has zero length", e.tokens[0]));
        const Vec3 a = glm::normalize(axis);
        Vec3 u, w;
        basis(a, u, w);
        const int n = segments();
        for (int k = 0; k < n; ++k) {
            const double t0 = 2 * kPi * k / n, t1 = 2 * kPi * (k + 1) / n;
            const Vec3 d0 = std::cos(t0) * u + std::sin(t0) * w;
            const Vec3 d1 = std::cos(t1) * u + std::sin(t1) * w;
            std::vector<Vec3> q{p1 + r1 * d0, p1 + r1 * d1, p2 + r2 * d1, p2 + r2 * d0};
            const Vec3 mid = 0.25 * (q[0] + q[1] + q[2] + q[3]);
            orientedPolygon(src, e, std::move(q), p1 + glm::dot(mid - p1, a) * a, inward);
        }
    }

    void sphere(const Source& src, const Entity& e) {
        arity(src, e, 2, 2, "a centre vertex and a radius");
        const Vec3 c = vertex(src, e, e.tokens[1]).p;
        const double r = number(src, e, 2, "radius");
        if (r == 0) fail(src, e.line, "sphere radius is zero");
        const int bands = 2 * opts_.quarterDivisions, n = segments();
        const double ar = std::abs(r);
        auto at = [&](int i, int k) {
            const double phi = kPi * i / bands, theta = 2 * kPi * k / n;
            return c + ar * Vec3(std::sin(phi) * std::cos(theta), std::sin(phi) * std::sin(theta),
                                 std::cos(phi));
        };
        for (int i = 0; i < bands; ++i)
            for (int k = 0; k < n; ++k)
                orientedPolygon(src, e, {at(i, k), at(i, k + 1), at(i + 1, k + 1), at(i + 1, k)}, c,
                                r < 0);
    }

    void cylinder(const Source& src, const Entity& e) {
        arity(src, e, 3, 3, "a vertex, a radius and a vertex");
        const Vec3 p1 = vertex(src, e, e.tokens[1]).p, p2 = vertex(src, e, e.tokens[3]).p;
        const double r = number(src, e, 2, "radius");
        if (r == 0) fail(src, e.line, "cylinder radius is zero");
        coneSurface(src, e, p1, std::abs(r), p2, std::abs(r), r < 0);
    }

    void cone(const Source& src, const Entity& e) {
        arity(src, e, 4, 4, "a vertex, a radius, a vertex and a radius");
        const Vec3 p1 = vertex(src, e, e.tokens[1]).p, p2 = vertex(src, e, e.tokens[3]).p;
        const double r1 = number(src, e, 2, "radius"), r2 = number(src, e, 4, "radius");
        if ((r1 > 0 && r2 < 0) || (r1 < 0 && r2 > 0))
            fail(src, e.line, "cone radii of opposite signs");
        if (r1 == 0 && r2 == 0) fail(src, e.line, "cone radii are both zero");
        coneSurface(src, e, p1, std::abs(r1), p2, std::abs(r2), r1 < 0 || r2 < 0);
    }

    Vec3 orientation(const Source& src, const Entity& e, const Vertex& v) const {
        if (!(glm::length(v.n) > 0))
            fail(src, e.line,
                 fmt::format("the centre vertex '{}' of '{}' needs a normal 'n'", e.tokens[1],
                             e.tokens[0]));
        return glm::normalize(v.n);
    }

    void ring(const Source& src, const Entity& e) {
        arity(src, e, 3, 3, "a centre vertex, an inner and an outer radius");
        const Vertex& v = vertex(src, e, e.tokens[1]);
        const Vec3 a = orientation(src, e, v);
        const double r0 = number(src, e, 2, "inner radius"), r1 = number(src, e, 3, "outer radius");
        if (!(r0 >= 0 && r0 < r1))
            fail(src, e.line, fmt::format("ring radii {:g} {:g}: need 0 <= inner < outer", r0, r1));
        Vec3 u, w;
        basis(a, u, w);
        const int n = segments();
        auto d = [&](int k) {
            const double t = 2 * kPi * k / n;
            return std::cos(t) * u + std::sin(t) * w;
        };
        if (r0 == 0) {
            std::vector<Vec3> disc;
            for (int k = 0; k < n; ++k) disc.push_back(v.p + r1 * d(k));
            polygon(src, e, std::move(disc), true);
            return;
        }
        for (int k = 0; k < n; ++k)
            polygon(src, e,
                    {v.p + r0 * d(k), v.p + r1 * d(k), v.p + r1 * d(k + 1), v.p + r0 * d(k + 1)},
                    true);
    }

    void torus(const Source& src, const Entity& e) {
        arity(src, e, 3, 3, "a centre vertex, an inner and an outer radius");
        const Vertex& v = vertex(src, e, e.tokens[1]);
        const Vec3 a = orientation(src, e, v);
        double r0 = number(src, e, 2, "inner radius"), r1 = number(src, e, 3, "outer radius");
        const bool inward = r1 < 0 && r0 <= 0;
        if (inward) r0 = -r0, r1 = -r1;
        if (!(r0 >= 0 && r0 < r1))
            fail(src, e.line,
                 fmt::format("torus radii {:g} {:g}: need 0 <= inner < outer (or both negated "
                             "for an inward torus)",
                             r0, r1));
        const double big = 0.5 * (r0 + r1), tube = 0.5 * (r1 - r0);
        Vec3 u, w;
        basis(a, u, w);
        const int n = segments();
        auto at = [&](int k, int j) {
            const double t = 2 * kPi * k / n, s = 2 * kPi * j / n;
            const Vec3 d = std::cos(t) * u + std::sin(t) * w;
            return v.p + (big + tube * std::cos(s)) * d + tube * std::sin(s) * a;
        };
        for (int k = 0; k < n; ++k) {
            const double tm = 2 * kPi * (k + 0.5) / n;
            const Vec3 core = v.p + big * (std::cos(tm) * u + std::sin(tm) * w);
            for (int j = 0; j < n; ++j)
                orientedPolygon(src, e, {at(k, j), at(k + 1, j), at(k + 1, j + 1), at(k, j + 1)},
                                core, inward);
        }
    }

    void prism(const Source& src, const Entity& e) {
        if (e.tokens.size() < 5)
            fail(src, e.line, "'prism' takes at least 3 vertices and a length");
        std::vector<Vec3> cap;
        for (std::size_t k = 1; k + 1 < e.tokens.size(); ++k)
            cap.push_back(vertex(src, e, e.tokens[k]).p);
        const double len = number(src, e, e.tokens.size() - 1, "length");
        if (len == 0) fail(src, e.line, "prism length is zero");
        const Vec3 nn = newellNormal(cap);
        if (!(glm::length(nn) > 0)) fail(src, e.line, "prism end face has zero area");
        // The given end face points outward: the solid extends behind it.
        const Vec3 d = -len * glm::normalize(nn);
        polygon(src, e, cap, false);
        std::vector<Vec3> back;
        for (auto it = cap.rbegin(); it != cap.rend(); ++it) back.push_back(*it + d);
        polygon(src, e, back, false);
        for (std::size_t i = 0; i < cap.size(); ++i) {
            const Vec3 a = cap[i], b = cap[(i + 1) % cap.size()];
            polygon(src, e, {b, a, a + d, b + d}, true);
        }
    }

    // ---- transforms ----------------------------------------------------

    /// The instances of a transform specification tokens[first..]: one for a
    /// plain transform, the product of the array sizes for -a.
    std::vector<Mat4> transforms(const Source& src, const Entity& e, std::size_t first) const {
        struct Segment {
            Mat4 m{1.0};
            int count = 1;
            bool array = false;
        };
        std::vector<Segment> segs(1);
        const auto& t = e.tokens;
        for (std::size_t k = first; k < t.size();) {
            const std::string& f = t[k];
            auto num = [&](std::size_t i, const char* what) { return number(src, e, k + i, what); };
            Mat4 a(1.0);
            if (f == "-t") {
                a = glm::translate(Mat4(1.0), Vec3(num(1, "translation"), num(2, "translation"),
                                                   num(3, "translation")));
                k += 4;
            } else if (f == "-rx" || f == "-ry" || f == "-rz") {
                const Vec3 axis = f == "-rx"   ? Vec3(1, 0, 0)
                                  : f == "-ry" ? Vec3(0, 1, 0)
                                               : Vec3(0, 0, 1);
                a = glm::rotate(Mat4(1.0), glm::radians(num(1, "angle")), axis);
                k += 2;
            } else if (f == "-s") {
                const double s = num(1, "scale factor");
                if (!(s > 0))
                    fail(src, e.line, fmt::format("scale factor {:g} must be positive", s));
                a = glm::scale(Mat4(1.0), Vec3(s));
                k += 2;
            } else if (f == "-mx" || f == "-my" || f == "-mz") {
                a = glm::scale(Mat4(1.0), f == "-mx"   ? Vec3(-1, 1, 1)
                                          : f == "-my" ? Vec3(1, -1, 1)
                                                       : Vec3(1, 1, -1));
                k += 1;
            } else if (f == "-i" || f == "-a") {
                const double c = num(1, "count");
                if (!(c >= 1 && c == std::floor(c) && c <= 1e6))
                    fail(src, e.line,
                         fmt::format("'{}' needs a positive integer count, got {}", f, t[k + 1]));
                segs.push_back({Mat4(1.0), int(c), f == "-a"});
                k += 2;
                continue;
            } else {
                fail(src, e.line, fmt::format("unknown transform argument '{}'", f));
            }
            segs.back().m = a * segs.back().m;
        }
        // Instances: every combination of the array indices; segments apply
        // in order, each raised to its index (-a) or count (-i).
        std::vector<Mat4> out{Mat4(1.0)};
        for (const Segment& s : segs) {
            std::vector<Mat4> next;
            if (!s.array) {
                Mat4 p(1.0);
                for (int i = 0; i < s.count; ++i) p = s.m * p;
                for (const Mat4& m : out) next.push_back(p * m);
            } else {
                if (double(out.size()) * s.count > 1e6)
                    fail(src, e.line, "transform array of more than a million instances");
                for (const Mat4& m : out) {
                    Mat4 p(1.0);
                    for (int i = 0; i < s.count; ++i) {
                        next.push_back(p * m);
                        p = s.m * p;
                    }
                }
            }
            out = std::move(next);
        }
        return out;
    }

    // ---- the interpreter -----------------------------------------------

    void include(const Source& src, const Entity& e) {
        if (e.tokens.size() < 2) fail(src, e.line, "'i' needs a file name");
        const std::string& file = e.tokens[1];
        if (!file.empty() && file[0] == '!')
            fail(src, e.line, "'i !command' (a command's output) is not supported");
        const std::filesystem::path path = std::filesystem::path(file).is_absolute()
                                               ? std::filesystem::path(file)
                                               : src.dir / file;
        std::error_code ec;
        if (!std::filesystem::exists(path, ec))
            fail(src, e.line, fmt::format("included file '{}' not found", path.string()));
        if (!std::filesystem::is_regular_file(path, ec))
            fail(src, e.line,
                 fmt::format("included file '{}' is not a regular file", path.string()));
        const std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
        if (canonical == src.canonical || active_.count(canonical))
            fail(src, e.line, fmt::format("include loop: '{}' includes itself", path.string()));
        const std::vector<Mat4> inst = transforms(src, e, 2);
        auto it = cache_.find(canonical);
        if (it == cache_.end()) {
            const std::optional<std::string> read = readText(path);
            if (!read)
                fail(src, e.line, fmt::format("cannot read included file '{}'", path.string()));
            const std::string& text = *read;
            if (text.find('\0') != std::string::npos)
                fail(src, e.line,
                     fmt::format("included file '{}' holds binary data, not MGF text",
                                 path.string()));
            auto s = std::make_unique<Source>(makeSource(
                text, path.string(), path.parent_path().empty() ? "." : path.parent_path()));
            it = cache_.emplace(canonical, std::move(s)).first;
        }
        const Source& inc = *it->second;
        includes_.push_back({src.name, e.line, 0, int(inst.size())});
        active_.insert(src.canonical);
        const int outer = include_;
        for (const Mat4& m : inst) {
            ++includes_.back().instance;
            // The patches of this instance name it (Patch::sourceInclude).
            const std::string c = includeChain();
            auto [at, added] = includeIndex_.emplace(c, int(scene_.includeChains.size()));
            if (added) scene_.includeChains.push_back(c);
            include_ = at->second;
            xf_.push_back(xf_.back() * m);
            run(inc, 0, inc.entities.size());
            xf_.pop_back();
        }
        include_ = outer;
        active_.erase(src.canonical);
        includes_.pop_back();
    }

    void run(const Source& src, std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) {
            const Entity& e = src.entities[k];
            const std::string& key = e.tokens[0];
            if (key == "xf") {
                if (e.tokens.size() == 1) fail(src, e.line, "'xf' closes no transform");
                std::size_t close = k + 1;
                for (int depth = 1; close < end; ++close) {
                    const auto& t = src.entities[close].tokens;
                    if (t[0] != "xf") continue;
                    depth += t.size() > 1 ? 1 : -1;
                    if (depth == 0) break;
                }
                if (close >= end)
                    fail(src, e.line, "transform 'xf' is not closed by an 'xf' in the same file");
                for (const Mat4& m : transforms(src, e, 1)) {
                    xf_.push_back(xf_.back() * m);
                    run(src, k + 1, close);
                    xf_.pop_back();
                }
                k = close;
            } else {
                entity(src, e);
            }
        }
    }

    void entity(const Source& src, const Entity& e) {
        const std::string& key = e.tokens[0];
        const auto& t = e.tokens;
        if (key == "v") {
            vtx_ = context(src, e, vertices_, unnamedVertex_, vtxName_, "vertex");
        } else if (key == "p" || key == "n") {
            arity(src, e, 3, 3, "3 numbers");
            const Vec3 x(number(src, e, 1, "coordinate"), number(src, e, 2, "coordinate"),
                         number(src, e, 3, "coordinate"));
            if (key == "p") {
                if (std::abs(x.x) > 1e100 || std::abs(x.y) > 1e100 || std::abs(x.z) > 1e100)
                    fail(src, e.line, "vertex coordinate beyond 1e100: out of range");
                vtx_->p = x;
            } else {
                vtx_->n = x;
            }
        } else if (key == "c") {
            col_ = context(src, e, colours_, unnamedColour_, colName_, "colour");
        } else if (key == "cxy") {
            arity(src, e, 2, 2, "x and y");
            const double x = number(src, e, 1, "x"), y = number(src, e, 2, "y");
            if (!(x >= 0 && y >= 0 && x + y <= 1))
                fail(src, e.line,
                     fmt::format("chromaticity ({:g}, {:g}) is not a colour (need x >= 0, y >= 0, "
                                 "x + y <= 1)",
                                 x, y));
            if (y >= kMinChromaticityY) {
                col_->xyz = cieXyToXyz(x, y);
            } else {
                // y = 0 is inside the specification's range (mgflib accepts
                // it) but has no luminance: the limit y -> 0 of the colour at
                // luminance 1, mapped into the gamut, is the grey plus the
                // most of the luminance-free direction (x, 0, 1 - x) that
                // keeps every linear RGB channel non-negative.
                warn(src, e.line,
                     fmt::format("chromaticity ({:g}, {:g}) has no luminance (y = 0): read as "
                                 "the most saturated colour of its hue",
                                 x, y));
                const Color d = xyzToLinearRgb(Vec3(x, 0.0, 1.0 - x - y));
                double s = 0;
                for (int c = 0; c < 3; ++c)
                    if (d[c] < 0) s = s == 0 ? -1.0 / d[c] : std::min(s, -1.0 / d[c]);
                const Vec3 xyz = linearRgbToXyz(Color(1.0) + s * d);
                col_->xyz = xyz / xyz.y;
            }
            col_->unusable.clear();
        } else if (key == "cspec") {
            if (t.size() < 5) fail(src, e.line, "'cspec' takes l_min l_max and at least 2 values");
            const double l0 = number(src, e, 1, "wavelength"), l1 = number(src, e, 2, "wavelength");
            if (!(l0 < l1 && l0 > 0))
                fail(src, e.line,
                     fmt::format("wavelengths {:g} {:g}: need 0 < l_min < l_max", l0, l1));
            // Negative samples are allowed: basis spectra (CIE daylight S1, S2)
            // have them. What must hold is a positive luminance where the
            // colour is used (rd, ed, cmix), checked there.
            std::vector<double> vals;
            for (std::size_t k = 3; k < t.size(); ++k)
                vals.push_back(number(src, e, k, "spectral value"));
            const Vec3 xyz = spectrumToXyz(l0, l1, vals);
            if (xyz.y > 0) {
                col_->xyz = xyz / xyz.y;
                col_->unusable.clear();
            } else {
                col_->xyz = Vec3(1.0);
                col_->unusable = fmt::format(
                    "colour '{}' (its 'cspec' at {}:{}) has no positive luminance within "
                    "380..780 nm",
                    colName_.empty() ? "unnamed" : colName_, src.name, e.line);
            }
        } else if (key == "cct") {
            arity(src, e, 1, 1, "a temperature in kelvin");
            const double k = number(src, e, 1, "temperature");
            if (!(k >= 100 && k <= 1e6))
                fail(src, e.line, fmt::format("colour temperature {:g} K outside 100..1e6 K", k));
            col_->xyz = blackbodyXyz(k);
            col_->unusable.clear();
        } else if (key == "cmix") {
            if (t.size() < 3 || t.size() % 2 == 0)
                fail(src, e.line, "'cmix' takes pairs of a weight and a colour name");
            Vec3 xyz(0.0);
            for (std::size_t k = 1; k + 1 < t.size(); k += 2) {
                const double w = number(src, e, k, "weight");
                if (w < 0) fail(src, e.line, "negative 'cmix' weight");
                auto it = colours_.find(t[k + 1]);
                if (it == colours_.end())
                    fail(src, e.line, fmt::format("colour '{}' is not defined", t[k + 1]));
                if (!it->second.unusable.empty()) fail(src, e.line, it->second.unusable);
                xyz += w * it->second.xyz;  // weights are relative luminances (Y = 1 each)
            }
            if (!(xyz.y > 0)) fail(src, e.line, "'cmix' weights sum to zero");
            col_->xyz = xyz / xyz.y;
            col_->unusable.clear();
        } else if (key == "m") {
            mat_ = context(src, e, materials_, unnamedMaterial_, matName_, "material");
        } else if (key == "sides") {
            arity(src, e, 1, 1, "1 or 2");
            if (t[1] != "1" && t[1] != "2")
                fail(src, e.line, fmt::format("'sides' must be 1 or 2, got '{}'", t[1]));
            mat_->sides = t[1] == "1" ? 1 : 2;
        } else if (key == "rd" || key == "td" || key == "ed") {
            arity(src, e, 1, 1, "one value");
            const double v = number(src, e, 1, "value");
            if (v < 0) fail(src, e.line, fmt::format("'{}' {:g} is negative", key, v));
            if (key != "td" && v > 0 && !col_->unusable.empty())
                fail(src, e.line, col_->unusable);
            if (key == "rd") {
                const std::string name = matName_.empty() ? "unnamed" : matName_;
                if (!(v < 1) && opts_.clampReflectance == 0)
                    fail(src, e.line,
                         fmt::format("material '{}': reflectance rd {:g} is not below 1 (a "
                                     "reflectance of 1 or more creates energy; "
                                     "--mgf-clamp-reflectance R reads it as R)",
                                     name, v));
                if (!(v < 1)) note(clampNotes_, src, e.line, fmt::format("'{}'", name));
                const double rd = v < 1 ? v : opts_.clampReflectance;
                rgbOf(col_->xyz, rd, kMaxChannelReflectance, src, e.line, mat_->notedGamut);
                mat_->rd = rd;
                mat_->rdXyz = col_->xyz;
            } else if (key == "ed") {
                rgbOf(col_->xyz, v, std::numeric_limits<double>::infinity(), src, e.line,
                      mat_->notedGamut);
                mat_->ed = v;
                mat_->edXyz = col_->xyz;
            } else {
                mat_->td = v;
            }
        } else if (key == "rs" || key == "ts") {
            arity(src, e, 2, 2, "a value and a roughness");
            const double v = number(src, e, 1, "value");
            number(src, e, 2, "roughness");
            if (v < 0) fail(src, e.line, fmt::format("'{}' {:g} is negative", key, v));
            (key == "rs" ? mat_->rs : mat_->ts) = v;
        } else if (key == "ir") {
            arity(src, e, 2, 2, "a real and an imaginary part");
            const double nr = number(src, e, 1, "index"), ni = number(src, e, 2, "index");
            mat_->ir = !(nr == 1 && ni == 0);
        } else if (key == "o") {
            if (t.size() > 2) fail(src, e.line, "'o' takes at most one name");
            if (t.size() == 2) {
                objects_.push_back(t[1]);
            } else {
                if (objects_.empty()) fail(src, e.line, "'o' closes no object");
                objects_.pop_back();
            }
            groupValid_ = false;
        } else if (key == "f") {
            face(src, e);
        } else if (key == "fh") {
            faceWithHoles(src, e);
        } else if (key == "sph") {
            sphere(src, e);
        } else if (key == "cyl") {
            cylinder(src, e);
        } else if (key == "cone") {
            cone(src, e);
        } else if (key == "ring") {
            ring(src, e);
        } else if (key == "torus") {
            torus(src, e);
        } else if (key == "prism") {
            prism(src, e);
        } else if (key == "i") {
            include(src, e);
        } else if (key == "ies") {
            if (!warnedIes_)
                warn(src, e.line,
                     fmt::format("IES luminaire '{}' skipped: 'ies' is not supported (convert it "
                                 "to MGF geometry with an emitting material)",
                                 t.size() > 1 ? t[1] : ""));
            warnedIes_ = true;
        } else if (warnedKeys_.insert(key).second) {
            warn(src, e.line, fmt::format("unknown MGF entity '{}' skipped", key));
        }
    }

    Scene& scene_;
    MgfOptions opts_;
    std::vector<Mat4> xf_;
    std::vector<std::string> objects_;
    struct IncludeSite {
        std::string file;
        int line = 0;
        int instance = 0, count = 1;  ///< of an array transform (-a N)
    };
    std::vector<IncludeSite> includes_;  ///< each open 'i', outermost first
    std::unordered_map<std::string, int> includeIndex_;  ///< chain -> Scene::includeChains
    int include_ = -1;  ///< Patch::sourceInclude of the polygons read now
    std::set<std::string> active_;                       ///< files being read (loop check)
    std::map<std::string, std::unique_ptr<Source>> cache_;

    std::unordered_map<std::string, Vertex> vertices_;
    Vertex unnamedVertex_;
    Vertex* vtx_ = &unnamedVertex_;
    std::string vtxName_;
    std::unordered_map<std::string, Colour> colours_;
    Colour unnamedColour_;
    Colour* col_ = &unnamedColour_;
    std::string colName_;
    std::unordered_map<std::string, MgfMaterial> materials_;
    MgfMaterial unnamedMaterial_;
    MgfMaterial* mat_ = &unnamedMaterial_;
    std::string matName_;

    std::map<std::string, std::vector<int>> created_;  ///< hrad materials by MGF name
    std::unordered_map<std::string, int> groupIndex_;
    int group_ = -1;
    bool groupValid_ = false;
    std::vector<PolygonSplitLog> splits_;  ///< by file index, for warnConcaveSplits
    std::vector<Note> gamutNotes_, droppedNotes_, sidesNotes_, clampNotes_;
    std::set<std::string> sidesNoted_;  ///< material names in sidesNotes_ (redefinitions too)
    bool warnedIes_ = false;
    std::set<std::string> warnedKeys_;
};

}  // namespace

void parseMgf(std::string_view text, const std::string& name, const std::filesystem::path& dir,
              Scene& scene, const MgfOptions& opts) {
    Reader(scene, opts).readTop(text, name, dir);
}

void loadMgf(const std::filesystem::path& path, Scene& scene, const MgfOptions& opts) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw InputError(path.string(), 0, "scene file not found");
    if (std::filesystem::is_directory(path, ec))
        throw InputError(path.string(), 0, "scene file is a directory, not a file");
    const std::optional<std::string> read = readText(path);
    if (!read) throw InputError(path.string(), 0, "cannot read scene file");
    const std::string& text = *read;
    if (text.find('\0') != std::string::npos)
        throw InputError(path.string(), 0, "binary data: not an MGF text file");
    std::filesystem::path dir = path.parent_path();
    if (dir.empty()) dir = ".";
    parseMgf(text, path.string(), dir, scene, opts);
}

}  // namespace hrad
