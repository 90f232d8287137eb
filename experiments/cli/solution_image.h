// Camera images of a solution as `hrad solve` and `hrad compare` take them:
// the scene's camera at a chosen resolution, shaded from the solution's
// element (flat) or vertex (smooth) radiosity.
#pragma once

#include <hrad/core/render.h>
#include <hrad/core/solution.h>

#include <CLI/CLI.hpp>

#include <string>

namespace hrad::cli {

/// "WIDTHxHEIGHT" or "N" (square), each within 1..16384, into w and h; false
/// (w and h unchanged) for anything else, the empty string included.
bool parseResolution(const std::string& s, int& w, int& h);
/// The CLI11 check of a --resolution value.
extern const CLI::Validator kResolution;

/// The scene file's camera, else the scene's default camera, at `resolution`
/// (empty: the camera's own size).
Camera solutionCamera(const Scene& scene, const std::string& resolution);

/// Radiance B / pi of `field` at a surface point: interpolated vertex values
/// (smooth) or element values (flat). `field` must outlive the function.
ShadeFn solutionShade(const SolutionField& field, bool smooth);

}  // namespace hrad::cli
