#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "dualblock/sheets/dual_sheet.h"
#include "sheet_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using sheet_testing::constant_field;
using sheet_testing::empty_graph;
using Quat = Eigen::Quaterniond;

GeometryModel cube_geometry(const TetMesh& mesh) {
  auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
  EXPECT_TRUE(g.ok());
  return std::move(g).value();
}

BoundaryFaceId face_with_normal(const TetMesh& mesh, const Vec3& n, std::size_t skip = 0) {
  for (std::uint32_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    if (norm(mesh.boundary_face_normal(BoundaryFaceId(f)) - n) < 1e-9) {
      if (skip == 0) return BoundaryFaceId(f);
      --skip;
    }
  }
  return BoundaryFaceId();
}

bool touches(const TetMesh& mesh, TetId t, int axis, double value) {
  for (VertexId v : mesh.tet_vertices(t))
    if (std::abs(mesh.point(v)[axis] - value) < 1e-12) return true;
  return false;
}

TEST(BoundarySheet, CubeFaceSheetStaysInItsLayerAndEndsAtTheSharpEdges) {
  const int n = 5;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  ASSERT_EQ(geometry.surfaces.size(), 6u);
  ASSERT_EQ(geometry.count_curves(CurveKind::sharp), 12u);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  for (std::size_t skip : {0u, 7u, 31u}) {
    const BoundaryFaceId face = face_with_normal(mesh, {0, 0, -1}, skip);
    ASSERT_TRUE(face.valid());
    auto r = trace_boundary_sheet(mesh, geometry, field, sing, face);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const DualSheet& s = *r;
    EXPECT_EQ(s.kind, SheetKind::boundary);
    EXPECT_EQ(s.status, SheetStatus::closed);
    EXPECT_NEAR(s.start_normal[2], -1.0, 1e-12);
    for (const SheetStop& stop : s.stops) EXPECT_EQ(stop.reason, SheetStop::Reason::boundary_layer_end);
    // Exactly the tets touching z = 0: the first layer of cells.
    std::vector<TetId> layer;
    for (std::uint32_t t = 0; t < mesh.num_tets(); ++t)
      if (touches(mesh, TetId(t), 2, 0.0)) layer.push_back(TetId(t));
    EXPECT_EQ(s.tets(), layer);
    EXPECT_EQ(layer.size(), 6u * n * n);
    // Flat at half the first layer (midpoints of the edges leaving z = 0); open only along the four
    // side faces (the sharp edges of z = 0).
    for (const EdgeCut& c : s.cuts) EXPECT_NEAR(c.point[2], 0.5 / n, 1e-12);
    for (const SheetTetPiece& p : s.pieces) EXPECT_NEAR(p.normal[2], -1.0, 1e-12);
    const auto edges = sheet_testing::surface_edges(s);
    EXPECT_EQ(edges.overused, 0u);
    EXPECT_EQ(edges.misoriented, 0u);
    EXPECT_EQ(edges.open.size(), 4u * 2 * n);  // each boundary cell side is cut by one segment per tet face
    for (const auto& e : edges.open) {
      const Vec3 a = s.surface_points[e[0]], b = s.surface_points[e[1]];
      bool side = false;
      for (int k = 0; k < 2; ++k)
        for (double v : {0.0, 1.0}) side = side || (std::abs(a[k] - v) < 1e-12 && std::abs(b[k] - v) < 1e-12);
      EXPECT_TRUE(side);
    }
  }
}

TEST(BoundarySheet, TiltedFieldStillGivesTheWholeLayer) {
  // A field tilted by 20 degrees about x: a traced plane would leave the first layer; the boundary
  // sheet stays in it (its sides are the layer's), and its normals are the field's tilted axis.
  const int n = 6;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  const Quat q(Eigen::AngleAxisd(20 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()));
  const FrameField field = constant_field(mesh, q);
  const SingularityGraph sing = empty_graph(mesh);
  const BoundaryFaceId face = face_with_normal(mesh, {0, 0, -1}, 40);
  ASSERT_TRUE(face.valid());
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, face);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DualSheet& s = *r;
  EXPECT_EQ(s.status, SheetStatus::closed);
  EXPECT_TRUE(s.stops.empty());
  std::vector<TetId> layer;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t)
    if (touches(mesh, TetId(t), 2, 0.0)) layer.push_back(TetId(t));
  EXPECT_EQ(s.tets(), layer);
  const Eigen::Vector3d axis = -q.toRotationMatrix().col(2);
  for (const SheetTetPiece& p : s.pieces) EXPECT_NEAR(p.normal[0] * axis.x() + p.normal[1] * axis.y() + p.normal[2] * axis.z(), 1.0, 1e-12);
}

TEST(BoundarySheet, CornerFaceStartsInTheLayer) {
  // Every boundary face of the corner cell: the start moves to a crossed tet when needed.
  const TetMesh mesh = make_mesh(grid_cube(3));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  for (std::uint32_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    auto r = trace_boundary_sheet(mesh, geometry, field, sing, BoundaryFaceId(f));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->status, SheetStatus::closed);
    EXPECT_EQ(r->tets().size(), 6u * 9);  // one layer of cells along the face's side of the cube
  }
}

TEST(BoundarySheet, BadFaceIsAnError) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, BoundaryFaceId(static_cast<std::uint32_t>(mesh.num_boundary_faces())));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("boundary face"), std::string::npos);
}

}  // namespace
}  // namespace dualblock
