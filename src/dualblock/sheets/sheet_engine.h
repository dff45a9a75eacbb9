#pragma once
// Internal to sheets/: the propagation engine shared by trace_sheet and trace_boundary_sheet, the
// face tracer (Algorithm 2's fieldApprox) and the display surface. Not part of the public API.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "dualblock/sheets/dual_sheet.h"

namespace dualblock::sheet_detail {

inline constexpr std::uint32_t kNone = UINT32_MAX;

// Local edge index of tet-local vertices (i, j), i != j (inverse of kLocalEdgeVertices).
inline constexpr std::array<std::array<int, 4>, 4> kLocalEdgeOf = {{{-1, 0, 1, 2}, {0, -1, 3, 4}, {1, 3, -1, 5}, {2, 4, 5, -1}}};

// The cut edges of a piece with vertex sides `signs` (bit k: local vertex k positive), as local
// edges in cycle order (consecutive ones share a face). Triangles turn along the normal that points
// to the positive side; quads are in cycle order only. Returns 3, 4, or 0 (no cut).
inline int polygon_cycle(std::uint8_t signs, std::array<int, 4>& edges) {
  int plus = 0;
  for (int k = 0; k < 4; ++k) plus += (signs >> k) & 1;
  auto positive = [&](int k) { return ((signs >> k) & 1) != 0; };
  if (plus == 1 || plus == 3) {
    int i = 0;
    for (int k = 0; k < 4; ++k)
      if (positive(k) == (plus == 1)) i = k;
    // (i, f0), (i, f1), (i, f2) in the outward order of the face opposite i turns away from i.
    const auto& f = kLocalFaceVertices[i];
    edges = {kLocalEdgeOf[i][f[0]], kLocalEdgeOf[i][f[1]], kLocalEdgeOf[i][f[2]], -1};
    if (positive(i)) std::swap(edges[1], edges[2]);
    return 3;
  }
  if (plus == 2) {
    std::array<int, 2> pv{}, nv{};
    int np = 0, nn = 0;
    for (int k = 0; k < 4; ++k) (positive(k) ? pv[np++] : nv[nn++]) = k;
    edges = {kLocalEdgeOf[pv[0]][nv[0]], kLocalEdgeOf[pv[0]][nv[1]], kLocalEdgeOf[pv[1]][nv[1]], kLocalEdgeOf[pv[1]][nv[0]]};
    return 4;
  }
  return 0;
}

// The tets a boundary sheet may cross (see trace_boundary_sheet in dual_sheet.h).
struct BoundaryLayer {
  const GeometryModel* geometry = nullptr;
  std::vector<char> surfaces;  // per surface: in the layer
  std::vector<char> curves;    // per curve: bounds a layer surface
  // The sheet is the level set {distance to the layer's surfaces = offset}: vertices nearer than
  // `offset` are on its positive (surface) side. The offset keeps zone tets between the sheet and
  // the surface (the primal nodes on the surface live there) and stays clear of singular lines that
  // run along the surface. distance: per vertex, the exact distance to the layer surfaces' boundary
  // triangles inside the computed band (0 on their closure), +infinity outside it.
  std::vector<double> distance;
  double offset = 0;
  bool vertex_in(const TetMesh& mesh, VertexId v) const;  // distance[v] < offset
  // Parameter from a to b where the edge crosses the level set (a and b on different sides).
  double cut_parameter(VertexId a, VertexId b) const;
  bool contains(const TetMesh& mesh, TetId t) const;      // has a vertex_in vertex
  bool on_closure(VertexId v) const;                      // on the closure of the layer's surfaces
};

struct StartSpec {
  TetId tet;
  Vec3 point{};          // the first cut plane goes through it
  bool at_centre = true;  // frame interpolated at the centre (else at `point`)
  Vec3 direction{};
  SheetKind kind = SheetKind::field;
  const BoundaryLayer* layer = nullptr;  // null: no layer restriction
};

// The first tet of a level-set sheet: `start` when the level set crosses it and it is regular, else the
// first such tet in breadth-first order over face neighbours inside the layer; invalid when none.
TetId first_crossed_tet(const TetMesh& mesh, const BoundaryLayer& layer, const SingularityGraph& singularities,
                        TetId start);

// The tet holding a picked point. Errors: a point not finite, or outside the mesh (names the nearest tet).
Expected<TetId> locate_pick(const TetLocator& locator, const Vec3& point);

std::string fmt_point(const Vec3& p);  // "(x, y, z)", 6 significant digits

// Sets the cut and piece normals of a level-set sheet from the level set (towards the layer side):
// boundary and plane sheets are geometric, whatever the field does.
void orient_by_level_set(const TetMesh& mesh, const BoundaryLayer& layer, DualSheet& sheet);

// Algorithm 1 from a validated start (regular tet, nonzero direction).
DualSheet run_trace(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                    const SheetOptions& options, const StartSpec& start);

// Checks shared by the entry points: sizes, start tet (regular), direction (nonzero, finite).
Status check_trace_inputs(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                          TetId start, const Vec3& direction);

// fieldApprox (Algorithm 2, line 5): the sheet's trace inside face (A, B, C) from the cut at
// parameter s in (0,1) of edge A->B, with normal n_in there. The trace direction is
// normalize(n(x) x face_normal), oriented into the face and kept continuous, where n(x) is the axis of
// the frame blended from the (already matched) corner quaternions that is closest to n_in at the
// start; it is integrated by 4th-order Runge-Kutta steps until it leaves the face.
struct FaceTrace {
  bool ok = false;  // false: the sheet is tangent to the face, the path turned back or did not exit
  int exit = 0;     // 0: through edge A-C, 1: through edge B-C
  double tau = 0;   // exit parameter from A (exit 0) or B (exit 1) towards C, in [0, 1]
  Vec3 normal{};    // n at the exit (unit)
  int steps = 0;
};
FaceTrace trace_face(const std::array<Vec3, 3>& corners, const std::array<Eigen::Quaterniond, 3>& frames, double s,
                     const Vec3& n_in, double step_fraction, int max_steps);

// The signed axis of q closest to v (unit).
Vec3 closest_axis(const Eigen::Quaterniond& q, const Vec3& v);

// Fills sheet.surface_points / surface_triangles from sheet.pieces and sheet.cuts.
// piece_signs[i]: bit k set when local vertex k of pieces[i].tet lies on the positive side.
void build_display_surface(const TetMesh& mesh, const std::vector<std::uint8_t>& piece_signs, DualSheet& sheet);

}  // namespace dualblock::sheet_detail
