// Hierarchical radiosity on a discontinuity mesh (`hrad solve --method
// hierarchical-dm`), after Lischinski, Tampieri and Greenberg 1993,
// "Combining hierarchical radiosity and discontinuity meshing":
//   1. D0/D1/D2 discontinuity segments of every emitter on every patch
//      (discontinuity/discontinuity.h);
//   2. every patch's element tree split first along its segments' lines (a
//      2D BSP, D0 first, then D1/D2, each cut chosen for balance), so no
//      leaf straddles a discontinuity; below that the oracles of hierarchical_method.h refine;
//   3. the conforming CGAL display mesh of the segments (dm_mesh.h);
//   3'. of the D1/D2 segments, the display mesh keeps those across which the
//      solution jumps (display_segments.h), so its size follows the solution;
//   4. a final gather at the display-mesh vertices: direct light over the
//      emitter links of the point's leaf and its ancestors, by Lambert's
//      closed form, exact where the link is fully visible and times its
//      visible part from stratified shadow rays elsewhere, the rays shared
//      by contribution (direct_gather.h); indirect light over the links of
//      the point's leaf and its ancestors with exact point-to-element
//      factors and the reflected radiosity of the sources as the leaves'
//      own final gather found it (pulled up the trees). Vertices on D0 lines
//      (contacts) get one copy per side, so the shading is sharp there and
//      smooth inside regions;
//   5. optionally (--dm-refine-tolerance) the display mesh bisected where
//      the gathered value at an edge's midpoint differs from the mean of
//      its ends (adaptive_display.h), the indirect part gathered there only
//      where the ends' indirect values differ.
#pragma once

#include <hrad/core/option_fields.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>
#include <hrad/core/vtk_io.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <string>

#include <nlohmann/json.hpp>

namespace hrad {
class Visibility;
}

namespace hrad::methods {

struct HierarchicalDMOptions {
    /// The hierarchy below the discontinuity splits (same defaults as
    /// `--method hierarchical`).
    hierarchy::HierarchicalOptions hierarchy;
    /// Which discontinuities are computed (all emitters, D0 and D1/D2).
    dm::DiscontinuityOptions discontinuities;
    /// The display mesh; refineSize is relative to the scene diameter. Its
    /// vertices are the segments' end points and crossings, the Delaunay
    /// refinement's and the corners of the hierarchy's leaves. Default:
    /// refinement to edges of at most 0.03 of the diameter (without it,
    /// --dm-mesh-size 0, the mesh follows the leaves alone, and the Cornell
    /// box's vertex error rises from under 1% to 2.9%).
    dm::DisplayMeshOptions displayMesh{.refineSize = 0.03};
    /// Split the element trees along the segments (off: the plain hierarchy,
    /// with the final gather on the display mesh only). Default on.
    bool splitElements = true;
    /// Keep a D1/D2 segment in the display mesh only where the solved
    /// radiosity jumps across it by more than this fraction
    /// (display_segments.h); 0 keeps them all. Default 0.1.
    double segmentJump = 0.1;
    /// Shadow rays per gather point for the direct light, shared among the
    /// emitter links that are not fully visible in proportion to their
    /// contribution (direct_gather.h). Default 64.
    int gatherRays = 64;
    /// Shadow rays from a gather point to the source of every partially
    /// visible link of the indirect gather. Default 4.
    int indirectRays = 4;
    /// Of a vertex's partly visible indirect sources, clusters and the
    /// elements reached through cluster links included, only the brightest
    /// by unoccluded contribution cast rays: at most indirectSampledSources
    /// of them (0: no limit), and those that carry indirectRayShare of their
    /// light; the rest take their link's visible fraction
    /// (HierarchicalSolver::gatherAt). Defaults 32 and 1: a point of a
    /// room full of boxes, which sees hundreds of sources partly, costs
    /// at most 32 x indirectRays rays. The cap holds where the hierarchy
    /// clusters (HierarchicalOptions::clusterAbovePatches) and nowhere else.
    int indirectSampledSources = 32;
    double indirectRayShare = 1.0;
    /// A vertex's indirect gather opens at most this many clusters into
    /// their children (those it sees at the largest point factors, among
    /// those above the 0.02 at which a source opens); the others count as
    /// the solve counts them, by their own radiosity
    /// (HierarchicalSolver::gatherAt). 0 = no limit. Default 64: under a
    /// floor amid 20,000 boxes every large cluster of the room has a point
    /// factor above 0.02, and opening them all cost hundreds of cluster
    /// visits per vertex.
    int indirectOpenedClusters = 64;
    /// The indirect gather's far links folded into one Chebyshev field per
    /// element (folded_gather.h): a link folds where its interpolation
    /// error over its receiver is bounded by this times its largest point
    /// factor there. 0 = off (the gather of every link at every vertex).
    /// Default 1e-3.
    double indirectFoldTolerance = 1e-3;
    /// Degree per axis of those fields. Default 7: the bound holds over
    /// elements whose half-width is up to a third of their distance from
    /// the source (degree 4: a seventh), so links fold higher and at fewer
    /// fields;
    /// on office3 the links read from fields rise from 30% to 40% (by
    /// leaves below their receivers), and the fields' cost falls.
    int indirectFoldDegree = 7;
    /// Refine the display mesh by the gathered values (adaptive_display.h):
    /// bisect edges whose midpoint differs from their ends' mean by more than
    /// this fraction of the local radiosity (or of a quarter of the mean);
    /// the indirect part is gathered at a new vertex only where its ends'
    /// indirect values differ by as much, else interpolated. 0 = off
    /// (the default; 0.02 with --dm-mesh-size 0 on the furnished room).
    double refineTolerance = 0.0;
    /// The display mesh's vertices stop growing at this many per hierarchy
    /// leaf. Default 4.
    double verticesPerLeaf = 4.0;
    /// Where the hierarchy has no leaf final gather of its own (a clustered
    /// one, HierarchicalOptions::clustering), gather at every leaf's
    /// centroid as at a display vertex (direct light by DirectGather,
    /// indirect by HierarchicalSolver::gatherAt) and take those values,
    /// pulled up the trees, as the sources' radiosity of the display gather
    /// instead of the solve's. The solve's value of a leaf is what its and
    /// its ancestors' links pushed down to it: where an occluder stands on
    /// the leaf's patch (a box on the floor), a hundred partly visible links
    /// of the floor strip in front of the box, each within the oracle's
    /// tolerance, bring the strip's mean visibility of the light to the
    /// leaf at the box's foot, which sees none of the light beyond the box
    /// (room-boxes-500: that leaf at 2.75 against 1.75 path-traced, the
    /// foot of the box side that gathers from it 25% too bright). Raising
    /// the oracle's precision does not help: it splits the light, not the
    /// strip. Default on.
    bool leafSourceGather = true;
    /// Shadow rays per leaf centroid for the direct light of that gather
    /// (DirectGather's budget; 0: gatherRays). The foot of a box side
    /// gathers half its hemisphere from the one floor leaf in front of it,
    /// so that leaf's shadow-ray noise reaches the foot nearly undamped: at
    /// 64 rays the feet of room-boxes-2000 scatter by 8.4% rms against path
    /// tracing, at 256 by 6.3%, and its vertex error falls from 3.31% to
    /// 2.86% (rays 74 M -> 88 M). The leaves are a third as many as the
    /// display points, so these rays are cheap. Default 256.
    int leafSourceRays = 256;
    /// The display vertices of a patch smaller than the display mesh's
    /// floor (DisplayMeshOptions::shapeFloor of its size bound; the facets
    /// of tessellated knobs and cables, a few millimetres across) that the
    /// hierarchy left whole take the value gathered once at its centroid
    /// instead of a gather each: the mesh shows no variation below its
    /// floor. Leaves that refinement made that small keep their vertices'
    /// gathers. Default on.
    bool smallLeafVertices = true;
    /// A display triangle's direct light is the mean of its vertices' where
    /// their reflected direct light agrees within this fraction (of the
    /// larger of their mean and a quarter of the mesh's mean vertex
    /// luminance), and is gathered at its centroid elsewhere. 0 = gathered
    /// at every centroid. Default 0.05: the Cornell box's and the furnished
    /// room's cells keep their error against the path references (1.511%
    /// -> 1.514%, 3.089% -> 3.094%) with 64% and 67% of their centroids
    /// not gathered.
    double cellTolerance = 0.05;

    /// The options of the discontinuity meshing and the final gather, each
    /// declared once (core/option_fields.h); those of `hierarchy` are
    /// HierarchicalOptions::fields().
    template <class V>
    void fields(V&& v);
};

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

template <class V>
void HierarchicalDMOptions::fields(V&& v) {
    const std::string dm = "Discontinuity meshing (hierarchical-dm)";
    v(displayMesh.refineSize,
      nonNegative({.name = "dm-mesh-size",
                   .group = dm,
                   .doc = "Longest display-mesh edge after Delaunay refinement; 0 = none: the "
                          "constrained triangulation of the segments and the hierarchy's leaf "
                          "corners",
                   .unit = "scene diameter"}));
    v(segmentJump,
      nonNegative({.name = "dm-segment-jump",
                   .group = dm,
                   .doc = "Keep a D1/D2 segment in the display mesh only where the solved "
                          "radiosity jumps across it by more than this fraction; 0 = keep all"}));
    v(gatherRays,
      positive({.name = "gather-rays",
                .group = dm,
                .doc = "Shadow rays per display-mesh gather point for direct light, shared among "
                       "its partly visible emitter links by their contribution (fully visible "
                       "links take the exact factor)"}));
    v(indirectRays,
      positive({.name = "indirect-rays",
                .group = dm,
                .doc = "Shadow rays from a display-mesh vertex to the source of each partially "
                       "visible link in the final gather of indirect light"}));
    v(indirectSampledSources,
      nonNegative({.name = "indirect-sampled-sources",
                   .group = dm,
                   .doc = "Of a display-mesh vertex's partially visible indirect sources "
                          "(clusters and elements reached through cluster links included), "
                          "only this many, the brightest by unoccluded contribution, cast "
                          "--indirect-rays rays, so a vertex casts at most this many times "
                          "--indirect-rays; the others take their link's visible fraction; in "
                          "clustered scenes only; 0 = all"}));
    v(indirectOpenedClusters,
      nonNegative({.name = "indirect-opened-clusters",
                   .group = dm,
                   .doc = "A display-mesh vertex's indirect gather opens at most this many "
                          "clusters into their children, those it sees at the largest point "
                          "factors; the others count by their own radiosity; 0 = no limit"}));
    v(indirectFoldTolerance,
      nonNegative({.name = "indirect-fold-tolerance",
                   .group = dm,
                   .doc = "Fold an element's far indirect links (provably smooth over it) into one "
                          "Chebyshev field evaluated at its display-mesh vertices, where the "
                          "interpolation bound is at most this times the link's largest point "
                          "factor over the element; folded sources take their link's visible "
                          "fraction; 0 = off"}));
    v(indirectFoldDegree,
      positive({.name = "indirect-fold-degree",
                .group = dm,
                .doc = "Degree per axis of the folded fields of --indirect-fold-tolerance "
                       "(at most 15)"}));
    v(indirectRayShare,
      within({.name = "indirect-ray-share",
              .group = dm,
              .doc = "Of a display-mesh vertex's partially visible indirect sources, only the "
                     "brightest (by unoccluded contribution) that carry this share of their "
                     "light cast --indirect-rays rays; the others take their link's visible "
                     "fraction; 1 = rays for all"},
             0.0, 1.0));
    v(refineTolerance,
      nonNegative({.name = "dm-refine-tolerance",
                   .group = dm,
                   .doc = "Bisect display-mesh edges whose gathered midpoint differs from the "
                          "mean of their ends by more than this fraction of the local radiosity "
                          "(at least a quarter of the mean); 0 = off"}));
    v(cellTolerance,
      nonNegative({.name = "dm-cell-tolerance",
                   .group = dm,
                   .doc = "A display triangle's direct light is the mean of its vertices' where "
                          "their reflected direct light agrees within this fraction (of their "
                          "mean, at least a quarter of the mesh's mean), else gathered at its "
                          "centroid; 0 = gathered at every centroid"}));
    v(verticesPerLeaf,
      nonNegative({.name = "dm-vertices-per-leaf",
                   .group = dm,
                   .doc = "Most display-mesh vertices per hierarchy leaf that the refinement by "
                          "gathered values may reach"}));
    v(leafSourceGather,
      {.name = "dm-leaf-source-gather",
       .group = dm,
       .doc = "In a clustered hierarchy (which has no leaf final gather), gather at every leaf's "
              "centroid as at a display vertex and take those values as the sources' radiosity "
              "of the display gather instead of the solve's (false: the solve's)"});
    v(leafSourceRays,
      nonNegative({.name = "dm-leaf-source-rays",
                   .group = dm,
                   .doc = "Shadow rays per leaf centroid for direct light in the gather of "
                          "--dm-leaf-source-gather, shared among its partly visible emitter "
                          "links as by --gather-rays; 0 = --gather-rays"}));
    v(smallLeafVertices,
      {.name = "dm-small-leaf-vertices",
       .group = dm,
       .doc = "The display vertices of a patch smaller than the display mesh's floor (1/16 of "
              "--dm-mesh-size) and not split by the hierarchy take the value gathered once at its "
              "centroid instead of a gather each (false: every vertex is gathered)"});
    v(splitElements, {.name = "dm-split",
                      .group = dm,
                      .doc = "Split the element trees along the discontinuities (false: final "
                             "gather on the display mesh only)"});
    v(discontinuities.maxEmitters,
      nonNegative({.name = "dm-max-emitters",
                   .group = dm,
                   .doc = "Compute wedges for the k most powerful emitters only; 0 = all"}));
    v(discontinuities.emittersPerFeature,
      nonNegative({.name = "dm-emitters-per-feature",
                   .group = dm,
                   .doc = "Wedges at an occluder edge or vertex from at most this many emitters, "
                          "those that light it most (always the brightest); 0 = all emitters"}));
    v(discontinuities.emitterShare,
      within({.name = "dm-emitter-share",
              .group = dm,
              .doc = "Wedges at an occluder edge or vertex only from emitters giving it at "
                     "least this share of all emitters' unoccluded direct light (the brightest "
                     "always)"},
             0.0, 1.0));
    v(discontinuities.minOccluderEdge,
      nonNegative({.name = "dm-min-occluder-edge",
                   .group = dm,
                   .doc = "Occluder edges shorter than this cast no wedges",
                   .unit = "scene diameter"}));
    v(discontinuities.maxSegmentsPerPatch,
      nonNegative({.name = "dm-max-segments-per-patch",
                   .group = dm,
                   .doc = "Keep at most this many D1/D2 segments per patch, the most "
                          "significant first; 0 = no limit"}));
}

#pragma GCC diagnostic pop

struct HierarchicalDMResult {
    /// Leaf elements of the hierarchy (mesh.vtp), as solveHierarchicalWithLinks.
    MeshSolution leaves;
    /// The display mesh with gathered radiosity: cell value at each triangle's
    /// centroid, vertex values at its corners (dm_mesh.vtp; the solution that
    /// images and reference errors are taken from). Its stats hold the
    /// hierarchy's plus `discontinuity`, `display_mesh` and `final_gather`.
    MeshSolution display;
    PolyData links;            ///< links.vtp
    PolyData discontinuities;  ///< discontinuities.vtp
    /// With a non-constant basis, the hierarchy's leaves as Lagrange cells
    /// (mesh_ho.vtu; HierarchicalSolver::lagrangeMesh); empty otherwise.
    LagrangeMesh highOrder;
};

/// Runs steps 1-4 above. Throws Error on bad options or a refused scene.
HierarchicalDMResult solveHierarchicalDM(const Scene& scene, const Visibility& vis,
                                         const HierarchicalDMOptions& options = {},
                                         const hierarchy::HierarchicalPassCallback& onPass = {});

}  // namespace hrad::methods
