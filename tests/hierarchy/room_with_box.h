// A closed room with a box on its floor, shared by the hierarchy tests: small
// enough to solve in a second, with a contact, shadows and a hole-filling
// light.
#pragma once

#include <hrad/core/scene.h>

namespace hrad::test {

inline void addQuad(Scene& s, Vec3 o, Vec3 u, Vec3 v, int material) {
    s.addPatch({o, o + u, o + u + v, o + v}, material);
}

/// A closed room of side 1 with a light filling a hole in the ceiling (the
/// ceiling is four quads around it, as in the Cornell box) and a box
/// [0.2, 0.5] x [0, 0.3] x [0.2, 0.5] standing on the floor (patch 0): every
/// normal faces into the room.
inline Scene closedRoomWithBox() {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.7, 0.6, 0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(5.0)});
    s.materials.push_back(Material{"box", Color(0.4, 0.6, 0.8), Color(0.0)});
    const double a = 1.0;
    addQuad(s, {0, 0, 0}, {0, 0, a}, {a, 0, 0}, 0);  // floor y = 0, normal +y
    addQuad(s, {0, 0, 0}, {a, 0, 0}, {0, a, 0}, 0);  // z = 0, normal +z
    addQuad(s, {0, 0, a}, {0, a, 0}, {a, 0, 0}, 0);  // z = a, normal -z
    addQuad(s, {0, 0, 0}, {0, a, 0}, {0, 0, a}, 0);  // x = 0, normal +x
    addQuad(s, {a, 0, 0}, {0, 0, a}, {0, a, 0}, 0);  // x = a, normal -x
    // Ceiling y = a, normal -y, around the light [0.35, 0.65]^2.
    const double l0 = 0.35, l1 = 0.65;
    addQuad(s, {0, a, 0}, {a, 0, 0}, {0, 0, l0}, 0);
    addQuad(s, {0, a, l1}, {a, 0, 0}, {0, 0, a - l1}, 0);
    addQuad(s, {0, a, l0}, {l0, 0, 0}, {0, 0, l1 - l0}, 0);
    addQuad(s, {l1, a, l0}, {a - l1, 0, 0}, {0, 0, l1 - l0}, 0);
    addQuad(s, {l0, a, l0}, {l1 - l0, 0, 0}, {0, 0, l1 - l0}, 1);  // light
    // Box [0.2, 0.5] x [0, 0.3] x [0.2, 0.5]: four sides and a top.
    const double b0 = 0.2, b1 = 0.5, h = 0.3;
    addQuad(s, {b0, h, b0}, {0, 0, b1 - b0}, {b1 - b0, 0, 0}, 2);  // top, +y
    addQuad(s, {b0, 0, b0}, {0, h, 0}, {b1 - b0, 0, 0}, 2);        // z = b0, -z
    addQuad(s, {b0, 0, b1}, {b1 - b0, 0, 0}, {0, h, 0}, 2);        // z = b1, +z
    addQuad(s, {b0, 0, b0}, {0, 0, b1 - b0}, {0, h, 0}, 2);        // x = b0, -x
    addQuad(s, {b1, 0, b0}, {0, h, 0}, {0, 0, b1 - b0}, 2);        // x = b1, +x
    return s;
}

/// The room of closedRoomWithBox without its box, with instead a grid of
/// n x n boxes of side `side` and height `side` (open at the bottom, their
/// footprints centred in the cells of an n x n grid over the floor). With
/// `cutFloor` the floor is the quads around the footprints instead of one
/// patch (patches 0.. of the floor come last): the exposed surfaces are the
/// same. Patches 1-4 are the walls and 5-8 the ceiling in both.
inline Scene closedRoomWithBoxGrid(int n, double side, bool cutFloor) {
    Scene s = closedRoomWithBox();
    s.patches.resize(10);  // floor, walls, ceiling, light
    std::vector<double> xs{0.0};
    for (int i = 0; i < n; ++i) {
        const double c = (i + 0.5) / n;
        xs.push_back(c - 0.5 * side);
        xs.push_back(c + 0.5 * side);
    }
    xs.push_back(1.0);
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < n; ++k) {
            const double x0 = xs[std::size_t(2 * i + 1)], z0 = xs[std::size_t(2 * k + 1)];
            const double b = side, h = side;
            addQuad(s, {x0, h, z0}, {0, 0, b}, {b, 0, 0}, 2);  // top, +y
            addQuad(s, {x0, 0, z0}, {0, h, 0}, {b, 0, 0}, 2);  // -z
            addQuad(s, {x0, 0, z0 + b}, {b, 0, 0}, {0, h, 0}, 2);  // +z
            addQuad(s, {x0, 0, z0}, {0, 0, b}, {0, h, 0}, 2);  // -x
            addQuad(s, {x0 + b, 0, z0}, {0, h, 0}, {0, 0, b}, 2);  // +x
        }
    if (cutFloor) {
        // Patch 0 becomes the first quad of the grid around the footprints.
        bool first = true;
        for (std::size_t i = 0; i + 1 < xs.size(); ++i)
            for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
                if (i % 2 == 1 && k % 2 == 1) continue;  // a footprint
                const Vec3 o{xs[i], 0, xs[k]}, u{0, 0, xs[k + 1] - xs[k]},
                    v{xs[i + 1] - xs[i], 0, 0};
                if (first) {
                    Scene t;
                    t.materials = s.materials;
                    t.addPatch({o, o + u, o + u + v, o + v}, 0);
                    s.patches[0] = t.patches[0];
                    first = false;
                } else {
                    addQuad(s, o, u, v, 0);
                }
            }
    }
    return s;
}

/// The room of closedRoomWithBox with a carpet over all of its floor, 1 mm
/// above it (a one-sided quad facing up, the last patch, as office3's), and a
/// second box [0.503, 0.8] x [0, 0.3] x [0.2, 0.5] standing 3 mm from the
/// first, both through the carpet onto the floor. The floor under the carpet
/// is hidden, but for the strip of it between the boxes, whose points see
/// their sides under the carpet: 0.09% of the floor's area. With `floor`
/// false the floor is left out (patch 0 is then the first wall): the exposed
/// surfaces are the same but for that strip, in a slit no light reaches.
inline Scene closedRoomWithCarpet(bool floor) {
    Scene s = closedRoomWithBox();
    const double b0 = 0.503, b1 = 0.8, z0 = 0.2, z1 = 0.5, h = 0.3;
    addQuad(s, {b0, h, z0}, {0, 0, z1 - z0}, {b1 - b0, 0, 0}, 2);  // top, +y
    addQuad(s, {b0, 0, z0}, {0, h, 0}, {b1 - b0, 0, 0}, 2);        // z = z0, -z
    addQuad(s, {b0, 0, z1}, {b1 - b0, 0, 0}, {0, h, 0}, 2);        // z = z1, +z
    addQuad(s, {b0, 0, z0}, {0, 0, z1 - z0}, {0, h, 0}, 2);        // x = b0, -x
    addQuad(s, {b1, 0, z0}, {0, h, 0}, {0, 0, z1 - z0}, 2);        // x = b1, +x
    s.materials.push_back(Material{"carpet", Color(0.6, 0.6, 0.6), Color(0.0)});
    addQuad(s, {0, 0.001, 0}, {0, 0, 1}, {1, 0, 0}, 3);
    if (!floor) s.patches.erase(s.patches.begin());
    return s;
}

}  // namespace hrad::test
