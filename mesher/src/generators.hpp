// Geometry sources of the mesher: built-in parametric generators, .geo files and CAD files.
// Each one adds OpenCASCADE surfaces to the current gmsh model and describes the components
// they belong to and the named particle sets it offers. The builder (mesher.cpp) then
// fragments every source's surfaces together, meshes and assembles the particle model.
//
// All lengths are metres, angles in the scene are degrees. Parameters come from
// GeometrySpec::params (documented per generator below and in docs/mesher.md).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "shiprk/model.hpp"
#include "shiprk/scene.hpp"

namespace shiprk::mesher {

/// Direction field used to orient a component's fibers: each connected patch of the component
/// is flipped so that the area-weighted sum of fiber·hint(X) over it is positive.
using DirectionField = std::function<Vec3(const Vec3&)>;

/// One component a source makes (a plate field, a web, a flange, a hull).
struct PartComponent {
  std::string name;
  std::string kind;        ///< "plate", "shell", "hull", "deck", "bulkhead", "web", "flange"
  double thickness = 0.0;  ///< [m]
  std::string material;
  DirectionField orientation;  ///< empty: outward from the component's centroid
  /// Try structured (transfinite) quads on its four-sided faces.
  bool structured = false;
  /// Directional spacings for structured faces: a curve whose chord is within 45° of axisU
  /// gets spacingU, any other spacingV; 0 = the resolution's spacing [m].
  Vec3 axisU{1.0, 0.0, 0.0};
  double spacingU = 0.0, spacingV = 0.0;
  /// Narrowest dimension of a stiffener web or flange [m] (web height, flange width), for
  /// the "5 particles across" check; 0 = not a stiffener.
  double narrowWidth = 0.0;
  /// Loose CAD patches: merge coincident seam particles after meshing and report it.
  bool heal = false;
  /// Seam merging distance for healed components [m]; 0 = half the spacing (scene key
  /// merge_tolerance of `cad`).
  double mergeTolerance = 0.0;
  /// CAD/.geo component without a known web height: the "5 particles across" check estimates
  /// the narrowest dimension of each connected piece from its area's principal extents.
  bool estimateWidth = false;
  int line = 0;  ///< scene line of the geometry entry, for messages
  std::string file;
};

/// A named particle set defined geometrically, evaluated on the finished model: the particles
/// of the listed components whose distance() is within the set tolerance (or only the nearest
/// one when nearestOnly).
struct ParticleSetDef {
  std::string name;
  std::vector<int> components;  ///< indices into Part::components; empty = all of the part
  std::function<double(const Vec3&)> distance;  ///< [m]
  bool nearestOnly = false;
};

/// What one geometry entry produced.
struct Part {
  std::vector<PartComponent> components;
  std::vector<std::pair<int, int>> surfaces;  ///< (OCC surface tag, index into components)
  std::vector<ParticleSetDef> sets;
  /// gmsh surfaces made by a .geo file with the built-in kernel: meshed but not fragmented.
  std::vector<std::pair<int, int>> builtinSurfaces;
  /// OpenCASCADE boolean tolerance this source needs for its junctions [m]; 0 = default.
  /// Loose CAD patches use it to glue seams that miss each other by less.
  double fragmentTolerance = 0.0;
  /// The surfaces already share their junction curves by construction (hull generator): when
  /// every source is like this, the builder skips the global fragment (OpenCASCADE's boolean
  /// on curved B-spline faces is slow: 17 s for 80 ruled hull faces).
  bool builtOnly = false;
  /// Surfaces of a builtOnly part to mesh unstructured although their component is
  /// structured: transfinite counts are shared along chains of faces, so narrow faces at the
  /// end of a chain (a hull's bow and stern) would get the particles of the widest one.
  std::vector<int> unstructuredSurfaces;
  /// (curve, surface) pairs of a builtOnly part: the curve lies inside the surface (a
  /// stiffener's end edge on a bulkhead) and is embedded in its mesh so that both share its
  /// particles. Used only when the builder skips the fragment, which would imprint it anyway.
  std::vector<std::pair<int, int>> embeddedCurves;
  /// What the source rebuilt or healed, copied into MeshReport::healed.
  std::vector<std::string> notes;
};

struct SourceContext {
  double spacing = 0.0;  ///< global particle spacing Δ [m]
  std::string sceneDir;  ///< directory relative CAD/.geo paths are resolved against
};

/// `plate`: flat rectangle. Params: size [Lx, Ly] (required), origin [x,y,z] (corner, default
/// 0), normal "x"|"y"|"z" (default "z"; in-plane axes (u,v) = (x,y) for z, (y,z) for x,
/// (x,z) for y), particles [nu, nv] (optional: exact particle counts per side, overriding the
/// spacing), normal_hint [vector] (fiber orientation, default +normal axis), kind.
/// Structured quads with round(L/Δ)+1 particles per side. Sets: <name>.edges, .edge_x0,
/// .edge_x1 (u = 0 and u = Lx), .edge_y0, .edge_y1 (v = 0, v = Ly), .corners, .centre.
Part makePlate(const GeometrySpec& spec, const SourceContext& ctx);

/// `cylindrical_panel`: part of a circular cylinder. Params: radius, length, angle [deg]
/// (required), axis "x"|"y"|"z" (default "x"), origin (point on the axis at the start,
/// default 0), start_angle [deg] (default 0; measured from the first transverse axis (y for
/// axis x, z for y, x for z) towards the second), particles [n_axial, n_arc], normal_hint.
/// Fibers point away from the axis by default. Structured. Sets: <name>.end0, .end1 (curved
/// ends at axial 0 and length), .side0, .side1 (straight sides at start_angle and
/// start_angle + angle), .edges, .centre.
Part makeCylindricalPanel(const GeometrySpec& spec, const SourceContext& ctx);

/// `hemisphere`: upper half sphere (z ≥ origin z) about a vertical polar axis. Params: radius
/// (required), origin (centre, default 0), hole_angle [deg] (polar half-angle of a hole at
/// the pole, default 0 = closed), sector_deg (azimuthal sector from +x towards +y, (0, 360],
/// default 360; 90 = the quarter x, y ≥ 0), normal_hint. Made of ⌈sector/90°⌉ equal patches
/// meshed with recombined quads; fibers point outward. Sets: <name>.equator, .equator_0,
/// .equator_90, .equator_180, .equator_270 (single particles at those azimuths, where inside
/// the sector), .hole_edge; for a sector also .side0 (azimuth 0), .side1 (azimuth sector_deg)
/// and .sides (both), the meridian edges for symmetry conditions.
Part makeHemisphere(const GeometrySpec& spec, const SourceContext& ctx);

/// `stiffened_panel`: a plate in the plane z = origin z with stiffeners standing on it (+z).
/// Params: size [Lx, Ly] (required), origin, longitudinal (count of stiffeners along x at
/// y = Ly·i/(n+1)), transverse (count along y at x = Lx·j/(m+1)), web_height (required when
/// there are stiffeners), transverse_web_height (default web_height), profile "flat" |
/// "angle" | "tee" (default "flat"), flange_width (required unless flat). Components:
/// <name>.plate, <name>.web_<i>, <name>.flange_<i> (i over longitudinal then transverse
/// stiffeners); thickness_of/material_of keys "plate", "web", "flange". Sets as for plate,
/// on the plate: <name>.edges, .edge_x0, ..., .corners, .centre.
Part makeStiffenedPanel(const GeometrySpec& spec, const SourceContext& ctx);

/// `box_girder` and `cabin`: a closed box of plates. Params: size [L, B, H] (required),
/// origin (min corner), decks (internal decks, evenly spaced in z, default 0), bulkheads
/// (internal transverse bulkheads, evenly spaced in x, default 0), ends (1 = close the ends
/// x = 0 and x = L; default 0 for box_girder, 1 for cabin), stiffeners (longitudinal flat bars
/// on the inner bottom, default 0) with web_height. Components: <name>.bottom, .deck, .side_0
/// (y = 0), .side_1, .end_0, .end_1, .deck_<i>, .bulkhead_<i>, .web_<i>; thickness_of and
/// material_of keys are the component suffix or its family ("shell" for the outer plates,
/// "deck", "bulkhead", "web"). Outer plates' fibers point out of the box, decks +z, bulkheads
/// +x, webs +y. Sets: <name>.x0, <name>.x1 (particles in the end planes).
Part makeBox(const GeometrySpec& spec, const SourceContext& ctx, bool cabin);

/// `geo`: a gmsh .geo file (key file, relative to the scene directory). With physical
/// surface groups, each group becomes a component <name>.<group name>; else all surfaces
/// make one component <name>. Surfaces of the OpenCASCADE kernel take part in the junction
/// fragmenting; those of gmsh's built-in kernel are meshed as they are.
Part importGeo(const GeometrySpec& spec, const SourceContext& ctx);

/// `cad`: STEP (.step/.stp), IGES (.iges/.igs) or BREP (.brep/.brp) file. Keys: file
/// (required), unit "mm" | "m" (units of the coordinates gmsh sees; default "mm": OpenCASCADE
/// always delivers STEP/IGES in millimetres, and the FreeCAD BREPs are in mm), scale (extra
/// factor, e.g. 24.83 from model to ship scale; default 1), mirror (1 = add the mirror image
/// in the plane y = 0, for half hulls), kind (default "hull"), heal (default 1), normal_hint.
/// All surfaces become one component <name>; fibers point outward from its centroid.
Part importCad(const GeometrySpec& spec, const SourceContext& ctx);

/// `hull`: a ship hull rebuilt as one clean, connected surface (mesher/src/hull.cpp, docs/
/// ship-models.md), in hull coordinates: x forward from the aft perpendicular, y to the side,
/// z up from the keel; `origin` shifts the whole structure (member positions are hull
/// coordinates). Lines from one of: form "wigley" (analytic: length, breadth, draught, depth;
/// defaults 100, 10, 6.25, draught) or "dtmb5415" (the project's ship-models/geometry/dtmb5415,
/// found above the scene or in the source tree); file (a half-hull CAD file in mm,
/// y ≥ 0, x as in the file); offsets (a CSV offsets table of half-breadths, docs/mesher.md).
/// scale (model → ship; dtmb5415: 24.83), depth (deck edge z [m]; default the highest deck
/// height, dtmb5415: 10.0), mirror "y" (default) | "none", deck_heights, bulkhead_positions
/// (x), girder_positions (y) [m]. Stiffening (flat bars only): frame_spacing (frames at
/// x = k·spacing, k ≥ 1) or frame_positions [x], with frame_web_height (ring web depth inward
/// from the shell); longitudinal_positions [|y|] (bottom longitudinals standing vertically on
/// a bottom flatter than 45°) and stringer_heights [z] (side stringers, horizontal, on a side
/// steeper than 45°), with web_height. A frame within one spacing of a bulkhead is left out
/// (the bulkhead is the frame); a frame whose web does not fit between the members of its
/// section is not built and reported in Part::notes. Components: <name>.shell (fibers
/// outward), <name>.deck[_K] (+z), <name>.bulkhead[_K] (+x), <name>.girder[_K] (+y),
/// <name>.longitudinal[_K] (+y), <name>.stringer[_K] (+z), <name>.frame[_K] (+x, one per
/// frame, aft to forward); part keys for thickness/material: shell, deck, bulkhead, girder,
/// longitudinal, stringer, frame. Girders run from the bottom to the lowest deck below the
/// deck edge. Sets: <name>.deck_edge, <name>.centre_plane (shell particles on them). Part
/// notes say what was rebuilt.
Part makeHull(const GeometrySpec& spec, const SourceContext& ctx);

/// `cabin` with the scene keys (length, breadth, height; seed §4.5): broadside shell in the
/// plane y = origin y, x ∈ [0, length], z ∈ [0, height], the cabin inboard (y < 0);
/// defensive_bulkhead_offset d1 (default d2/2) and watertight_bulkhead_offset d2 (default
/// breadth) place the longitudinal bulkheads at y = −d1, −d2; deck_height (default height);
/// deck and bottom span y ∈ [−breadth, 0]; end bulkheads at x = 0, length. Flat-bar
/// stiffeners along x (stiffener_count evenly in z, or stiffener_spacing; web_height) and
/// vertical frames (frame_count / frame_spacing; frame_web_height, default web_height) on the
/// shell and both longitudinal bulkheads (shell and defensive: inboard side; water-resistant:
/// facing the defensive one). Components <name>.shell, .defensive_bulkhead,
/// .watertight_bulkhead, .deck, .bottom, .end_bulkhead_1/_2, .web_K, .frame_K; part keys for
/// thickness/material: shell, defensive_bulkhead, watertight_bulkhead, deck, bottom,
/// end_bulkhead, web, frame. Fibers: shell and bulkheads +y, deck +z, bottom −z, ends outward.
/// Sets <name>.x0, <name>.x1. (A cabin given `size` uses makeBox instead.)
Part makeCabin(const GeometrySpec& spec, const SourceContext& ctx);

/// Dispatches on spec.params.type.
Part makePart(const GeometrySpec& spec, const SourceContext& ctx);

}  // namespace shiprk::mesher
