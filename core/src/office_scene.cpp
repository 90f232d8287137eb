// The cluttered office of the clustering scaling experiments (issue 11): an
// open-plan room of workstations, each a desk with a drawer pedestal and
// handles, a chair of legs, seat and back turned at a random angle, a shelf
// with books, a monitor, a desk lamp and papers, lit by one ceiling panel per
// workstation. Every part is a small box, so the scene has many small
// polygons near each other, which is what clustering has to cope with.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/sampling.h>

#include <cmath>

namespace hrad {

namespace {

enum OfficeMaterial {
    kWall,
    kFloor,
    kCeiling,
    kLight,
    kWood,
    kMetal,
    kFabric,
    kScreen,
    kPaper,
    kBook
};
constexpr int kBookColours = 4;

/// Where a piece of furniture stands: its origin on the floor and its turn
/// about the vertical axis.
struct Placement {
    Vec3 origin{0.0};
    double yaw = 0.0;
    Vec3 toWorld(Vec3 p) const {
        const double c = std::cos(yaw), s = std::sin(yaw);
        return origin + Vec3(c * p.x + s * p.z, p.y, -s * p.x + c * p.z);
    }
};

class OfficeBuilder {
  public:
    explicit OfficeBuilder(Scene& s) : s_(s) {}

    /// A box from lo to hi in the placement's frame, faces outward; without
    /// its bottom face where it stands on something (`bottom` false).
    void box(const Placement& at, Vec3 lo, Vec3 hi, int material, int group, bool bottom = true) {
        Vec3 c[8];
        for (int k = 0; k < 8; ++k)
            c[k] = at.toWorld(Vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z));
        // -x, +x, -y, +y, -z, +z, each counter-clockwise seen from outside.
        const int f[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
        for (int i = 0; i < 6; ++i) {
            if (i == 2 && !bottom) continue;
            s_.addPatch({c[f[i][0]], c[f[i][1]], c[f[i][2]], c[f[i][3]]}, material, group);
        }
    }

    /// The quad o, o + u, o + u + v, o + v (normal u x v).
    void quad(Vec3 o, Vec3 u, Vec3 v, int material, int group) {
        s_.addPatch({o, o + u, o + u + v, o + v}, material, group);
    }

    int group(const char* name) {
        for (std::size_t g = 0; g < s_.groups.size(); ++g)
            if (s_.groups[g] == name) return int(g);
        s_.groups.push_back(name);
        return int(s_.groups.size()) - 1;
    }

  private:
    Scene& s_;
};

constexpr double kCell = 3.2;    // workstation pitch (m)
constexpr double kHeight = 2.8;  // room height (m)

/// Polygons of the room shell (floor, ceiling, four walls).
constexpr int kShellPolygons = 6;

/// The ceiling panel, desk, pedestal, chair, shelf, monitor and lamp of one
/// workstation in cell (x0, z0), drawn from rng; returns the desk's
/// placement. Its polygon count varies with the books rng chooses.
Placement addWorkstation(OfficeBuilder& b, Rng& rng, double x0, double z0) {
    const int gLight = b.group("light"), gDesk = b.group("desk"), gChair = b.group("chair"),
              gShelf = b.group("shelf"), gBooks = b.group("books"), gMonitor = b.group("monitor"),
              gLamp = b.group("lamp");
    auto jitter = [&](double a) { return (2.0 * rng.uniform() - 1.0) * a; };
    // Ceiling panel over the desk, 5 cm under the ceiling, facing down.
    {
        const double lx = x0 + 1.0 + jitter(0.1), lz = z0 + 1.0 + jitter(0.1);
        b.quad({lx, kHeight - 0.05, lz}, {0.6, 0, 0}, {0, 0, 1.2}, kLight, gLight);
    }
    // Desk 1.6 x 0.8 at 0.74 on four legs, turned a little.
    const Placement desk{{x0 + 0.8 + jitter(0.15), 0.0, z0 + 0.9 + jitter(0.15)}, jitter(0.12)};
    const double dw = 1.6, dd = 0.8, dh = 0.74, top = 0.03, leg = 0.04;
    b.box(desk, {0, dh - top, 0}, {dw, dh, dd}, kWood, gDesk);
    for (int i = 0; i < 4; ++i) {
        const double lx = i & 1 ? dw - 0.05 - leg : 0.05, lz = i & 2 ? dd - 0.05 - leg : 0.05;
        b.box(desk, {lx, 0, lz}, {lx + leg, dh - top, lz + leg}, kMetal, gDesk, false);
    }
    // Pedestal of three drawers under the right end, each with a handle.
    const double px0 = dw - 0.5, px1 = dw - 0.1, pz0 = 0.1, pz1 = dd - 0.1, ph = dh - top - 0.02;
    b.box(desk, {px0, 0, pz0}, {px1, ph, pz1}, kWood, gDesk, false);
    for (int k = 0; k < 3; ++k) {
        const double y0 = 0.03 + k * ph / 3.0, y1 = y0 + ph / 3.0 - 0.04;
        b.box(desk, {px0 + 0.01, y0, pz0 - 0.02}, {px1 - 0.01, y1, pz0}, kWood, gDesk);
        const double hy = 0.5 * (y0 + y1), hx = 0.5 * (px0 + px1);
        b.box(desk, {hx - 0.06, hy - 0.01, pz0 - 0.045}, {hx + 0.06, hy + 0.01, pz0 - 0.02}, kMetal,
              gDesk);
    }
    // Monitor on a stand at the back of the desk, and a lamp at its left.
    b.box(desk, {0.55, dh, 0.55}, {0.75, dh + 0.01, 0.7}, kMetal, gMonitor, false);
    b.box(desk, {0.63, dh + 0.01, 0.63}, {0.67, dh + 0.15, 0.66}, kMetal, gMonitor, false);
    b.box(desk, {0.35, dh + 0.12, 0.66}, {0.95, dh + 0.47, 0.69}, kScreen, gMonitor);
    b.box(desk, {0.1, dh, 0.55}, {0.22, dh + 0.02, 0.67}, kMetal, gLamp, false);
    b.box(desk, {0.15, dh + 0.02, 0.6}, {0.17, dh + 0.4, 0.62}, kMetal, gLamp, false);
    b.box(desk, {0.08, dh + 0.4, 0.5}, {0.24, dh + 0.48, 0.66}, kMetal, gLamp);
    // Chair in front of the desk, turned at random: four legs, seat, back.
    const Placement chair{desk.toWorld({0.8 + jitter(0.2), 0.0, -0.45 + jitter(0.1)}),
                          desk.yaw + jitter(kPi)};
    const double cs = 0.45, sh = 0.45, cl = 0.03;
    for (int i = 0; i < 4; ++i) {
        const double lx = i & 1 ? cs - cl : 0.0, lz = i & 2 ? cs - cl : 0.0;
        b.box(chair, {lx - 0.5 * cs, 0, lz - 0.5 * cs},
              {lx + cl - 0.5 * cs, sh, lz + cl - 0.5 * cs}, kMetal, gChair, false);
    }
    b.box(chair, {-0.5 * cs, sh, -0.5 * cs}, {0.5 * cs, sh + 0.05, 0.5 * cs}, kFabric, gChair);
    b.box(chair, {-0.5 * cs, sh + 0.05, 0.5 * cs - 0.04}, {0.5 * cs, sh + 0.5, 0.5 * cs}, kFabric,
          gChair, false);
    // Shelf at the back of the cell: two sides, four boards, books standing
    // on the middle two over part of their width.
    const Placement shelf{{x0 + 0.4 + jitter(0.2), 0.0, z0 + kCell - 0.45}, 0.0};
    const double sw = 1.2, sd = 0.35, sH = 1.8, side = 0.02, board = 0.02;
    b.box(shelf, {0, 0, 0}, {side, sH, sd}, kWood, gShelf, false);
    b.box(shelf, {sw - side, 0, 0}, {sw, sH, sd}, kWood, gShelf, false);
    for (int k = 0; k < 4; ++k) {
        const double y = 0.1 + k * 0.55;
        b.box(shelf, {side, y, 0}, {sw - side, y + board, sd}, kWood, gShelf);
        if (k == 0 || k == 3) continue;
        double x = side + 0.01 + 0.1 * rng.uniform();
        const double end = x + (0.4 + 0.5 * rng.uniform()) * (sw - 2 * side - 0.12);
        while (true) {
            const double t = 0.02 + 0.04 * rng.uniform(), hgt = 0.2 + 0.12 * rng.uniform();
            if (x + t > end) break;
            const double depth = 0.15 + 0.1 * rng.uniform();
            const int colour = kBook + int(rng.uniform() * kBookColours) % kBookColours;
            b.box(shelf, {x, y + board, 0.02}, {x + t, y + board + hgt, 0.02 + depth}, colour,
                  gBooks, false);
            x += t + 0.002 + 0.01 * rng.uniform();
        }
    }
    return desk;
}

/// Appends the patches of `from` to `to`, groups matched by name.
void append(Scene& to, const Scene& from) {
    OfficeBuilder b(to);
    for (const Patch& p : from.patches)
        to.addPatch(p.vertices, p.material, b.group(from.groups[std::size_t(p.group)].c_str()));
}

}  // namespace

Scene officeScene(int polygons, std::uint64_t seed) {
    HRAD_ASSERT(polygons >= kOfficeMinPolygons && polygons <= kOfficeMaxPolygons,
                "officeScene: {} polygons outside [{}, {}]", polygons, kOfficeMinPolygons,
                kOfficeMaxPolygons);
    Scene s;
    s.materials.push_back(Material{"wall", Color(0.7), Color(0.0)});
    s.materials.push_back(Material{"floor", Color(0.35, 0.33, 0.3), Color(0.0)});
    s.materials.push_back(Material{"ceiling", Color(0.8), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(8.0)});
    s.materials.push_back(Material{"wood", Color(0.55, 0.4, 0.25), Color(0.0)});
    s.materials.push_back(Material{"metal", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"fabric", Color(0.15, 0.25, 0.55), Color(0.0)});
    s.materials.push_back(Material{"screen", Color(0.04), Color(0.0)});
    s.materials.push_back(Material{"paper", Color(0.85), Color(0.0)});
    s.materials.push_back(Material{"book red", Color(0.6, 0.12, 0.1), Color(0.0)});
    s.materials.push_back(Material{"book green", Color(0.15, 0.45, 0.2), Color(0.0)});
    s.materials.push_back(Material{"book blue", Color(0.12, 0.2, 0.55), Color(0.0)});
    s.materials.push_back(Material{"book yellow", Color(0.75, 0.65, 0.2), Color(0.0)});
    // Workstations until the next would pass the polygon count, in cells
    // taken ring by ring so that the room stays square.
    Rng rng(seed, 0x6f6666696365ULL);
    Scene stations;
    std::vector<Placement> desks;
    std::vector<Vec3> cells;
    while (true) {
        const int i = int(cells.size());
        const int ring = int(std::sqrt(double(i)));
        const int j = i - ring * ring;
        const Vec3 cell(kCell * (j <= ring ? j : ring), 0.0,
                        kCell * (j <= ring ? ring : 2 * ring - j));
        Scene one;
        OfficeBuilder ob(one);
        Rng r = rng;
        const Placement desk = addWorkstation(ob, r, cell.x, cell.z);
        if (i > 0 && int(stations.patches.size() + one.patches.size()) + kShellPolygons > polygons)
            break;
        append(stations, one);
        rng = r;
        desks.push_back(desk);
        cells.push_back(cell);
    }
    double w = 0.0, d = 0.0;
    for (const Vec3& c : cells) {
        w = std::max(w, c.x + kCell);
        d = std::max(d, c.z + kCell);
    }
    const double h = kHeight;
    OfficeBuilder b(s);
    const int gRoom = b.group("room");
    b.quad({0, 0, 0}, {0, 0, d}, {w, 0, 0}, kFloor, gRoom);
    b.quad({0, h, 0}, {w, 0, 0}, {0, 0, d}, kCeiling, gRoom);
    b.quad({0, 0, 0}, {w, 0, 0}, {0, h, 0}, kWall, gRoom);
    b.quad({0, 0, d}, {0, h, 0}, {w, 0, 0}, kWall, gRoom);
    b.quad({0, 0, 0}, {0, h, 0}, {0, 0, d}, kWall, gRoom);
    b.quad({w, 0, 0}, {0, 0, d}, {0, h, 0}, kWall, gRoom);
    append(s, stations);
    // Sheets of paper in piles on the desks (one quad each, 2 mm apart) make
    // up the exact count.
    const int gPaper = b.group("paper");
    for (int k = 0; int(s.patches.size()) < polygons; ++k) {
        const Placement& desk = desks[std::size_t(k) % desks.size()];
        const double y = 0.74 + 0.002 * (k / int(desks.size()) + 1);
        const double px = 0.9 + 0.3 * rng.uniform(), pz = 0.1 + 0.15 * rng.uniform();
        const Vec3 o = desk.toWorld({px, y, pz});
        b.quad(o, desk.toWorld({px, y, pz + 0.297}) - o, desk.toWorld({px + 0.21, y, pz}) - o,
               kPaper, gPaper);
    }
    s.files.push_back(fmt::format("office-{} seed {} (built-in)", polygons, seed));
    return s;
}

}  // namespace hrad
