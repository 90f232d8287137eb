// Scenes compiled into the library, addressable by name from the CLI.
#pragma once

#include <hrad/core/scene.h>

#include <string>
#include <vector>

namespace hrad {

/// Names accepted by builtinScene(): "cornell" (the published Cornell box,
/// mm, light in a hole in the ceiling), "furnace" (closed unit cube, every
/// face emitting and reflecting 0.5), "room-boxes-K" (roomWithBoxGrid(K)),
/// "office-N" and "office-N-S" (officeScene(N, S), seed 1 if not given).
std::vector<std::string> builtinSceneNames();
bool isBuiltinScene(const std::string& name);
Scene builtinScene(const std::string& name);

/// A closed axis-aligned cube of side `size`, normals inward, every face
/// emitting radiance `emission` and reflecting `rho`: the furnace test scene,
/// whose exact answer is B = pi * emission / (1 - rho) everywhere.
Scene furnaceScene(double size = 1.0, Color rho = Color(0.5), Color emission = Color(1.0 / kPi));

/// A room 8 x 3 x 8 with a 4 x 4 light in a hole of the ceiling and k
/// identical boxes (0.4 on a side, open at the bottom, k <= 64) on an 8 x 8
/// grid of places taken in bit-reversed order, so that any k is spread
/// evenly: 10 + 5k patches. The scene of the link-scaling test and the
/// hierarchy's large benchmark.
Scene roomWithBoxes(int k);

/// A room sized to hold k boxes like roomWithBoxes' (0.4 on a side, open at
/// the bottom) on a g x g grid of pitch 0.9 (g = ceil(sqrt(k))), 3 high,
/// with a light of half the room's width in a hole of the ceiling: 10 + 5k
/// patches, any k >= 1. Built-in scene "room-boxes-K" (the scaling scenes of
/// clustering).
Scene roomWithBoxGrid(int k);

inline constexpr int kOfficeMinPolygons = 500;
inline constexpr int kOfficeMaxPolygons = 1'000'000;

/// A cluttered open-plan office of exactly `polygons` polygons (metres),
/// deterministic in `seed`: workstations on a square grid of 3.2 m cells,
/// 2.8 m high, each a ceiling light panel (0.6 x 1.2, facing down), a desk on
/// four legs with a pedestal of three drawers with handles, a monitor on a
/// stand, a desk lamp, a chair of four legs, seat and back turned at random,
/// and a shelf with books, about 300 polygons, every part a box; sheets of
/// paper piled on the desks make up the count. Built-in scene "office-N"
/// (the cluttered scaling scenes of clustering, issue 11).
Scene officeScene(int polygons, std::uint64_t seed = 1);

/// A flat unit square of n x n quads (y = 0, facing up, 1 <= n <= 4096)
/// under a 0.2 x 0.2 lamp at height 1 facing down: n^2 + 1 patches of which
/// no two quads face each other. The large flat input of the scaling checks
/// (n = 447 gives 200,000 quads).
Scene flatGrid(int n);

}  // namespace hrad
