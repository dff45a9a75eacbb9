#include "dualblock/geometry/feature_detection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "dualblock/geometry/classification_check.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "geometry_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using testing_geometry::classification_counts;

// Facts every cube topology must satisfy, whatever its orientation in space.
void expect_cube_topology(const TetMesh& mesh, const GeometryModel& g, int n) {
  ASSERT_EQ(g.surfaces.size(), 6u);
  ASSERT_EQ(g.curves.size(), 12u);
  ASSERT_EQ(g.vertices.size(), 8u);
  ASSERT_EQ(g.volumes.size(), 1u);
  EXPECT_EQ(g.count_curves(CurveKind::sharp), 12u);
  for (const GeomCurve& c : g.curves) {
    EXPECT_EQ(c.kind, CurveKind::sharp);
    EXPECT_EQ(c.vertices.size(), 2u);
    EXPECT_EQ(c.surfaces.size(), 2u);
    EXPECT_EQ(c.segments.size(), static_cast<std::size_t>(n));
    EXPECT_NEAR(c.max_dihedral_deg, 90.0, 1e-9);
    EXPECT_LT(c.vertices[0], c.vertices[1]);
    // Segments are a walk from vertices[0] to vertices[1].
    EXPECT_EQ(mesh.point(c.segments.front()[0]), g.vertices[c.vertices[0].index()].position);
    EXPECT_EQ(mesh.point(c.segments.back()[1]), g.vertices[c.vertices[1].index()].position);
    for (std::size_t i = 1; i < c.segments.size(); ++i) EXPECT_EQ(c.segments[i][0], c.segments[i - 1][1]);
  }
  for (const GeomVertex& v : g.vertices) {
    EXPECT_TRUE(v.corner);
    EXPECT_EQ(v.curves.size(), 3u);
  }
  for (const GeomSurface& s : g.surfaces) {
    EXPECT_EQ(s.curves.size(), 4u);
    EXPECT_EQ(s.faces.size(), static_cast<std::size_t>(2 * n * n));
    ASSERT_EQ(s.volumes.size(), 1u);
    EXPECT_EQ(s.volumes[0], VolumeId(0));
  }
  EXPECT_EQ(g.volumes[0].surfaces.size(), 6u);
  const auto counts = classification_counts(g);
  EXPECT_EQ(counts[0], 8u);
  EXPECT_EQ(counts[1], static_cast<std::size_t>(12 * (n - 1)));
  EXPECT_EQ(counts[2], static_cast<std::size_t>(6 * (n - 1) * (n - 1)));
  EXPECT_EQ(counts[3], static_cast<std::size_t>((n - 1) * (n - 1) * (n - 1)));
  const Status check = check_classification(mesh, g);
  EXPECT_TRUE(check.ok()) << (check.ok() ? "" : check.error().message);
}

TEST(FeatureDetection, GridCubeHasSixSurfaces) {
  const TetMesh mesh = make_mesh(grid_cube(3));
  const std::vector<int> labels = detect_surface_labels(mesh);
  ASSERT_EQ(labels.size(), mesh.num_boundary_faces());
  EXPECT_EQ(labels[0], 1);  // the region of face 0 is numbered first
  std::map<int, std::size_t> sizes;
  for (int l : labels) ++sizes[l];
  ASSERT_EQ(sizes.size(), 6u);
  for (int l = 1; l <= 6; ++l) EXPECT_EQ(sizes[l], 18u);
  // Each region is planar: one normal per label.
  std::map<int, Vec3> normal;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const Vec3 n = mesh.boundary_face_normal(BoundaryFaceId(static_cast<std::uint32_t>(f)));
    if (!normal.count(labels[f])) normal[labels[f]] = n;
    EXPECT_LT(norm(n - normal[labels[f]]), 1e-12);
  }
  // Labels are numbered by the smallest face of each region.
  std::vector<std::size_t> first(7, labels.size());
  for (std::size_t f = labels.size(); f-- > 0;) first[labels[f]] = f;
  for (int l = 2; l <= 6; ++l) EXPECT_LT(first[l - 1], first[l]);
}

TEST(FeatureDetection, LargeFeatureAngleGivesOneSurfaceAndNoCurves) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  const std::vector<int> labels = detect_surface_labels(mesh, {.feature_angle_deg = 100});
  EXPECT_EQ(std::set<int>(labels.begin(), labels.end()), std::set<int>{1});
  const auto g = build_topology_from_face_labels(mesh, labels);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->surfaces.size(), 1u);
  EXPECT_EQ(g->curves.size(), 0u);
  EXPECT_EQ(g->vertices.size(), 0u);
  const auto counts = classification_counts(*g);
  EXPECT_EQ(counts[2], 26u);
  EXPECT_EQ(counts[3], 1u);
  EXPECT_TRUE(check_classification(mesh, *g).ok());
}

TEST(TopologyFromLabels, GridCube3) {
  const TetMesh mesh = make_mesh(grid_cube(3));
  const auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g->source, "features");
  expect_cube_topology(mesh, *g, 3);
  // Exactly the counts of the brief for n = 3.
  const auto counts = classification_counts(*g);
  EXPECT_EQ(counts, (std::array<std::size_t, 4>{8, 24, 24, 8}));
  for (std::size_t s = 0; s < 6; ++s) EXPECT_EQ(g->surfaces[s].source_tag, static_cast<int>(s) + 1);
  // Geometric vertices are the cube corners, in ascending mesh id: (0,0,0) first, (1,1,1) last.
  EXPECT_EQ(g->vertices.front().position, (Vec3{0, 0, 0}));
  EXPECT_EQ(g->vertices.back().position, (Vec3{1, 1, 1}));
  EXPECT_EQ(g->vertex_classification[0], (Classification{0, 0}));
  EXPECT_EQ(g->vertex_classification[63], (Classification{0, 7}));
  EXPECT_EQ(g->vertex_classification[1], (Classification{1, 0}));  // (1/3, 0, 0) on the first curve
  EXPECT_EQ(g->vertex_classification[21].dim, 3);                  // (1/3, 1/3, 1/3)
}

TEST(TopologyFromLabels, GridCube1And2) {
  for (int n : {1, 2}) {
    const TetMesh mesh = make_mesh(grid_cube(n));
    const auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
    ASSERT_TRUE(g.ok());
    expect_cube_topology(mesh, *g, n);
  }
}

TEST(TopologyFromLabels, RotatedGridCube) {
  const TetMesh mesh = make_mesh(grid_cube(3, {1, 2, 3}, 0.7));
  const auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
  ASSERT_TRUE(g.ok());
  expect_cube_topology(mesh, *g, 3);
  EXPECT_EQ(classification_counts(*g), (std::array<std::size_t, 4>{8, 24, 24, 8}));
}

TEST(TopologyFromLabels, IsDeterministic) {
  const TetMesh mesh = make_mesh(grid_cube(3, {0, 1, 1}, 0.3));
  const auto labels = detect_surface_labels(mesh);
  const auto a = build_topology_from_face_labels(mesh, labels);
  const auto b = build_topology_from_face_labels(mesh, labels);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->vertex_classification, b->vertex_classification);
  ASSERT_EQ(a->curves.size(), b->curves.size());
  for (std::size_t c = 0; c < a->curves.size(); ++c) {
    EXPECT_EQ(a->curves[c].segments, b->curves[c].segments);
    EXPECT_EQ(a->curves[c].vertices, b->curves[c].vertices);
  }
}

TEST(TopologyFromLabels, LabelsKeepTheirTagsInAscendingOrder) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  std::vector<int> labels = detect_surface_labels(mesh);
  for (int& l : labels) l = 70 - 10 * l;  // 60, 50, ..., 10
  const auto g = build_topology_from_face_labels(mesh, labels, {.source = "references"});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->source, "references");
  ASSERT_EQ(g->surfaces.size(), 6u);
  for (std::size_t s = 0; s < 6; ++s) EXPECT_EQ(g->surfaces[s].source_tag, 10 * static_cast<int>(s + 1));
  for (std::size_t f = 0; f < labels.size(); ++f) {
    EXPECT_EQ(g->surfaces[g->face_surface[f].index()].source_tag, labels[f]);
  }
}

TEST(TopologyFromLabels, WrongLabelCountIsAnError) {
  const TetMesh mesh = make_mesh(grid_cube(1));
  const auto g = build_topology_from_face_labels(mesh, std::vector<int>(5, 1));
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message.find("5 labels for 12 boundary faces"), std::string::npos) << g.error().message;
}

// grid_cube(2) whose top half x > 1/2 is folded up by `fold_deg` along the line x = 1/2, z = 1.
TetMesh folded_cube(double fold_deg) {
  fixtures::TetFixture f = grid_cube(2);
  const double t = std::tan(fold_deg * std::numbers::pi / 180.0);
  for (Vec3& p : f.points) p[2] *= 1 + std::max(0.0, p[0] - 0.5) * t;
  return make_mesh(std::move(f));
}

TEST(TopologyFromLabels, ShallowFoldIsASmoothCurve) {
  const TetMesh mesh = folded_cube(10);
  // At the default 30 degrees the fold is not a feature: a cube-like topology.
  std::vector<int> labels = detect_surface_labels(mesh);
  EXPECT_EQ(std::set<int>(labels.begin(), labels.end()).size(), 6u);
  // Split the top into two surfaces along the fold.
  int top = 0;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const BoundaryFaceId id(static_cast<std::uint32_t>(f));
    if (testing_geometry::face_centroid(mesh, id)[2] > 0.99) top = labels[f];
  }
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const BoundaryFaceId id(static_cast<std::uint32_t>(f));
    if (labels[f] == top && testing_geometry::face_centroid(mesh, id)[0] > 0.5) labels[f] = 100;
  }
  const auto g = build_topology_from_face_labels(mesh, labels);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->surfaces.size(), 7u);
  // The two top edges crossing the fold are split there: 12 + 2 + the fold itself.
  EXPECT_EQ(g->curves.size(), 15u);
  EXPECT_EQ(g->vertices.size(), 10u);
  EXPECT_EQ(g->count_curves(CurveKind::smooth), 1u);
  EXPECT_EQ(g->count_curves(CurveKind::sharp), 14u);
  for (const GeomCurve& c : g->curves) {
    if (c.kind != CurveKind::smooth) continue;
    EXPECT_NEAR(c.max_dihedral_deg, 10.0, 1e-9);
    EXPECT_EQ(c.segments.size(), 2u);
    EXPECT_EQ(c.vertices.size(), 2u);
  }
  // The fold's ends continue a sharp curve with a 10 degree turn: not corners.
  std::size_t corners = 0;
  for (const GeomVertex& v : g->vertices) {
    if (v.corner) {
      ++corners;
    } else {
      EXPECT_DOUBLE_EQ(v.position[0], 0.5);
      EXPECT_EQ(v.curves.size(), 3u);
    }
  }
  EXPECT_EQ(corners, 8u);
  EXPECT_TRUE(check_classification(mesh, *g).ok());

  // A feature angle below the fold's finds the same seven surfaces by itself.
  const auto fine = detect_surface_labels(mesh, {.feature_angle_deg = 5});
  EXPECT_EQ(std::set<int>(fine.begin(), fine.end()).size(), 7u);
  const auto g5 = build_topology_from_face_labels(mesh, fine);
  ASSERT_TRUE(g5.ok());
  EXPECT_EQ(g5->count_curves(CurveKind::smooth), 1u);
  // With a smooth-angle threshold below the fold it becomes sharp, and the fold ends corners.
  const auto sharp = build_topology_from_face_labels(mesh, fine, {.tagging = {.smooth_angle_deg = 5, .corner_angle_deg = 5}});
  ASSERT_TRUE(sharp.ok());
  EXPECT_EQ(sharp->count_curves(CurveKind::smooth), 0u);
  for (const GeomVertex& v : sharp->vertices) EXPECT_TRUE(v.corner);
}

TEST(TopologyFromLabels, ClosedLoopWithoutVertex) {
  // Top face against the rest: one closed curve with no vertex.
  const TetMesh mesh = make_mesh(grid_cube(2));
  std::vector<int> labels(mesh.num_boundary_faces(), 2);
  for (std::size_t f = 0; f < labels.size(); ++f) {
    if (testing_geometry::face_centroid(mesh, BoundaryFaceId(static_cast<std::uint32_t>(f)))[2] > 0.99) labels[f] = 1;
  }
  auto g = build_topology_from_face_labels(mesh, labels);
  ASSERT_TRUE(g.ok());
  ASSERT_EQ(g->curves.size(), 1u);
  EXPECT_EQ(g->vertices.size(), 0u);
  const GeomCurve& loop = g->curves[0];
  EXPECT_TRUE(loop.vertices.empty());
  EXPECT_EQ(loop.segments.size(), 8u);
  EXPECT_EQ(loop.kind, CurveKind::sharp);
  EXPECT_EQ(loop.segments.front()[0], loop.segments.back()[1]);
  EXPECT_EQ(classification_counts(*g), (std::array<std::size_t, 4>{0, 8, 18, 1}));
  EXPECT_TRUE(check_classification(mesh, *g).ok());

  // The same loop closing on one vertex counts two sharp ends: a corner where it turns 90 degrees
  // (the cube corner 18 = (0,0,1)), not where it runs straight (vertex 19 = (1/2,0,1)).
  for (std::uint32_t m : {18u, 19u}) {
    GeometryModel h = *g;
    GeomVertex v;
    v.position = mesh.point(VertexId(m));
    v.curves = {CurveId(0)};
    h.vertices = {v};
    h.curves[0].vertices = {GeomVertexId(0)};
    h.vertex_classification[m] = {0, 0};
    tag_features(mesh, h);
    EXPECT_EQ(h.vertices[0].corner, m == 18u) << "vertex " << m;
    EXPECT_TRUE(check_classification(mesh, h).ok());
  }
}

TEST(TopologyFromLabels, NonManifoldEdgeIsASeamWithoutCorners) {
  const TetMesh mesh = make_mesh(fixtures::two_tets_sharing_edge());
  const auto g = build_topology_from_face_labels(mesh, std::vector<int>(mesh.num_boundary_faces(), 7));
  ASSERT_TRUE(g.ok());
  ASSERT_EQ(g->curves.size(), 1u);
  EXPECT_EQ(g->curves[0].kind, CurveKind::seam);
  EXPECT_EQ(g->curves[0].max_dihedral_deg, 0.0);
  EXPECT_EQ(g->curves[0].segments.size(), 1u);
  ASSERT_EQ(g->vertices.size(), 2u);  // the edge's ends (curve degree 1)
  for (const GeomVertex& v : g->vertices) EXPECT_FALSE(v.corner);
  EXPECT_EQ(g->volumes.size(), 1u);  // edge-connected
  EXPECT_TRUE(check_classification(mesh, *g).ok());
}

TEST(TopologyFromLabels, SurfacesTouchingAtAPointMakeAnIsolatedCorner) {
  const TetMesh mesh = make_mesh(fixtures::two_tets_sharing_vertex());
  std::vector<int> labels(mesh.num_boundary_faces());
  for (std::size_t f = 0; f < labels.size(); ++f) {
    labels[f] = mesh.boundary_face_tet(BoundaryFaceId(static_cast<std::uint32_t>(f))).value + 1;
  }
  const auto g = build_topology_from_face_labels(mesh, labels);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->surfaces.size(), 2u);
  EXPECT_EQ(g->curves.size(), 0u);
  ASSERT_EQ(g->vertices.size(), 1u);
  EXPECT_EQ(g->vertices[0].position, (Vec3{0, 0, 0}));
  EXPECT_TRUE(g->vertices[0].corner);
  EXPECT_EQ(g->vertex_classification[0], (Classification{0, 0}));
  ASSERT_EQ(g->volumes.size(), 2u);  // not edge-connected
  EXPECT_EQ(g->volumes[0].surfaces, std::vector<SurfaceId>{SurfaceId(0)});
  EXPECT_EQ(g->volumes[1].surfaces, std::vector<SurfaceId>{SurfaceId(1)});
  EXPECT_TRUE(check_classification(mesh, *g).ok());
}

}  // namespace
}  // namespace dualblock
