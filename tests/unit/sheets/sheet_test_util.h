#pragma once
// Helpers shared by the sheet tests: constant frame fields, empty singularity graphs, plane checks.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

#include "dualblock/frame/frame_field.h"
#include "dualblock/frame/frame_math.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock::sheet_testing {

inline FrameField constant_field(const TetMesh& mesh, const Eigen::Quaterniond& q) {
  FrameField f;
  f.source = "test";
  const Eigen::Quaterniond u = q.normalized();
  f.rotations.assign(mesh.num_vertices(), u);
  f.sh.assign(mesh.num_vertices(), sh_of_rotation(u.toRotationMatrix()));
  return f;
}

inline SingularityGraph empty_graph(const TetMesh& mesh) {
  SingularityGraph g;
  g.tet_class.assign(mesh.num_tets(), TetSingularity::regular);
  g.singular_faces.assign(mesh.num_tets(), 0);
  g.tet_line.assign(mesh.num_tets(), UINT32_MAX);
  g.tet_point.assign(mesh.num_tets(), UINT32_MAX);
  return g;
}

// Tets with vertices on both sides of the plane (a vertex on it counts on side `zero_side`).
inline std::vector<TetId> plane_tets(const TetMesh& mesh, const Vec3& c, const Vec3& n, int zero_side = 1) {
  std::vector<TetId> out;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    int plus = 0;
    for (int i = 0; i < 4; ++i) {
      const double d = dot(n, mesh.point(mesh.tet_vertex(TetId(t), i)) - c);
      plus += d > 0 || (d == 0 && zero_side > 0);
    }
    if (plus != 0 && plus != 4) out.push_back(TetId(t));
  }
  return out;
}

// Surface edges (point pairs) used by one triangle only, and whether any edge is used by more than
// two triangles or twice in the same direction (an orientation flip).
struct SurfaceEdges {
  std::vector<std::array<std::uint32_t, 2>> open;
  std::size_t overused = 0;
  std::size_t misoriented = 0;
};
inline SurfaceEdges surface_edges(const DualSheet& s) {
  std::map<std::array<std::uint32_t, 2>, std::array<int, 2>> uses;  // (lo, hi) -> (forward, backward)
  for (const auto& t : s.surface_triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      auto& u = uses[{std::min(a, b), std::max(a, b)}];
      ++u[a < b ? 0 : 1];
    }
  }
  SurfaceEdges out;
  for (const auto& [e, u] : uses) {
    if (u[0] + u[1] == 1) out.open.push_back(e);
    if (u[0] + u[1] > 2) ++out.overused;
    if (u[0] > 1 || u[1] > 1) ++out.misoriented;
  }
  return out;
}

inline bool on_unit_cube_boundary(const Vec3& p, double tol = 1e-9) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(p[k]) < tol || std::abs(p[k] - 1) < tol) return true;
  return false;
}

}  // namespace dualblock::sheet_testing
