#include "dualblock/geometry/feature_tagging.h"

#include <gtest/gtest.h>

#include "dualblock/geometry/classification_check.h"
#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;

TEST(FeatureTagging, OneSharpEndIsACorner) {
  // Two tets touching along edge 0-1, one surface each: a single-segment curve whose ends are
  // geometric vertices with one sharp curve end each.
  const TetMesh mesh = make_mesh(fixtures::two_tets_sharing_edge());
  std::vector<int> labels(mesh.num_boundary_faces());
  for (std::size_t f = 0; f < labels.size(); ++f) {
    labels[f] = mesh.boundary_face_tet(BoundaryFaceId(static_cast<std::uint32_t>(f))).value + 1;
  }
  const auto g = build_topology_from_face_labels(mesh, labels);
  ASSERT_TRUE(g.ok());
  ASSERT_EQ(g->curves.size(), 1u);
  EXPECT_EQ(g->curves[0].kind, CurveKind::sharp);
  EXPECT_NEAR(g->curves[0].max_dihedral_deg, 180.0, 1e-9);  // the two tets' z=0 faces face opposite ways
  ASSERT_EQ(g->vertices.size(), 2u);
  EXPECT_TRUE(g->vertices[0].corner);
  EXPECT_TRUE(g->vertices[1].corner);
  EXPECT_TRUE(check_classification(mesh, *g).ok());
}

TEST(FeatureTagging, StraightSplitOfASharpCurveIsNotACorner) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
  ASSERT_TRUE(g.ok());
  // Split curve 0 (x axis, vertices 0 - 1 - 2) at its middle vertex 1.
  GeomCurve& first = g->curves[0];
  ASSERT_EQ(first.segments.size(), 2u);
  ASSERT_EQ(first.segments[0][1], VertexId(1));
  const GeomVertexId middle(static_cast<std::uint32_t>(g->vertices.size()));
  GeomVertex m;
  m.position = mesh.point(VertexId(1));
  GeomCurve second = first;
  second.segments = {first.segments[1]};
  second.vertices = {middle, first.vertices[1]};
  first.segments.resize(1);
  first.vertices = {first.vertices[0], middle};
  const CurveId second_id(static_cast<std::uint32_t>(g->curves.size()));
  m.curves = {CurveId(0), second_id};
  g->curves.push_back(second);
  g->vertices.push_back(m);
  g->vertex_classification[1] = {0, middle.value};

  tag_features(mesh, *g);
  EXPECT_FALSE(g->vertices[middle.index()].corner);
  for (std::size_t v = 0; v < 8; ++v) EXPECT_TRUE(g->vertices[v].corner);
  EXPECT_EQ(g->curves[second_id.index()].kind, CurveKind::sharp);

  // Even a zero corner angle leaves a straight continuation (a turn of exactly 0) a non-corner.
  tag_features(mesh, *g, {.smooth_angle_deg = 30, .corner_angle_deg = 0});
  EXPECT_FALSE(g->vertices[middle.index()].corner);
}

TEST(FeatureTagging, IsolatedVertexIsACornerAndSmoothOnlyIsNot) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
  ASSERT_TRUE(g.ok());
  GeomVertex isolated;
  isolated.position = mesh.point(VertexId(4));  // (1/2, 1/2, 0), inside the bottom face
  g->vertices.push_back(isolated);
  tag_features(mesh, *g);
  EXPECT_TRUE(g->vertices.back().corner);
  // With every curve smooth (threshold above 90 degrees), the cube corners are no corners.
  tag_features(mesh, *g, {.smooth_angle_deg = 95, .corner_angle_deg = 30});
  EXPECT_EQ(g->count_curves(CurveKind::smooth), 12u);
  for (std::size_t v = 0; v < 8; ++v) EXPECT_FALSE(g->vertices[v].corner);
  EXPECT_TRUE(g->vertices.back().corner);
}

}  // namespace
}  // namespace dualblock
