// Lagrange cells evaluated at points of their patches (lagrange_field.h).
#include <hrad/core/error.h>
#include <hrad/core/lagrange_field.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace hrad {

namespace {

// Monomials s^a t^b of a cell: a, b <= p on a quad, a + b <= p on a triangle.
int monomials(bool quad, int p, Vec2 st, double* m) {
    int n = 0;
    for (int b = 0; b <= p; ++b)
        for (int a = 0; a <= (quad ? p : p - b); ++a)
            m[n++] = std::pow(st.x, a) * std::pow(st.y, b);
    return n;
}

constexpr int kMaxNodes = 16;

// The inverse of the Vandermonde matrix of a cell's nodes (row-major,
// node-indexed columns): coefficients = inverse * node values.
std::vector<double> inverseVandermonde(bool quad, int p) {
    const int n = quad ? (p + 1) * (p + 1) : (p + 1) * (p + 2) / 2;
    std::vector<double> a(std::size_t(n * n)), inv(std::size_t(n * n), 0.0);
    for (int j = 0; j <= p; ++j)
        for (int i = 0; i <= (quad ? p : p - j); ++i) {
            const int v = quad ? lagrangeQuadNode(i, j, p) : lagrangeTriangleNode(i, j, p);
            const Vec2 st = quad ? Vec2(-1.0 + 2.0 * i / p, -1.0 + 2.0 * j / p)
                                 : Vec2(double(i) / p, double(j) / p);
            monomials(quad, p, st, a.data() + std::size_t(v * n));
        }
    for (int k = 0; k < n; ++k) inv[std::size_t(k * n + k)] = 1.0;
    // Gauss-Jordan with partial pivoting on A (rows nodes, columns monomials);
    // A c = values, so c = A^-1 values.
    for (int col = 0; col < n; ++col) {
        int piv = col;
        for (int r = col + 1; r < n; ++r)
            if (std::abs(a[std::size_t(r * n + col)]) > std::abs(a[std::size_t(piv * n + col)]))
                piv = r;
        for (int c = 0; c < n; ++c) {
            std::swap(a[std::size_t(col * n + c)], a[std::size_t(piv * n + c)]);
            std::swap(inv[std::size_t(col * n + c)], inv[std::size_t(piv * n + c)]);
        }
        const double d = a[std::size_t(col * n + col)];
        for (int c = 0; c < n; ++c) {
            a[std::size_t(col * n + c)] /= d;
            inv[std::size_t(col * n + c)] /= d;
        }
        for (int r = 0; r < n; ++r) {
            if (r == col) continue;
            const double f = a[std::size_t(r * n + col)];
            if (f == 0.0) continue;
            for (int c = 0; c < n; ++c) {
                a[std::size_t(r * n + c)] -= f * a[std::size_t(col * n + c)];
                inv[std::size_t(r * n + c)] -= f * inv[std::size_t(col * n + c)];
            }
        }
    }
    return inv;
}

const DataArray* findArray(const std::vector<DataArray>& arrays, const char* name) {
    for (const DataArray& d : arrays)
        if (d.name == name) return &d;
    return nullptr;
}

}  // namespace

LagrangeField::LagrangeField(const Scene& scene, const LagrangeMesh& mesh)
    : scene_(&scene), degree_(mesh.degree), patches_(scene.patches.size()) {
    if (degree_ < 1 || degree_ > 3)
        throw Error(fmt::format("Lagrange cells of degree {}: only 1..3 are read", degree_));
    const DataArray* patchId = findArray(mesh.cellData, "patch_id");
    const DataArray* value = findArray(mesh.pointData, "radiosity");
    if (mesh.cellCount() > 0 && (!patchId || !value || value->components != 3))
        throw Error("Lagrange cells without cell data patch_id or point data radiosity");
    const int p = degree_;
    const std::vector<double> invQuad = inverseVandermonde(true, p),
                              invTri = inverseVandermonde(false, p);
    for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
        const double id = patchId->values[c];
        if (!(id >= 0.0) || id >= double(patches_.size()))
            throw Error(fmt::format("Lagrange cell {}: patch_id {} out of range", c, id));
        const int patch = int(id);
        const Frame& f = scene.patches[std::size_t(patch)].frame;
        Cell cell;
        cell.quad = mesh.quad[c] != 0;
        const int n = cell.quad ? (p + 1) * (p + 1) : (p + 1) * (p + 2) / 2;
        const std::uint32_t first = mesh.offsets[c];
        if (mesh.offsets[c + 1] - first != std::uint32_t(n))
            throw Error(fmt::format("Lagrange cell {}: {} nodes, degree {} needs {}", c,
                                    mesh.offsets[c + 1] - first, p, n));
        cell.lo = Vec2(kInf);
        cell.hi = Vec2(-kInf);
        for (int k = 0; k < (cell.quad ? 4 : 3); ++k) {
            cell.corner[k] = f.toLocal(mesh.points[mesh.connectivity[first + std::uint32_t(k)]]);
            cell.lo = glm::min(cell.lo, cell.corner[k]);
            cell.hi = glm::max(cell.hi, cell.corner[k]);
        }
        const std::vector<double>& inv = cell.quad ? invQuad : invTri;
        cell.coef = coef_.size();
        for (int m = 0; m < n; ++m) {
            Color s(0.0);
            for (int v = 0; v < n; ++v) {
                const std::size_t node = mesh.connectivity[first + std::uint32_t(v)];
                const Color b(value->values[3 * node], value->values[3 * node + 1],
                              value->values[3 * node + 2]);
                s += inv[std::size_t(m * n + v)] * b;
            }
            coef_.push_back(s);
        }
        patches_[std::size_t(patch)].cells.push_back(int(cells_.size()));
        patches_[std::size_t(patch)].triangles += cell.quad ? 2 : 1;
        patches_[std::size_t(patch)].nodes += std::size_t(n);
        cells_.push_back(cell);
    }
    // A uniform grid of buckets over each patch's cells.
    for (PatchCells& pc : patches_) {
        if (pc.cells.empty()) continue;
        pc.lo = Vec2(kInf);
        pc.hi = Vec2(-kInf);
        for (int c : pc.cells) {
            pc.lo = glm::min(pc.lo, cells_[std::size_t(c)].lo);
            pc.hi = glm::max(pc.hi, cells_[std::size_t(c)].hi);
        }
        const int g = std::max(1, int(std::ceil(std::sqrt(double(pc.cells.size())))));
        pc.nx = pc.ny = g;
        pc.bucket.assign(std::size_t(g * g), {});
        const Vec2 ext = glm::max(pc.hi - pc.lo, Vec2(1e-300));
        auto index = [&](double x, double lo, double e) {
            return std::clamp(int((x - lo) / e * g), 0, g - 1);
        };
        for (int c : pc.cells) {
            const Cell& cell = cells_[std::size_t(c)];
            const int x0 = index(cell.lo.x, pc.lo.x, ext.x), x1 = index(cell.hi.x, pc.lo.x, ext.x);
            const int y0 = index(cell.lo.y, pc.lo.y, ext.y), y1 = index(cell.hi.y, pc.lo.y, ext.y);
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) pc.bucket[std::size_t(y * g + x)].push_back(c);
        }
    }
}

bool LagrangeField::covers(int patch) const {
    return patch >= 0 && std::size_t(patch) < patches_.size() &&
           !patches_[std::size_t(patch)].cells.empty();
}

std::size_t LagrangeField::cells(int patch) const {
    return covers(patch) ? patches_[std::size_t(patch)].cells.size() : 0;
}

std::size_t LagrangeField::triangles(int patch) const {
    return covers(patch) ? patches_[std::size_t(patch)].triangles : 0;
}

std::size_t LagrangeField::nodes(int patch) const {
    return covers(patch) ? patches_[std::size_t(patch)].nodes : 0;
}

Vec2 LagrangeField::param(const Cell& c, Vec2 uv) const {
    if (!c.quad) {
        const Vec2 e1 = c.corner[1] - c.corner[0], e2 = c.corner[2] - c.corner[0];
        const Vec2 d = uv - c.corner[0];
        const double det = e1.x * e2.y - e1.y * e2.x;
        return Vec2((d.x * e2.y - d.y * e2.x) / det, (e1.x * d.y - e1.y * d.x) / det);
    }
    // Newton on the bilinear map x(s, t) = sum of corners * (1 -+ s)(1 -+ t) / 4.
    Vec2 st(0.0);
    for (int it = 0; it < 12; ++it) {
        const double s = st.x, t = st.y;
        const Vec2 x = 0.25 * ((1 - s) * (1 - t) * c.corner[0] + (1 + s) * (1 - t) * c.corner[1] +
                               (1 + s) * (1 + t) * c.corner[2] + (1 - s) * (1 + t) * c.corner[3]);
        const Vec2 ds = 0.25 * ((1 - t) * (c.corner[1] - c.corner[0]) +
                                (1 + t) * (c.corner[2] - c.corner[3]));
        const Vec2 dt = 0.25 * ((1 - s) * (c.corner[3] - c.corner[0]) +
                                (1 + s) * (c.corner[2] - c.corner[1]));
        const double det = ds.x * dt.y - ds.y * dt.x;
        if (det == 0.0) break;
        const Vec2 r = uv - x;
        const Vec2 step((r.x * dt.y - r.y * dt.x) / det, (ds.x * r.y - ds.y * r.x) / det);
        st += step;
        if (std::abs(step.x) + std::abs(step.y) < 1e-13) break;
    }
    return st;
}

bool LagrangeField::inside(const Cell& c, Vec2 st) const {
    constexpr double eps = 1e-9;
    if (c.quad) return std::abs(st.x) <= 1.0 + eps && std::abs(st.y) <= 1.0 + eps;
    return st.x >= -eps && st.y >= -eps && st.x + st.y <= 1.0 + eps;
}

Color LagrangeField::evaluate(const Cell& c, Vec2 st) const {
    double m[kMaxNodes];
    const int n = monomials(c.quad, degree_, st, m);
    Color b(0.0);
    for (int k = 0; k < n; ++k) b += m[k] * coef_[c.coef + std::size_t(k)];
    return b;
}

std::optional<Color> LagrangeField::radiosity(int patch, Vec2 uv) const {
    if (!covers(patch)) return std::nullopt;
    const PatchCells& pc = patches_[std::size_t(patch)];
    const Vec2 ext = glm::max(pc.hi - pc.lo, Vec2(1e-300));
    const int x = std::clamp(int((uv.x - pc.lo.x) / ext.x * pc.nx), 0, pc.nx - 1);
    const int y = std::clamp(int((uv.y - pc.lo.y) / ext.y * pc.ny), 0, pc.ny - 1);
    for (int ci : pc.bucket[std::size_t(y * pc.nx + x)]) {
        const Cell& c = cells_[std::size_t(ci)];
        const Vec2 st = param(c, uv);
        if (inside(c, st)) return evaluate(c, st);
    }
    // Off every cell (rounding at an edge, or outside the patch): the nearest
    // cell's value at its clamped parameters.
    double best = kInf;
    Color value(0.0);
    for (int ci : pc.cells) {
        const Cell& c = cells_[std::size_t(ci)];
        Vec2 st = param(c, uv);
        if (c.quad) {
            st = glm::clamp(st, Vec2(-1.0), Vec2(1.0));
        } else {
            st = glm::max(st, Vec2(0.0));
            if (st.x + st.y > 1.0) st /= st.x + st.y;
        }
        const Vec2 q = glm::clamp(uv, c.lo, c.hi);  // a cheap distance bound
        const double d = glm::length(q - uv) + (inside(c, param(c, uv)) ? 0.0 : 1e-300);
        if (d < best) {
            best = d;
            value = evaluate(c, st);
        }
    }
    return value;
}

}  // namespace hrad
