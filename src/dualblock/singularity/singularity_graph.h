#pragma once
// The singularity graph of a frame field on a tet mesh (docs/framefield.md, "Singularities").
//
// Method. Every mesh edge (u, v) gets one transition: the frame of u is carried to v by
// closest-image matching, in several small steps along the SH-blended path when the two frames
// differ by more than `subdivide_angle_deg` (there a single matching is ambiguous). Each edge is
// transported once, from its lower vertex id, so the face holonomies form a discrete connection and
// a tet never has exactly one singular face. The holonomy of a face (a, b, c) (the outward order of
// a tet's local face) is G = g_ca g_bc g_ab, an element of the cube group: the transported frame of
// a is R_a G. A face is singular when G is not the identity.
//
// Valence (checked against synthetic fields in tests/unit/singularity): let W = R_a G R_a^-1 be the
// holonomy in world coordinates, a rotation by +angle about the unit axis `a`, and n the normal of
// the loop a -> b -> c by the right-hand rule. For 90 degrees, a.n > 0 -> valence 3, a.n < 0 ->
// valence 5. (The frame Rz(+phi/4), phi the polar angle about the z axis, turns by +90 degrees about
// +z on a counter-clockwise loop: it is the field of a valence-3 edge, the cone of three right
// angles.) The label does not depend on the loop orientation: reversing it inverts G and flips n.
// A line labels its faces against the local tangent of its chain instead of the face normal (with
// the loops oriented along the chain): the tet chain zigzags around the true line, and where it
// crosses a face sideways, a.n is near zero and its sign is noise (seen on generated fields).
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/core/ids.h"
#include "dualblock/core/vec3.h"
#include "dualblock/frame/frame_field.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct SingularityOptions {
  // A face is singular when its holonomy rotation turns by more than this (degrees); true
  // singular holonomies are 90 or 180 degrees, numerical noise is far below.
  double holonomy_angle_deg = 45.0;
  // An edge whose end frames differ (modulo the cube group) by more than this (degrees) is
  // transported in steps along the path project_to_frame((1-t) q_u + t q_v), t in [0, 1].
  double subdivide_angle_deg = 35.0;
  // Target turn of one step on a subdivided edge (degrees), and the bound on steps per edge.
  double edge_step_deg = 15.0;
  int max_edge_steps = 8;
  // A line labels each of its faces against the local tangent of its chain: the displacement
  // across tangent_window tets on either side of the face.
  int tangent_window = 3;
  // A face whose holonomy axis makes more than acos(label_min_cos) with that tangent (the line
  // runs across its frame axis there), or that lies within tangent_window tets of a boundary end
  // (where chains often hook into the surface at a concave edge), takes no part in the line's
  // valence vote nor in mixed_3_5, unless no face of the line passes these tests.
  double label_min_cos = 0.5;
  // A line is mixed_3_5 when both labels hold over at least this many consecutive (determined)
  // faces: a hook of one or two faces where a line meets a concave edge is not a 3-5 line.
  int min_label_run = 3;
  // Junctions split by the mesh: where singular lines meet (a cube corner's three valence-3 lines),
  // the point tets may come out as two clusters a tet or two apart, joined by a short "line" whose
  // holonomy is the product of two quarter turns about different axes (120 degrees: valence 0, no
  // frame axis along it). A line of at most junction_link_tets tets joining two points whose
  // positions are within junction_link_edges mean edge lengths (of its tets) is such a link: its
  // tets and the two points become one point. 0 disables.
  int junction_link_tets = 2;
  double junction_link_edges = 2.0;
  // Spurious features (docs/design.md, "Spurious singular features"): what a field smoothed on a tet
  // mesh leaves that no hex mesh of the part has. A line (not a loop) shorter than
  // spurious_line_edges mean edge lengths of its tets, and a loop shorter than spurious_loop_edges,
  // is flagged `spurious`; so is a point all of whose lines are (or one with no line). They stay in
  // the graph and the report; sheets cross them and the dual zones do not count them. 0 disables each.
  double spurious_line_edges = 3.0;
  double spurious_loop_edges = 6.0;
};

enum class TetSingularity : std::uint8_t {
  regular,        // no singular face
  line,           // 2 singular faces, both interior: a line crosses it
  line_end,       // 2 singular faces, at least one on the boundary: a line ends on the boundary here
                  // (or, never for a consistent field, 1 singular face: an open end)
  point,          // >= 3 singular faces (interior and boundary ones together): holds a singular point;
                  // or a tet of a junction link (2 singular faces) merged into its point
};

struct LineEnd {
  // boundary: pierces a singular boundary face (position: its centroid); point: ends in a singular
  // point; open: stops inside a tet with no other singular face (cannot happen with consistent edge
  // transitions; position: the tet centroid); loop: the line closes on itself (position: the
  // centroid of its first tet).
  enum class Kind : std::uint8_t { boundary, point, open, loop } kind = Kind::open;
  std::uint32_t point = kInvalidIndex;  // singular point index for Kind::point
  Vec3 position{};
};

struct SingularLine {
  std::vector<TetId> tets;       // the chain, in order from ends[0] to ends[1]
  // Majority of the labels of the line's singular faces (ties: the lower value), each against the
  // chain's local tangent t (SingularityOptions::tangent_window, label_min_cos):
  //   3, 5   90-degree holonomy, by the sign rule above (a.t > 0: 3);
  //   2, 6   180-degree holonomy (index +1/2, -1/2): the sign of the accumulated turn of the
  //          transported frame about the axis oriented along t (cf. FaceHolonomy::turning_deg);
  //   0      120-degree holonomy: no fixed axis along a frame axis, not meshable.
  int valence = 4;
  bool mixed_3_5 = false;        // the label flips between 3 and 5 along the line (paper section 6.2; min_label_run)
  Vec3 direction{};              // unit, mean of the holonomy axes along the chain (oriented ends[0] -> ends[1])
  double length = 0;             // polyline ends[0].position -> tet centroids -> ends[1].position
  std::array<LineEnd, 2> ends{};
  double edge_length = 0;        // mean edge length of its tets (the scale of `spurious`)
  bool spurious = false;         // too short to be a line of the part (SingularityOptions::spurious_*)
};

struct SingularPoint {
  std::vector<TetId> tets;  // face-adjacent point tets merged into one point (with junction links), sorted by id
  bool boundary = false;    // one of its tets has a boundary face
  Vec3 position{};          // mean of its tet centroids
  std::vector<std::uint32_t> lines;  // one entry per line end at this point
  bool spurious = false;    // all its lines are spurious (or it has none)
};

struct SingularityGraph {
  std::vector<TetSingularity> tet_class;         // #T
  std::vector<std::uint8_t> singular_faces;      // #T, bit i set: local face i is singular (boundary faces included)
  std::vector<std::uint32_t> tet_line;           // #T, line index or kInvalidIndex
  std::vector<std::uint32_t> tet_point;          // #T, point index or kInvalidIndex
  std::vector<SingularLine> lines;
  std::vector<SingularPoint> points;

  std::size_t singular_tets() const;
  std::size_t interior_points() const;
  std::size_t boundary_points() const;
  std::size_t mixed_lines() const;
  std::size_t spurious_lines() const;
  std::size_t spurious_points() const;
  // A tet of a spurious line or point: sheets cross it as a regular tet's neighbour would (normal carried).
  bool spurious_tet(TetId t) const;
};

// Holonomy of one face, traversed in the outward order of local face `local_face` of `tet`.
struct FaceHolonomy {
  int element = 0;         // index into cube_group() of G (0: identity, a regular face)
  double angle_deg = 0;    // rotation angle of G: 0, 90, 120 or 180
  Vec3 axis{};             // unit world axis of W = R_a G R_a^-1, rotating by +angle_deg (sign arbitrary at 180)
  Vec3 normal{};           // unit normal of the loop a -> b -> c (right-hand rule: the outward normal)
  // Accumulated rotation (degrees) of the transported frame around the loop, about `axis` flipped
  // to point along `normal` (about `normal` for a regular face): about +-90 or +-180 on a line.
  double turning_deg = 0;
  int valence = 4;         // the face's own label (against `normal`): 4 regular, else as SingularLine::valence
};
// Cost: three edge transports (a few closest-image matchings, projections on subdivided edges).
FaceHolonomy face_holonomy(const TetMesh& mesh, const FrameField& field, TetId tet, int local_face,
                           const SingularityOptions& options = {});

// Face holonomies, tet classes, lines (chains with valence and direction) and points.
// Precondition: field.size() == mesh.num_vertices(). Deterministic; lines are found from the
// lowest tet id (line ends first, then lines leaving points, then loops), points are numbered by
// their lowest tet. Cost: O(#E) closest-image matchings (plus projections on the few edges whose
// frames differ by more than subdivide_angle_deg) and O(#T) cube-group products.
SingularityGraph detect_singularities(const TetMesh& mesh, const FrameField& field, const SingularityOptions& options = {});

// The last step of detect_singularities: merges the points joined by junction links (see
// SingularityOptions::junction_link_tets) into one point holding the link's tets (classed `point`,
// though they have two singular faces), together with any point face-adjacent to a link tet. Lines
// and points are renumbered keeping their order (points by their lowest tet); ends and incidences
// follow. Returns the number of links merged. Cost: O(#T + lines + points).
std::size_t merge_junction_links(const TetMesh& mesh, SingularityGraph& graph, const SingularityOptions& options = {});

// The last step of detect_singularities: sets edge_length and spurious on lines and points (see
// SingularityOptions::spurious_line_edges). Returns the number of spurious lines. Cost: O(line tets).
std::size_t mark_spurious_features(const TetMesh& mesh, SingularityGraph& graph, const SingularityOptions& options = {});

}  // namespace dualblock
