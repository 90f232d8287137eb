// The display mode per patch: candidates, their cost and error, the choice.
#include <hrad/core/display_mode.h>
#include <hrad/core/error.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hrad {

namespace {

// The points at which a patch's modes are compared with the solution shown,
// and the solution's radiance there.
struct PatchSamples {
    std::vector<Vec2> uv;
    std::vector<double> luminance;
    double scale = 0.0;  ///< the error's denominator
};

std::vector<PatchSamples> sampleShown(const Scene& scene, const MeshSolution& shown,
                                      const PatchFieldFn& field) {
    std::vector<PatchSamples> s(scene.patches.size());
    for (std::size_t e = 0; e < shown.size(); ++e) {
        const int p = shown.patch[e];
        if (p < 0 || std::size_t(p) >= s.size()) continue;
        const Frame& f = scene.patches[std::size_t(p)].frame;
        Vec2 c(0.0);
        const std::vector<Vec3> poly = shown.polygon(e);
        for (const Vec3& v : poly) {
            s[std::size_t(p)].uv.push_back(f.toLocal(v));
            c += s[std::size_t(p)].uv.back();
        }
        s[std::size_t(p)].uv.push_back(c / double(poly.size()));
    }
    for (std::size_t p = 0; p < s.size(); ++p)
        if (s[p].uv.empty()) {
            const Patch& patch = scene.patches[p];
            s[p].uv = patch.local;
            s[p].uv.push_back(patch.frame.toLocal(patch.centroid));
        }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t p = r.begin(); p != r.end(); ++p)
                              for (const Vec2& q : s[p].uv)
                                  s[p].luminance.push_back(luminance(field(int(p), q)));
                      });
    double total = 0.0;
    std::size_t n = 0;
    for (const PatchSamples& ps : s) {
        for (double y : ps.luminance) total += y;
        n += ps.luminance.size();
    }
    const double sceneMean = n > 0 ? total / double(n) : 0.0;
    for (PatchSamples& ps : s) {
        double sum = 0.0;
        for (double y : ps.luminance) sum += y;
        const double mean = ps.luminance.empty() ? 0.0 : sum / double(ps.luminance.size());
        ps.scale = std::max(mean, 0.01 * sceneMean);
    }
    return s;
}

// Largest luminance error of `radiance` at patch's samples of the solution
// shown, over their scale (the display tolerance's measure).
double fieldError(const PatchFieldFn& radiance, int patch, const PatchSamples& s) {
    double worst = 0.0;
    for (std::size_t k = 0; k < s.uv.size(); ++k) {
        const double y = luminance(glm::max(radiance(patch, s.uv[k]), Color(0.0)));
        worst = std::max(worst, std::abs(y - s.luminance[k]));
    }
    if (worst == 0.0) return 0.0;
    return s.scale > 0.0 ? worst / s.scale : kInf;
}

void checkChoiceOptions(const DisplayChoiceOptions& o) {
    if (!(o.tolerance >= 0.0) || !std::isfinite(o.tolerance))
        throw Error(
            fmt::format("--display-tolerance {}: must be a finite number >= 0", o.tolerance));
    if (!(o.texelCost >= 0.0) || !std::isfinite(o.texelCost))
        throw Error(fmt::format("--texel-cost {}: must be a finite number >= 0", o.texelCost));
    if (o.levels < 1 || o.levels > 16)
        throw Error(fmt::format("display levels {}: must be within 1..16", o.levels));
}

// The atlas at texel size atlas.texelSize * 2^level for every patch.
TextureAtlas bakeLevel(const Scene& scene, const PatchFieldFn& field,
                       const TextureAtlasOptions& atlas, int level) {
    const double size = atlas.texelSize * scene.diameter() * std::ldexp(1.0, level);
    const std::vector<double> sizes(scene.patches.size(), size);
    TextureAtlas a = layoutTextureAtlas(scene, sizes, atlas.gutter, atlas.pageSize);
    fillTextureAtlas(a, field);
    return a;
}

DisplayCandidate textureCandidate(const Scene& scene, const TextureAtlas& a, int patch,
                                  const PatchSamples& s, double texelCost, int level) {
    DisplayCandidate c;
    c.mode = DisplayMode::Texture;
    c.level = level;
    c.triangles = scene.patches[std::size_t(patch)].vertices.size() - 2;
    c.texels = a.charts[std::size_t(patch)].texels();
    c.cost = double(c.triangles) + texelCost * double(c.texels);
    c.error = fieldError([&a](int p, Vec2 uv) { return a.bicubic(p, uv); }, patch, s);
    return c;
}

}  // namespace

std::string_view displayModeName(DisplayMode m) {
    switch (m) {
        case DisplayMode::Vertex:
            return "vertex";
        case DisplayMode::Texture:
            return "texture";
        case DisplayMode::HigherOrder:
            return "higher_order";
    }
    return "?";
}

double DisplayPlan::cost() const {
    double c = 0.0;
    for (const DisplayCandidate& d : chosen) c += d.cost;
    return c;
}
std::size_t DisplayPlan::triangles() const {
    std::size_t n = 0;
    for (const DisplayCandidate& d : chosen) n += d.triangles;
    return n;
}
std::size_t DisplayPlan::texels() const {
    std::size_t n = 0;
    for (const DisplayCandidate& d : chosen) n += d.texels;
    return n;
}
std::size_t DisplayPlan::nodes() const {
    std::size_t n = 0;
    for (const DisplayCandidate& d : chosen) n += d.nodes;
    return n;
}
std::size_t DisplayPlan::count(DisplayMode m) const {
    return std::size_t(std::count_if(chosen.begin(), chosen.end(),
                                     [m](const DisplayCandidate& d) { return d.mode == m; }));
}

ShadeFn DisplayPlan::shade(const Scene& scene, ShadeFn vertexShade) const {
    return [this, &scene, vertex = std::move(vertexShade)](int patch, Vec3 point) {
        const DisplayCandidate& d = chosen[std::size_t(patch)];
        if (d.mode == DisplayMode::Vertex) return vertex(patch, point);
        const Vec2 uv = scene.patches[std::size_t(patch)].frame.toLocal(point);
        if (d.mode == DisplayMode::HigherOrder)
            return glm::max(higherOrder[std::size_t(d.level)].radiance(patch, uv), Color(0.0));
        return glm::max(levels[std::size_t(d.level)].bicubic(patch, uv), Color(0.0));
    };
}

nlohmann::json DisplayPlan::toJson() const {
    nlohmann::json modes = nlohmann::json::array(), lv = nlohmann::json::array(),
                   ho = nlohmann::json::array(), errors = nlohmann::json::array(),
                   costs = nlohmann::json::array();
    double worst = 0.0;
    for (const DisplayCandidate& d : chosen) {
        errors.push_back(std::isfinite(d.error) ? nlohmann::json(d.error) : nlohmann::json());
        costs.push_back(d.cost);
        modes.push_back(std::string(displayModeName(d.mode)));
        lv.push_back(d.mode == DisplayMode::Texture ? d.level : -1);
        ho.push_back(d.mode == DisplayMode::HigherOrder ? d.level : -1);
        worst = std::max(worst, d.error);
    }
    return {{"patches",
             {{"vertex", count(DisplayMode::Vertex)},
              {"texture", count(DisplayMode::Texture)},
              {"higher_order", count(DisplayMode::HigherOrder)}}},
            {"triangles", triangles()},
            {"texels", texels()},
            {"nodes", nodes()},
            {"texel_cost", texelCost},
            {"cost", cost()},
            {"max_error", std::isfinite(worst) ? nlohmann::json(worst) : nlohmann::json()},
            {"modes", modes},
            {"texture_levels", lv},
            {"higher_order_displays", ho},
            {"errors", errors},
            {"costs", costs}};
}

PatchFieldFn patchRadiance(const Scene& scene, std::function<Color(int, Vec2)> inside) {
    return [&scene, inside = std::move(inside)](int patch, Vec2 uv) {
        const Patch& p = scene.patches[std::size_t(patch)];
        auto at = [&](Vec2 q) { return inside(patch, q) * kInvPi; };
        const Vec2 c = closestPointInConvex2d(p.local, uv);
        if (c == uv) return at(uv);
        // Outside: the value at the nearest point, continued by the slope
        // across it (f(c) - f(mirror of uv through c)), so that a linear
        // field stays linear in the gutter and bicubic filtering stays exact.
        return 2.0 * at(c) - at(closestPointInConvex2d(p.local, 2.0 * c - uv));
    };
}

PatchFieldFn solutionRadiance(const Scene& scene, const SolutionField& field, bool smooth) {
    return patchRadiance(scene, [&scene, &field, smooth](int patch, Vec2 q) {
        const Vec3 x = scene.patches[std::size_t(patch)].frame.toWorld(q);
        return smooth ? field.smooth(patch, x) : field.flat(patch, x);
    });
}

std::vector<std::size_t> trianglesPerPatch(const Scene& scene, const MeshSolution& shown) {
    std::vector<std::size_t> t(scene.patches.size(), 0);
    for (std::size_t e = 0; e < shown.size(); ++e) {
        const std::size_t k = shown.cornerOffset[e + 1] - shown.cornerOffset[e];
        const int p = shown.patch[e];
        if (p >= 0 && std::size_t(p) < t.size() && k >= 3) t[std::size_t(p)] += k - 2;
    }
    return t;
}

DisplayPlan vertexDisplay(const Scene& scene, const MeshSolution& shown, double texelCost) {
    DisplayPlan plan;
    plan.texelCost = texelCost;
    for (std::size_t t : trianglesPerPatch(scene, shown)) {
        DisplayCandidate c;
        c.triangles = t;
        c.cost = double(t);
        plan.chosen.push_back(c);
    }
    return plan;
}

DisplayPlan textureDisplay(const Scene& scene, const MeshSolution& shown, const PatchFieldFn& field,
                           const TextureAtlasOptions& atlas, double texelCost,
                           const PatchFieldFn& textureField) {
    checkTextureAtlasOptions(atlas);
    checkChoiceOptions({0.0, texelCost, 1});
    DisplayPlan plan;
    plan.texelCost = texelCost;
    plan.levels.push_back(bakeLevel(scene, textureField ? textureField : field, atlas, 0));
    const std::vector<PatchSamples> samples = sampleShown(scene, shown, field);
    plan.chosen.resize(scene.patches.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, scene.patches.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t p = r.begin(); p != r.end(); ++p)
                              plan.chosen[p] = textureCandidate(scene, plan.levels[0], int(p),
                                                                samples[p], texelCost, 0);
                      });
    return plan;
}

DisplayPlan higherOrderDisplay(const Scene& scene, const MeshSolution& shown,
                               const PatchFieldFn& field, HigherOrderDisplay higherOrder,
                               double texelCost) {
    checkChoiceOptions({0.0, texelCost, 1});
    const HigherOrderDisplay& ho = higherOrder;
    if (ho.triangles.size() != scene.patches.size() || ho.nodes.size() != scene.patches.size())
        throw Error(fmt::format("higher-order display: {} and {} patch costs for {} patches",
                                ho.triangles.size(), ho.nodes.size(), scene.patches.size()));
    DisplayPlan plan = vertexDisplay(scene, shown, texelCost);
    const std::vector<PatchSamples> samples = sampleShown(scene, shown, field);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, scene.patches.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t p = r.begin(); p != r.end(); ++p) {
                              if (ho.triangles[p] == 0) continue;
                              DisplayCandidate& c = plan.chosen[p];
                              c.mode = DisplayMode::HigherOrder;
                              c.level = 0;
                              c.triangles = ho.triangles[p];
                              c.nodes = ho.nodes[p];
                              c.cost = double(c.triangles) + texelCost * double(c.nodes);
                              c.error = fieldError(ho.radiance, int(p), samples[p]);
                          }
                      });
    plan.higherOrder.push_back(std::move(higherOrder));
    return plan;
}

DisplayPlan chooseDisplayModes(const Scene& scene, const MeshSolution& shown,
                               const PatchFieldFn& field, const TextureAtlasOptions& atlas,
                               const DisplayChoiceOptions& options,
                               std::vector<HigherOrderDisplay> higherOrder,
                               const PatchFieldFn& textureField) {
    checkTextureAtlasOptions(atlas);
    checkChoiceOptions(options);
    DisplayPlan plan = vertexDisplay(scene, shown, options.texelCost);
    const std::vector<PatchSamples> samples = sampleShown(scene, shown, field);
    for (std::size_t k = 0; k < higherOrder.size(); ++k) {
        const HigherOrderDisplay& ho = higherOrder[k];
        if (ho.triangles.size() != scene.patches.size() ||
            ho.nodes.size() != scene.patches.size())
            throw Error(fmt::format("higher-order display {}: {} and {} patch costs for {} patches",
                                    k, ho.triangles.size(), ho.nodes.size(),
                                    scene.patches.size()));
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, scene.patches.size()),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t p = r.begin(); p != r.end(); ++p) {
                                  if (ho.triangles[p] == 0) continue;
                                  DisplayCandidate c;
                                  c.mode = DisplayMode::HigherOrder;
                                  c.level = int(k);
                                  c.triangles = ho.triangles[p];
                                  c.nodes = ho.nodes[p];
                                  c.cost = double(c.triangles) +
                                           options.texelCost * double(c.nodes);
                                  if (!(c.cost < plan.chosen[p].cost)) continue;
                                  c.error = fieldError(ho.radiance, int(p), samples[p]);
                                  if (c.error <= options.tolerance) plan.chosen[p] = c;
                              }
                          });
    }
    plan.higherOrder = std::move(higherOrder);
    for (int level = 0; level < options.levels; ++level) {
        plan.levels.push_back(bakeLevel(scene, textureField ? textureField : field, atlas, level));
        const TextureAtlas& a = plan.levels.back();
        bool coarser = false;  // a chart above 2 x 2 texels: the next level differs
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, scene.patches.size()),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t p = r.begin(); p != r.end(); ++p) {
                                  const DisplayCandidate c = textureCandidate(
                                      scene, a, int(p), samples[p], options.texelCost, level);
                                  if (c.error <= options.tolerance && c.cost < plan.chosen[p].cost)
                                      plan.chosen[p] = c;
                              }
                          });
        for (const TextureChart& c : a.charts) coarser = coarser || c.nx > 2 || c.ny > 2;
        if (!coarser) break;
    }
    // Free the atlases no patch uses.
    std::vector<bool> used(plan.levels.size(), false);
    for (const DisplayCandidate& d : plan.chosen)
        if (d.mode == DisplayMode::Texture) used[std::size_t(d.level)] = true;
    for (std::size_t k = 0; k < used.size(); ++k)
        if (!used[k]) plan.levels[k] = TextureAtlas{};
    return plan;
}

}  // namespace hrad
