#pragma once
// Dual structures made of planar sheets on a grid cube, built directly (not traced), so the
// dual and blocks stages can be tested on exact configurations.
#include <gtest/gtest.h>

#include <vector>

#include "dualblock/dual/dual_structure.h"
#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "support/fixtures.h"

namespace dualblock::testing {

struct Cube {
  TetMesh mesh;
  GeometryModel geometry;
  SingularityGraph singularities;
};

inline Cube make_cube(int n) {
  Cube c;
  c.mesh = fixtures::make_mesh(fixtures::grid_cube(n));
  auto geometry = build_topology_from_face_labels(c.mesh, detect_surface_labels(c.mesh));
  EXPECT_TRUE(geometry.ok());
  c.geometry = std::move(*geometry);
  c.singularities.tet_class.assign(c.mesh.num_tets(), TetSingularity::regular);
  c.singularities.singular_faces.assign(c.mesh.num_tets(), 0);
  c.singularities.tet_line.assign(c.mesh.num_tets(), UINT32_MAX);
  c.singularities.tet_point.assign(c.mesh.num_tets(), UINT32_MAX);
  return c;
}

// The sheet of the plane {x : (x - origin).normal = 0}: the tets it crosses and its edge cuts.
inline DualSheet plane_sheet(const TetMesh& mesh, const Vec3& origin, const Vec3& normal) {
  DualSheet sheet;
  auto side = [&](VertexId v) { return dot(mesh.point(v) - origin, normal); };
  for (std::uint32_t e = 0; e < mesh.num_edges(); ++e) {
    const auto ev = mesh.edge_vertices(EdgeId(e));
    const double a = side(ev[0]), b = side(ev[1]);
    if ((a < 0) == (b < 0)) continue;
    const double t = a / (a - b);
    sheet.cuts.push_back({EdgeId(e), 0, t, mesh.point(ev[0]) + t * (mesh.point(ev[1]) - mesh.point(ev[0])), normal});
  }
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    int neg = 0;
    for (VertexId v : mesh.tet_vertices(TetId(t))) neg += side(v) < 0 ? 1 : 0;
    if (neg > 0 && neg < 4) sheet.pieces.push_back({TetId(t), 0, normal, 0});
  }
  return sheet;
}

struct Planes {
  std::vector<DualSheet> sheets;
  std::vector<SheetRef> refs() const {
    std::vector<SheetRef> r;
    for (std::size_t i = 0; i < sheets.size(); ++i) r.push_back({static_cast<std::uint32_t>(i + 1), &sheets[i]});
    return r;
  }
};

}  // namespace dualblock::testing
