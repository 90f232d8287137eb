// Materials and Geometry Format (MGF 2.0, Ward 1995) input: the format of the
// classic radiosity test scenes, read into the same Scene as OBJ.
//
// Every entity of the specification is read:
//   #, line continuation with '\' ........ comments, long entities
//   v / p / n ............................ named vertices (faces use their
//                                          position when the face is read)
//   f v1 v2 ..., fh v1 .. - v4 .. ........ faces; holes through seam edges
//                                          (repeated vertices) or fh contours
//   sph cyl cone ring torus prism ........ tessellated into polygons with
//                                          MgfOptions::quarterDivisions per
//                                          quarter circle (as mgflib's
//                                          mg_nqcdivs, default 5)
//   xf -t -rx -ry -rz -s -mx -my -mz -i -a  transforms, nested, `xf` alone
//                                          closes one; -a N makes arrays
//   i file [xform] ....................... includes, relative to the file
//   o [name] ............................. objects, nested: each patch keeps
//                                          the path "desk/drawer/handle" as
//                                          its Scene::groups entry
//   m [id [= [base]]] .................... materials, inheritance, and the
//                                          unnamed material (a two-sided
//                                          black absorber, as the spec says)
//   c cxy cspec cct cmix ................. colours, converted to linear RGB
//                                          (mgf_color.h); cxy with y = 0 is
//                                          read, with a warning, as the most
//                                          saturated colour of its hue; a
//                                          cspec may have negative samples
//                                          (basis spectra), and one without
//                                          positive luminance is an error
//                                          only where rd, ed or cmix uses it
//   rd ................................... diffuse reflectance rho_d (its
//                                          luminance) in the current colour:
//                                          Kd = rho_d * rgb(colour); a colour
//                                          outside the Rec. 709 gamut (or a
//                                          channel above 0.99) is desaturated
//                                          toward its grey, keeping luminance
//                                          and hue (desaturateIntoGamut)
//   ed ................................... diffuse emittance in lm/m^2
//                                          (photometric, emitted exitance);
//                                          hrad's emission is radiance in
//                                          W/sr/m^2, with Radiance's white
//                                          efficacy of 179 lm/W:
//                                          Ke = ed / (179 pi) * rgb(colour)
//   sides 1|2 ............................ one- or two-sided; a material
//                                          that does not say is one-sided,
//                                          as RenderPark reads MGF (the
//                                          specification's default is 2;
//                                          one warning names them)
//   td rs ts ir .......................... not modelled by a diffuse solver:
//                                          dropped; one warning for the
//                                          scene counts the materials and
//                                          names the first with the energy
//                                          dropped (out-of-gamut colours
//                                          likewise)
//   ies .................................. unsupported, warned and skipped
// Concave faces (and faces with holes) are split into triangles with one
// warning per file. Unknown entities are warned about (once each) and
// skipped, as the
// specification asks. MGF lengths are metres.
#pragma once

#include <hrad/core/scene.h>

#include <filesystem>
#include <string>
#include <string_view>

namespace hrad {

struct MgfOptions {
    /// Divisions of a quarter circle for sph, cyl, cone, ring and torus
    /// (mgflib's default, 5: 20 segments around). At least 1.
    int quarterDivisions = 5;
    /// As ObjOptions: planarity tolerance and degenerate-area threshold.
    double planarityTolerance = 1e-4;
    double minRelativeArea = 1e-10;
    /// A reflectance `rd` of 1 or more is an error (it creates energy); a
    /// value in (0, 1) reads every such rd as this value instead, with one
    /// warning naming the materials (some published scenes say rd 1).
    double clampReflectance = 0;
};

/// Read an MGF file and the files it includes into `scene`, appending.
/// Throws InputError naming file and line, and the chain of includes that led
/// there ("a.mgf:12: ... (included from b.mgf:3)").
void loadMgf(const std::filesystem::path& path, Scene& scene, const MgfOptions& opts = {});

/// Parse MGF text; `name` is used in messages and `dir` to find includes.
void parseMgf(std::string_view text, const std::string& name, const std::filesystem::path& dir,
              Scene& scene, const MgfOptions& opts = {});

/// White luminous efficacy (lm/W) that converts MGF's photometric `ed` to
/// hrad's radiometric emission (Radiance's WHTEFFICACY).
inline constexpr double kMgfWhiteEfficacy = 179.0;

}  // namespace hrad
