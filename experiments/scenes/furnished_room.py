#!/usr/bin/env python3
"""Write the furnished room (furnished_room.obj, .mtl, .toml), in metres.

A 5 m x 4 m room, 2.7 m high, with what makes radiosity hard in real rooms:
a warm ceiling panel in a hole of the ceiling and a small cool wall lamp
tilted 35 degrees out of the wall (two lights of very different size and
orientation), a table on four thin legs, two chairs turned at odd angles, a
bookcase against the left wall, a panel leaning against the back wall (edge
contacts with floor and wall), boxes on the table and on the floor, and one
pair of interpenetrating boxes on the floor. Faces that lie on another
surface (the bottoms of things standing on the floor, the tops of legs under
a seat) are left out, as a modeller would; every face is one-sided with its
normal pointing out of its solid.

Run from this folder: `python3 furnished_room.py` (no arguments; the output
is deterministic). The reference points and path-traced radiosity of
`tests/data/furnished_room_reference.csv` come from this geometry (see
tests/data/README.md).
"""

import math
import os

W, D, H = 5.0, 4.0, 2.7  # room extent along x, z and y (up)


class Mesh:
    def __init__(self):
        self.vertices = []
        self.groups = []  # (name, material, [faces])

    def group(self, name, material):
        self.groups.append((name, material, []))

    def face(self, points):
        base = len(self.vertices) + 1
        self.vertices.extend(points)
        self.groups[-1][2].append(list(range(base, base + len(points))))


def rotate_y(p, centre, angle):
    c, s = math.cos(angle), math.sin(angle)
    x, y, z = p[0] - centre[0], p[1], p[2] - centre[2]
    return (centre[0] + c * x + s * z, y, centre[2] - s * x + c * z)


def box(mesh, lo, hi, yaw_deg=0.0, skip=()):
    """Axis-aligned box [lo, hi] turned by yaw_deg about the vertical axis
    through its centre; faces named in skip ('bottom', 'top', 'sides') are
    left out. Faces are counter-clockwise seen from outside."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    centre = ((x0 + x1) / 2, 0.0, (z0 + z1) / 2)
    faces = {
        "bottom": [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],
        "top": [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)],
        "-x": [(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)],
        "+x": [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],
        "-z": [(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)],
        "+z": [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
    }
    for name, quad in faces.items():
        if name in skip or ("sides" in skip and name not in ("top", "bottom")):
            continue
        mesh.face([rotate_y(p, centre, math.radians(yaw_deg)) for p in quad])


def legged(mesh, name, material, centre, size, height, top, leg, yaw_deg):
    """A table or chair seat: a board of size (sx, sz) and thickness top whose
    upper face is at height, on four square legs of side leg at its corners,
    the whole turned by yaw_deg about the vertical through centre."""
    cx, cz = centre
    sx, sz = size
    mesh.group(name + "/top", material)
    box(mesh, (cx - sx / 2, height - top, cz - sz / 2),
        (cx + sx / 2, height, cz + sz / 2), yaw_deg)
    mesh.group(name + "/legs", material)
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    inset = leg / 2 + 0.02
    for dx in (-sx / 2 + inset, sx / 2 - inset):
        for dz in (-sz / 2 + inset, sz / 2 - inset):
            lx, lz = cx + c * dx + s * dz, cz - s * dx + c * dz
            box(mesh, (lx - leg / 2, 0.0, lz - leg / 2),
                (lx + leg / 2, height - top, lz + leg / 2), yaw_deg,
                skip=("bottom", "top"))


def chair(mesh, name, centre, yaw_deg):
    legged(mesh, name, "wood_dark", centre, (0.44, 0.44), 0.46, 0.04, 0.035,
           yaw_deg)
    # The back rests on the rear edge of the seat (the -z side before turning).
    cx, cz = centre
    mesh.group(name + "/back", "wood_dark")
    lo = (cx - 0.22, 0.46, cz - 0.22)
    hi = (cx + 0.22, 0.90, cz - 0.19)
    # Turn the back about the seat's centre, not its own.
    quads = []
    tmp = Mesh()
    tmp.group("", "")
    box(tmp, lo, hi, 0.0, skip=("bottom",))
    for f in tmp.groups[0][2]:
        quads.append([rotate_y(tmp.vertices[i - 1], (cx, 0, cz),
                               math.radians(yaw_deg)) for i in f])
    for q in quads:
        mesh.face(q)


def room(mesh):
    mesh.group("room/floor", "floor")
    mesh.face([(0, 0, 0), (0, 0, D), (W, 0, D), (W, 0, 0)])
    mesh.group("room/walls", "wall")
    mesh.face([(0, 0, D), (0, H, D), (W, H, D), (W, 0, D)])  # back, z = D
    mesh.face([(0, 0, 0), (W, 0, 0), (W, H, 0), (0, H, 0)])  # front, z = 0
    mesh.face([(0, 0, 0), (0, H, 0), (0, H, D), (0, 0, D)])  # left, x = 0
    mesh.face([(W, 0, 0), (W, 0, D), (W, H, D), (W, H, 0)])  # right, x = W
    # The ceiling: the eight cells of a 3 x 3 grid around the hole of the
    # panel, so every corner of the hole is a vertex of each quad that meets
    # there (no T-junction).
    hx0, hx1, hz0, hz1 = 2.0, 3.0, 1.7, 2.3
    mesh.group("room/ceiling", "ceiling")
    xs, zs = (0.0, hx0, hx1, W), (0.0, hz0, hz1, D)
    for i in range(3):
        for j in range(3):
            if i == 1 and j == 1:
                continue
            x0, x1, z0, z1 = xs[i], xs[i + 1], zs[j], zs[j + 1]
            mesh.face([(x0, H, z0), (x1, H, z0), (x1, H, z1), (x0, H, z1)])
    # The warm panel fills the hole, 1 mm below the ceiling plane.
    mesh.group("lights/ceiling_panel", "panel_light")
    y = H - 0.001
    mesh.face([(hx0, y, hz0), (hx1, y, hz0), (hx1, y, hz1), (hx0, y, hz1)])


def wall_lamp(mesh):
    """A 0.3 m x 0.15 m cool lamp on the right wall: its lower edge on the
    wall, its face tilted 35 degrees out of the wall so that it faces into
    the room and 35 degrees down, under a housing (two triangular cheeks and
    a top plate)."""
    tilt = math.radians(35.0)
    z0, z1, b, length = 1.05, 1.35, 1.75, 0.15
    out, up = length * math.sin(tilt), length * math.cos(tilt)
    mesh.group("lights/wall_lamp", "lamp_light")
    mesh.face([(W, b, z0), (W, b, z1), (W - out, b + up, z1),
               (W - out, b + up, z0)])
    mesh.group("lights/wall_lamp_housing", "metal")
    mesh.face([(W, b, z0), (W - out, b + up, z0), (W, b + up, z0)])
    mesh.face([(W, b, z1), (W, b + up, z1), (W - out, b + up, z1)])
    mesh.face([(W, b + up, z0), (W - out, b + up, z0),
               (W - out, b + up, z1), (W, b + up, z1)])


def bookcase(mesh):
    """Against the left wall (x = 0), z from 2.6 to 3.6, 1.8 m high."""
    depth, z0, z1, h, t = 0.32, 2.6, 3.6, 1.8, 0.02
    mesh.group("bookcase/sides", "wood_light")
    box(mesh, (0.0, 0.0, z0), (depth, h, z0 + t), skip=("bottom", "-x"))
    box(mesh, (0.0, 0.0, z1 - t), (depth, h, z1), skip=("bottom", "-x"))
    mesh.group("bookcase/boards", "wood_light")
    for y in (0.08, 0.62, 1.18, h - t):
        box(mesh, (0.0, y, z0 + t), (depth, y + t, z1 - t),
            skip=("-x", "-z", "+z"))
    mesh.group("bookcase/books", "books")
    # Books standing on the middle boards, one leaning row.
    z = z0 + t
    for i, (thick, tall, deep) in enumerate(
            [(0.05, 0.26, 0.22), (0.04, 0.30, 0.24), (0.07, 0.24, 0.20),
             (0.03, 0.28, 0.22), (0.06, 0.22, 0.18)]):
        box(mesh, (0.0, 0.64, z), (deep, 0.64 + tall, z + thick),
            skip=("bottom", "-x"))
        z += thick + 0.005
    box(mesh, (0.0, 1.20, z1 - t - 0.35), (0.25, 1.42, z1 - t - 0.05),
        skip=("bottom", "-x"))
    # A row on the bottom board, upright, the last one turned in its place.
    z = z0 + t + 0.1
    for thick, tall, deep, yaw in [(0.06, 0.34, 0.28, 0.0),
                                   (0.05, 0.32, 0.26, 0.0),
                                   (0.08, 0.36, 0.28, 0.0),
                                   (0.05, 0.30, 0.22, 9.0)]:
        box(mesh, (0.02, 0.10, z), (0.02 + deep, 0.10 + tall, z + thick),
            yaw, skip=("bottom",))
        z += thick + 0.02


def leaning_panel(mesh):
    """A 1.0 m x 1.4 m board 2 cm thick against the back wall: its lower
    back edge on the floor 0.4 m from the wall, its upper back edge on the
    wall."""
    length, foot, t, x0, x1 = 1.4, 0.4, 0.02, 3.4, 4.4
    h = math.sqrt(length * length - foot * foot)
    a = (D - foot, 0.0)  # (z, y) of the back face's foot
    b = (D, h)  # its top, on the wall
    n = (-h / length, foot / length)  # into the room, up
    af = (a[0] + t * n[0], a[1] + t * n[1])
    bf = (b[0] + t * n[0], b[1] + t * n[1])

    def p(x, zy):
        return (x, zy[1], zy[0])

    mesh.group("leaning_panel", "panel")
    mesh.face([p(x0, bf), p(x1, bf), p(x1, af), p(x0, af)])  # front
    mesh.face([p(x1, a), p(x1, b), p(x0, b), p(x0, a)])  # back, to the wall
    mesh.face([p(x0, af), p(x1, af), p(x1, a), p(x0, a)])  # lower edge
    mesh.face([p(x1, b), p(x1, bf), p(x0, bf), p(x0, b)])  # upper edge
    mesh.face([p(x0, b), p(x0, bf), p(x0, af), p(x0, a)])  # side -x
    mesh.face([p(x1, af), p(x1, bf), p(x1, b), p(x1, a)])  # side +x


def boxes(mesh):
    top = 0.75
    mesh.group("table_boxes", "box_red")
    box(mesh, (2.05, top, 1.70), (2.35, top + 0.22, 1.95), 15.0,
        skip=("bottom",))
    mesh.group("table_boxes", "box_blue")
    box(mesh, (2.70, top, 2.05), (2.90, top + 0.12, 2.30), -28.0,
        skip=("bottom",))
    mesh.group("table_boxes", "box_white")
    box(mesh, (2.45, top, 1.80), (2.60, top + 0.35, 1.95), 0.0,
        skip=("bottom",))
    mesh.group("floor_boxes", "box_cardboard")
    box(mesh, (0.6, 0.0, 0.5), (1.1, 0.45, 0.9), 8.0, skip=("bottom",))
    # A box against the right wall: a contact with wall and floor.
    box(mesh, (4.55, 0.0, 2.7), (W, 0.40, 3.2), 0.0, skip=("bottom", "+x"))
    # The interpenetrating pair: the second box is pushed into the first.
    mesh.group("floor_boxes/pair", "box_cardboard")
    box(mesh, (3.6, 0.0, 0.6), (4.1, 0.35, 1.0), 0.0, skip=("bottom",))
    mesh.group("floor_boxes/pair", "box_white")
    box(mesh, (3.85, 0.0, 0.85), (4.25, 0.55, 1.25), 33.0, skip=("bottom",))


MATERIALS = """# Furnished room materials: linear RGB diffuse reflectance (Kd) and
# emitted radiance (Ke, W/sr/m^2 per channel).
newmtl floor
Kd 0.45 0.33 0.22

newmtl wall
Kd 0.72 0.70 0.66

newmtl ceiling
Kd 0.80 0.80 0.78

newmtl panel_light
Kd 0.80 0.80 0.80
Ke 9.0 7.2 4.8

newmtl lamp_light
Kd 0.80 0.80 0.80
Ke 14.0 20.0 30.0

newmtl metal
Kd 0.35 0.35 0.37

newmtl wood_dark
Kd 0.28 0.17 0.09

newmtl wood_light
Kd 0.62 0.48 0.32

newmtl panel
Kd 0.55 0.60 0.52

newmtl books
Kd 0.50 0.18 0.15

newmtl box_red
Kd 0.62 0.12 0.08

newmtl box_blue
Kd 0.10 0.22 0.55

newmtl box_white
Kd 0.78 0.77 0.74

newmtl box_cardboard
Kd 0.52 0.38 0.22
"""

SCENE = """# The furnished room (see furnished_room.py, which writes it) with a
# camera in the front left corner looking at the table.
[[mesh]]
file = "furnished_room.obj"

[camera]
position = [0.5, 1.6, 0.25]
target = [3.0, 0.8, 3.0]
up = [0.0, 1.0, 0.0]
fov = 65.0
resolution = [640, 480]
"""


def main():
    mesh = Mesh()
    room(mesh)
    wall_lamp(mesh)
    legged(mesh, "table", "wood_light", (2.5, 2.0), (1.4, 0.8), 0.75, 0.04,
           0.05, 0.0)
    chair(mesh, "chair_a", (2.2, 1.25), -17.0)
    chair(mesh, "chair_b", (3.6, 2.7), 124.0)
    legged(mesh, "stool", "wood_light", (1.2, 1.6), (0.32, 0.32), 0.42,
           0.03, 0.03, 41.0)
    bookcase(mesh)
    leaning_panel(mesh)
    boxes(mesh)

    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "furnished_room.obj"), "w") as f:
        f.write("# The furnished room, in metres; written by furnished_room.py.\n")
        f.write("mtllib furnished_room.mtl\n")
        for v in mesh.vertices:
            f.write("v %.6f %.6f %.6f\n" % tuple(0.0 if abs(c) < 5e-7 else c
                                                 for c in v))
        for name, material, faces in mesh.groups:
            f.write("g %s\nusemtl %s\n" % (name, material))
            for face in faces:
                f.write("f " + " ".join(str(i) for i in face) + "\n")
    with open(os.path.join(here, "furnished_room.mtl"), "w") as f:
        f.write(MATERIALS)
    with open(os.path.join(here, "furnished_room.toml"), "w") as f:
        f.write(SCENE)


if __name__ == "__main__":
    main()
