#include "dualblock/io/colors_to_labels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "dualblock/geometry/classification_check.h"
#include "unit/geometry/geometry_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;

// Face colour of a point strictly inside a cube face: 1..6 for x=0, x=1, y=0, y=1, z=0, z=1.
int face_colour(const Vec3& p) {
  for (int axis = 0; axis < 3; ++axis) {
    if (p[axis] == 0) return 2 * axis + 1;
    if (p[axis] == 1) return 2 * axis + 2;
  }
  return 0;
}

// GMDS-like colours for grid_cube(n): corners get a vertex colour (1..8), cube-edge points a curve
// colour (1..12), face-interior points a surface colour (1..6); everything else 0.
VertexColors cube_colours(const TetMesh& mesh) {
  VertexColors c;
  const std::size_t nv = mesh.num_vertices();
  c.vertex.assign(nv, 0);
  c.curve.assign(nv, 0);
  c.surface.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = mesh.point(VertexId(static_cast<std::uint32_t>(v)));
    int extreme_axes = 0;
    for (int a = 0; a < 3; ++a) extreme_axes += (p[a] == 0 || p[a] == 1) ? 1 : 0;
    if (extreme_axes == 3) {
      c.vertex[v] = 1 + int(p[0]) + 2 * int(p[1]) + 4 * int(p[2]);
    } else if (extreme_axes == 2) {
      // Edge parallel to the free axis; colour from the free axis and the two fixed values.
      int free_axis = 0;
      while (p[free_axis] == 0 || p[free_axis] == 1) ++free_axis;
      const int a = (free_axis + 1) % 3, b = (free_axis + 2) % 3;
      c.curve[v] = 1 + 4 * free_axis + int(p[a]) + 2 * int(p[b]);
    } else if (extreme_axes == 1) {
      c.surface[v] = face_colour(p);
    }
  }
  return c;
}

TEST(ColorsToLabels, ColouredCubeGivesItsSixFaces) {
  for (int n : {2, 3}) {
    const TetMesh mesh = make_mesh(grid_cube(n));
    const VertexColors colours = cube_colours(mesh);
    const auto labels = face_labels_from_colors(mesh, colours);
    ASSERT_TRUE(labels.ok()) << labels.error().message;
    ASSERT_EQ(labels->size(), mesh.num_boundary_faces());
    std::size_t faces_without_surface_colour = 0;
    for (std::size_t f = 0; f < labels->size(); ++f) {
      const BoundaryFaceId id(static_cast<std::uint32_t>(f));
      // The centroid of a boundary face lies strictly inside its cube face.
      EXPECT_EQ((*labels)[f], face_colour(testing_geometry::face_centroid(mesh, id))) << "face " << f;
      bool any = false;
      for (VertexId v : mesh.boundary_face_vertices(id)) any = any || colours.surface[v.index()] > 0;
      faces_without_surface_colour += any ? 0 : 1;
    }
    // The propagation step was exercised: some corner triangles only touch curves and corners.
    EXPECT_GT(faces_without_surface_colour, 0u) << "n = " << n;
  }
}

TEST(ColorsToLabels, TopologyFromColoursMatchesTheColours) {
  const TetMesh mesh = make_mesh(grid_cube(3));
  const VertexColors colours = cube_colours(mesh);
  const auto g = build_topology_from_colors(mesh, colours);
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g->source, "colors");
  ASSERT_EQ(g->surfaces.size(), 6u);
  ASSERT_EQ(g->curves.size(), 12u);
  ASSERT_EQ(g->vertices.size(), 8u);
  for (std::size_t s = 0; s < 6; ++s) EXPECT_EQ(g->surfaces[s].source_tag, static_cast<int>(s) + 1);
  std::set<int> vertex_tags, curve_tags;
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
    const Classification c = g->vertex_classification[v];
    if (c.dim == 0) {
      EXPECT_EQ(g->vertices[c.id].source_tag, colours.vertex[v]);
    } else if (c.dim == 1) {
      EXPECT_EQ(g->curves[c.id].source_tag, colours.curve[v]);
    } else if (c.dim == 2) {
      EXPECT_EQ(g->surfaces[c.id].source_tag, colours.surface[v]);
    }
  }
  for (const GeomVertex& v : g->vertices) vertex_tags.insert(v.source_tag);
  for (const GeomCurve& c : g->curves) curve_tags.insert(c.source_tag);
  EXPECT_EQ(vertex_tags.size(), 8u);
  EXPECT_EQ(curve_tags.size(), 12u);
  EXPECT_EQ(g->count_curves(CurveKind::sharp), 12u);
  EXPECT_TRUE(check_classification(mesh, *g).ok());
  const Status consistent = check_colors_consistency(mesh, colours, *g);
  EXPECT_TRUE(consistent.ok()) << (consistent.ok() ? "" : consistent.error().message);
}

TEST(ColorsToLabels, VertexColourOffTheTopologyIsReported) {
  const TetMesh mesh = make_mesh(grid_cube(3));
  VertexColors colours = cube_colours(mesh);
  const auto g = build_topology_from_colors(mesh, colours);
  ASSERT_TRUE(g.ok());
  colours.vertex[1] = 9;   // on a curve
  colours.vertex[5] = 10;  // (1/3, 1/3, 0): on a surface
  const Status s = check_colors_consistency(mesh, colours, *g);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("vertex 1 has vertex colour 9"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("curve 0"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("(2 coloured vertices"), std::string::npos) << s.error().message;
}

TEST(ColorsToLabels, DisagreeingSurfaceColoursAreAnError) {
  const TetMesh mesh = make_mesh(grid_cube(3));
  VertexColors colours = cube_colours(mesh);
  colours.surface[5] = 4;  // (1/3, 1/3, 0) is on the z=0 face, colour 5
  const auto labels = face_labels_from_colors(mesh, colours);
  ASSERT_FALSE(labels.ok());
  const std::string& m = labels.error().message;
  EXPECT_NE(m.find("boundary face"), std::string::npos) << m;
  EXPECT_NE(m.find("different surface colours 4 and 5"), std::string::npos) << m;
}

TEST(ColorsToLabels, FacesWithoutAnyColourAreAnError) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  VertexColors colours = cube_colours(mesh);
  std::fill(colours.surface.begin(), colours.surface.end(), 0);
  const auto labels = face_labels_from_colors(mesh, colours);
  ASSERT_FALSE(labels.ok());
  EXPECT_NE(labels.error().message.find("boundary face 0 "), std::string::npos) << labels.error().message;
  EXPECT_NE(labels.error().message.find("(48 such boundary faces)"), std::string::npos) << labels.error().message;
}

TEST(ColorsToLabels, WrongArraySizesAreErrors) {
  const TetMesh mesh = make_mesh(grid_cube(1));
  VertexColors colours = cube_colours(mesh);
  colours.surface.pop_back();
  auto labels = face_labels_from_colors(mesh, colours);
  ASSERT_FALSE(labels.ok());
  EXPECT_NE(labels.error().message.find("BND_SURFACE_COLOR: 7 values for 8 points"), std::string::npos);
  colours = cube_colours(mesh);
  colours.curve.resize(3);
  labels = face_labels_from_colors(mesh, colours);
  ASSERT_FALSE(labels.ok());
  EXPECT_NE(labels.error().message.find("BND_CURVE_COLOR"), std::string::npos);
}

}  // namespace
}  // namespace dualblock
