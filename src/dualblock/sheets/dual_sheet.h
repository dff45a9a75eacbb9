#pragma once
// A dual sheet traced along the frame field (paper section 3): the tets it crosses, its cut points
// on mesh edges, a normal per crossed tet, and a watertight triangulated surface for display.
#include <array>
#include <cstdint>
#include <string>
#include <optional>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/core/ids.h"
#include "dualblock/core/vec3.h"
#include "dualblock/frame/frame_field.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {

struct SheetOptions {
  // Boundary sheets lie at this distance from their surfaces, in edge lengths of the picked face,
  // reduced to boundary_line_clearance times the distance of the nearest vertex of a singular line
  // running along the surface (so its tets stay uncut); when that is below boundary_offset_min_edges,
  // the sheet passes beyond the line's farthest tet vertex by boundary_offset_min_edges instead.
  double boundary_offset_edges = 1.5;
  double boundary_offset_min_edges = 0.5;
  double boundary_line_clearance = 0.9;
  // When the automatic offset's sheet stops, these offsets (in edge lengths, in this order) are tried:
  // the first that closes is taken (none closing, the automatic one stays). At most 3 edge lengths: a
  // boundary sheet does not pass beyond lines farther from its surface to close.
  std::vector<double> boundary_offset_tries = {1.5, 1.0, 2.0, 0.75, 2.5, 0.5, 3.0};
  // lambda_t (topological filter). A front of wave i+1 reaching a tet whose vertex sides were set by
  // waves <= i+1-lambda_t with a normal more than self_intersection_angle_deg away is crossing
  // another part of its own sheet: it goes on as a new layer there (a self-intersection; the tets
  // then hold two pieces). Sides set by the current wave (lambda_t = 2) are those of the front's own
  // neighbours and are always shared. Fronts never re-cut a tet that holds the sheet: vertex sides
  // are shared, which is what keeps a sheet from folding back into the region it swept (the paper's
  // node-contact test would, on a tet mesh, also reject the legitimate tets of a vertex star that a
  // front fills over several waves). 0 disables the crossing test.
  int topological_filter = 2;
  // lambda_g: the turn of the sheet between the piece a front comes from and the piece it creates
  // (section 3.2: the sheet may not turn by 90 degrees and come back): with g the unit normals of the
  // pieces' cut polygons (geometry only, not the field), the new piece's cuts continue the front only
  // when g_prev . g_new > lambda_g. Measured between successive pieces rather than on the raw point
  // chain p_{i-2} -> p_{i-1} -> p_i: on a tet mesh the face traces around one cut edge fan out by about
  // 60 degrees, so the chain turns by 120 degrees even on a flat sheet (on a 6^3 grid cube it kept 83 of 216 tets).
  // A dropped cut stays in the sheet; a tet reached by no other front gives a `filtered` stop.
  // A value <= -1 disables the filter.
  double geometric_filter = 0.2;
  double line_crossing_angle_deg = 45.0;  // cross a singular line when normal and line are within this
  // A field sheet's requested direction whose two closest frame axes (at the pick) are within this
  // many degrees of it alike is ambiguous: the sheet takes the closer one and warns.
  double ambiguous_axis_deg = 10.0;
  std::size_t max_waves = 100000;    // bound on the breadth-first loop
  // For a caller that needs the verdict before the sheet (a preview drawn at once, snap's tries):
  // the breadth-first loop ends after the wave in which a front first stops for a reason that makes
  // the sheet stopped (any but boundary_layer_end), when fronts remain. The sheet is then `partial`:
  // exactly the whole trace's first waves (the loop is sequential and ordered), so its status is the
  // whole trace's (stopped) and its stops are those met so far (no `filtered` check: the fronts
  // that would reach those tets were not run). A sheet that meets no such stop is the whole one.
  bool end_at_first_stop = false;
  // A front reaching a tet whose vertex sides were set by an older part of the sheet (see
  // topological_filter) with a normal more than this apart starts a new piece there.
  double self_intersection_angle_deg = 45.0;
  // Bound on the parts of one sheet (1 + self-crossings); a crossing beyond it stops its front.
  // Every front of a layer that crosses another part goes on as that layer's single child layer; a
  // tet holds at most two pieces (a third front reaching it merges there).
  // Default 1 (no self-crossing layers): fronts that go round a singular line meet with normals
  // 90 degrees apart, which the crossing test cannot tell from a true self-intersection, and the
  // extra layers then sweep the part. Raise it for sheets known to cross themselves.
  std::size_t max_layers = 1;
  // A cut within vertex_snap (relative to the edge length) of a vertex is a cut through the vertex:
  // resolved symbolically (the vertex lies on the positive side of the sheet) and the cut is clamped
  // into [vertex_snap / 1000, 1 - vertex_snap / 1000], well inside the band, so that a trace leaving
  // such a cut sees the next vertex on the sheet as on the sheet too. The mesh is never modified.
  double vertex_snap = 1e-9;
  // Runge-Kutta inside a face: the step is at most this fraction of the face's longest edge, and a
  // trace gives up (the cut then follows the local plane) after max_face_steps steps.
  double face_step = 0.5;
  int max_face_steps = 64;
};

enum class SheetKind : std::uint8_t { field, boundary, plane };
const char* to_string(SheetKind kind);  // "field", "boundary", "plane"
enum class SheetStatus : std::uint8_t { closed, stopped };

struct SheetStop {
  // singular_point, singular_line: a front reached a singular tet it may not cross.
  // boundary_layer_end: a boundary sheet's front left its layer (at a sharp curve): not a failure.
  // wave_limit: max_waves reached. filtered: a tet around a cut edge that no front reached because
  // the geometric filter dropped the cuts leading to it (the sheet is open there).
  // layer_limit: the sheet crossed itself more than max_layers allows.
  enum class Reason : std::uint8_t { singular_point, singular_line, boundary_layer_end, wave_limit, filtered, layer_limit } reason;
  TetId tet;                         // the singular (or last) tet the front reached (first one, by wave then id)
  std::uint32_t singular_entity = UINT32_MAX;  // point or line index in the SingularityGraph
  Vec3 at{};                         // where (tet centroid)
  std::string message;               // plain words, e.g. "front stopped at singular point 2 (0.5, 0.5, 0.5)"
  std::size_t tets = 1;              // distinct tets where fronts stopped for this reason and entity
};
const char* to_string(SheetStop::Reason reason);

// One piece of the sheet inside one tet (a tet may hold two pieces of a self-intersecting sheet).
struct SheetTetPiece {
  TetId tet;
  std::uint32_t piece = 0;           // 0, or 1.. for further pieces of the same sheet in this tet
  Vec3 normal{};                     // sheet normal in this tet (unit)
  std::uint32_t wave = 0;            // breadth-first wave that reached it
  std::uint32_t layer = 0;           // part of the sheet (a new one starts where the sheet crosses itself)
  std::array<std::uint32_t, 4> cuts{UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX};  // indices into DualSheet::cuts
  std::uint8_t num_cuts = 0;         // 3 (triangle) or 4 (quad)
};

// A cut of a mesh edge by one piece: the point at parameter t from the edge's first (lower id) vertex.
// t is strictly inside (0,1): cuts through a vertex are resolved by symbolic perturbation.
struct EdgeCut {
  EdgeId edge;
  std::uint32_t piece = 0;           // 0, or 1.. for further cuts of the same edge (other layers)
  double t = 0.5;
  Vec3 point{};
  Vec3 normal{};                     // sheet normal at the cut (unit, matched to its predecessor)
  std::uint32_t layer = 0;
  std::uint32_t wave = 0;
};

// What `snap` tried (trace_sheet_snapped): offsets along the pick's axis, the one taken.
struct SheetSnap {
  double radius = 0, step = 0;
  std::optional<double> offset;  // the closing offset taken (none closed: the pick's own sheet is kept)
  Vec3 picked{};                 // the pick; start_point is picked + offset * axis
  std::size_t tried = 0;         // traces run
};

struct DualSheet {
  SheetKind kind = SheetKind::field;
  SheetStatus status = SheetStatus::closed;
  std::vector<SheetTetPiece> pieces;   // sorted by (tet, piece)
  std::vector<EdgeCut> cuts;           // sorted by (edge, piece)
  std::vector<SheetStop> stops;
  std::size_t self_intersections = 0;  // tets holding more than one piece
  TetId start_tet;
  Vec3 start_point{};                  // the first cut plane goes through it (the start tet's centre by default)
  Vec3 start_normal{};                 // the frame axis closest to the requested direction there
  Vec3 start_direction{};              // the requested direction (unit): `dir`, the surface or plane normal
  double start_angle_deg = 0;          // between start_direction and the axis taken (0 for plane sheets)
  double start_next_angle_deg = 90;    // between start_direction and the next closest frame axis
  // Field sheets: the frame's three axes at the pick (unit, each signed towards start_direction), the
  // closest to start_direction first; zero for level-set sheets, which follow no frame.
  std::array<Vec3, 3> start_axes{};
  std::vector<std::string> warnings;   // advice that leaves the sheet as traced (a direction between two axes)
  std::size_t waves = 0;               // breadth-first waves run
  bool partial = false;                // ended at its first stop (SheetOptions::end_at_first_stop)
  std::size_t layers = 1;              // parts of the sheet (1 + sheet self-crossings)
  std::size_t filtered_cuts = 0;       // cuts the geometric filter kept from propagating
  std::size_t snapped_cuts = 0;        // cuts through a vertex resolved by the symbolic perturbation
  std::size_t face_traces = 0;         // Runge-Kutta face traces (Algorithm 2) run
  std::size_t trace_steps = 0;         // their Runge-Kutta steps
  double boundary_offset = 0;          // boundary sheets: the level set's distance to the surfaces
  double boundary_offset_rule = 0;     // the automatic offset's first choice (differs when that one stopped)
  std::optional<SheetSnap> snap;       // field sheets traced with `snap`
  std::size_t trace_fallbacks = 0;     // traces that failed (sheet tangent to the face, path turning back):
                                       // the cut then follows the local plane of the cut it started from
  // Display surface: one point per edge cut (shared between adjacent tets, so it is watertight
  // across shared faces), triangles (1 or 2 per tet piece), oriented along the piece normal.
  std::vector<Vec3> surface_points;
  std::vector<std::array<std::uint32_t, 3>> surface_triangles;
  double seconds = 0;

  // Distinct tets crossed (sorted).
  std::vector<TetId> tets() const;
};

// Point location over the tet mesh (a bounding-volume tree over tets), built once per mesh.
class TetLocator {
 public:
  explicit TetLocator(const TetMesh& mesh);  // keeps a reference; O(#T log #T)
  // The tet containing p (barycentric test with tolerance; on a shared face or edge, the tet with the
  // largest smallest barycentric coordinate, then the lowest id), or the nearest tet when p is
  // outside. Cost: O(log #T) typical.
  TetId locate(const Vec3& p) const;
  bool inside(const Vec3& p) const;
  const TetMesh& mesh() const { return *mesh_; }

 private:
  struct Hit {
    TetId tet;
    double min_barycentric = -1e300;
  };
  Hit containing(const Vec3& p) const;
  TetId nearest(const Vec3& p) const;

  const TetMesh* mesh_;
  std::vector<std::uint32_t> order_;          // tets in leaf order
  std::vector<std::array<double, 6>> boxes_;  // per node: {xmin, ymin, zmin, xmax, ymax, zmax}
  std::vector<std::uint32_t> nodes_;          // per node: leaf begin, leaf end (equal: inner node), left child (right = left + 1)
  double tolerance_ = 0;                       // barycentric tolerance
};

// Algorithms 1 and 2 of the paper from tet `start` with requested normal direction `direction`
// (the sheet normal is the frame axis closest to it, interpolated at the tet centre; when the next
// closest axis is within ambiguous_axis_deg as close, `warnings` says so with both angles).
// - Waves: breadth-first over the tets around newly cut edges, each wave in ascending tet id order
//   (sequential: the result does not depend on the thread count).
// - The sheet is the border between the vertices it puts on its positive side (where its normal
//   points) and the others; each vertex gets its side once, from the first face trace (RK4 inside
//   the face, from a known cut) that reaches it, so every edge around a vertex agrees and the
//   surface is watertight. A trace through a vertex (within vertex_snap) puts the vertex on the
//   positive side (on the start plane too, unless that leaves the start tet uncut: then every vertex
//   on the sheet goes to the negative side); cuts are clamped strictly inside their edges.
// - Singular point tets stop their fronts; line tets are crossed with the normal carried unchanged
//   when it is within line_crossing_angle_deg of the line, else they stop their fronts. A stop ends
//   only the fronts concerned; the status is stopped when any stop is not boundary_layer_end.
// Errors: start is singular (the message names the nearest regular tet), a zero direction, inputs
// of the wrong size. Cost: O(crossed tets), plus zeroed O(#V + #E + #T) index arrays (about 1 ms per
// million tets). Deterministic for any thread count.
Expected<DualSheet> trace_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                TetId start, const Vec3& direction, const SheetOptions& options = {});

// The same from a picked point: the tet containing it (TetLocator), the frame interpolated at the
// point, and the first cut plane through the point instead of the tet centre.
// Errors: the point is outside the mesh (names the nearest tet), the tet is singular, a zero direction.
Expected<DualSheet> trace_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                const TetLocator& locator, const Vec3& point, const Vec3& direction,
                                const SheetOptions& options = {});

// Plane sheet: the level set {dot(x - point, normal) = 0}, not the field: a geometric cut through
// the connected piece of the plane that contains `point` (the front crosses exactly the tets the plane
// separates, from the one holding the point), ending on the boundary. For the places no field sheet
// reaches: a wall across a wedge whose field runs along its faces. Pieces and cuts carry the plane's
// normal throughout (so a singular line is crossed or not by its angle to the plane's normal); cuts
// are exact (up to the vertex side rule: a vertex on the plane counts on its positive side). Singular
// tets are handled as in trace_sheet; a pick in one starts from the nearest regular tet the plane
// crosses (the plane is the same). Errors: a point not finite or outside the mesh; a zero normal.
// Cost: O(#V) for the level set, then O(crossed tets).
Expected<DualSheet> trace_plane_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                      const TetLocator& locator, const Vec3& point, const Vec3& normal,
                                      const SheetOptions& options = {});

// The nearest regular tet to a singular one: breadth-first over face neighbours through the singular
// cluster holding `tet`, the regular tet with the closest centroid (ties: lower id). `tet` itself
// when it is regular; invalid when no regular tet is reachable.
TetId nearest_regular_tet(const TetMesh& mesh, const SingularityGraph& singularities, TetId tet);

// Boundary sheet (paper section 6.1): from boundary face `face`, normal = the frame axis closest to
// the outward surface normal; the sheet stays in the layer of tets along that surface and the smooth
// surfaces joined to it, and ends at sharp curves.
// Layer: the surfaces reached from face's surface through smooth and seam curves (transitively); a
// vertex is on the layer when it lies on the closure of those surfaces (classified on one of them,
// on a curve bounding one of them, or on a geometric vertex of such a curve); a tet is in the layer
// when it has such a vertex. The sheet separates the layer's vertices (its positive side) from all
// others: it crosses exactly the layer tets that also have a vertex off the layer, i.e. the first
// layer of tets along the surfaces, watertight whatever the mesh, and ends where the surfaces meet
// another surface at a sharp curve (on that surface's boundary faces next to the curve). Its cuts are
// at the edge midpoints; its normals follow the field (the axis matched continuously from the
// start). The closure matters along sharp curves: there the first-layer tets may touch the surface
// only through the curve's vertices. Singular tets are handled as in trace_sheet; a front reaching a
// tet outside the layer (which the construction prevents) would end with a boundary_layer_end stop,
// which keeps the status closed. The start is the face's tet, or when all its vertices are on the
// layer, the first such crossed regular tet in breadth-first order over face neighbours.
// Errors: as trace_sheet; geometry without face_surface for this mesh; a face on no surface; a
// choice naming a surface that does not exist or an offset that is not positive.
// What the user may choose beyond the picked face: more surfaces to follow (each with the surfaces
// joined to it by smooth curves; the layer then crosses the sharp curves between them, e.g. two
// crossing bores as one), and the offset itself (model units, instead of the automatic 1.5 edges
// adjusted to singular lines; the sheet then stops where it meets a line); and whether to follow the
// smooth neighbours at all (without them the sheet stays over the named surfaces and, past their
// edges, bends around them down to the boundary: a sheet confined to one region).
struct BoundarySheetChoice {
  std::vector<SurfaceId> surfaces;
  std::optional<double> offset;
  bool follow_smooth = true;
};
Expected<DualSheet> trace_boundary_sheet(const TetMesh& mesh, const GeometryModel& geometry, const FrameField& field,
                                         const SingularityGraph& singularities, BoundaryFaceId face,
                                         const SheetOptions& options = {}, const BoundarySheetChoice& choice = {});

}  // namespace dualblock
