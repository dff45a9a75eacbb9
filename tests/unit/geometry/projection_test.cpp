#include "dualblock/geometry/projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "geometry_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using testing_geometry::surface_with_normal;

GeometryModel detect(const TetMesh& mesh) {
  auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
  EXPECT_TRUE(g.ok());
  return std::move(g).value();
}

// The curve whose segments all lie on the line {x = x0, y = y0}; invalid if none.
CurveId curve_along_z(const TetMesh& mesh, const GeometryModel& g, double x0, double y0) {
  for (std::size_t c = 0; c < g.curves.size(); ++c) {
    bool all = true;
    for (const auto& s : g.curves[c].segments) {
      for (VertexId v : s) all = all && mesh.point(v)[0] == x0 && mesh.point(v)[1] == y0;
    }
    if (all) return CurveId(static_cast<std::uint32_t>(c));
  }
  return CurveId();
}

TEST(ClosestPoint, TriangleRegions) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  const Vec3 inside = closest_point_on_triangle({0.2, 0.3, 5}, a, b, c);
  EXPECT_NEAR(inside[0], 0.2, 1e-15);
  EXPECT_NEAR(inside[1], 0.3, 1e-15);
  EXPECT_EQ(inside[2], 0.0);  // exactly on the plane
  EXPECT_EQ(closest_point_on_triangle({-1, -1, 1}, a, b, c), a);
  EXPECT_EQ(closest_point_on_triangle({3, -1, 0}, a, b, c), b);
  EXPECT_EQ(closest_point_on_triangle({0.5, -2, 0}, a, b, c), (Vec3{0.5, 0, 0}));
  EXPECT_EQ(closest_point_on_triangle({-2, 0.25, 0}, a, b, c), (Vec3{0, 0.25, 0}));
  const Vec3 q = closest_point_on_triangle({1, 1, 0}, a, b, c);
  EXPECT_NEAR(q[0], 0.5, 1e-15);
  EXPECT_NEAR(q[1], 0.5, 1e-15);
  // Degenerate (collinear) triangle.
  EXPECT_EQ(closest_point_on_triangle({0.5, 1, 0}, a, b, {2, 0, 0}), (Vec3{0.5, 0, 0}));
  EXPECT_EQ(closest_point_on_segment({-1, 1, 0}, a, b), a);
  EXPECT_EQ(closest_point_on_segment({0.25, 1, 0}, a, b), (Vec3{0.25, 0, 0}));
}

TEST(BoundaryProjector, OntoCubeFaces) {
  const TetMesh mesh = make_mesh(grid_cube(3));
  const GeometryModel g = detect(mesh);
  const BoundaryProjector projector(mesh, g);
  const SurfaceId bottom = surface_with_normal(mesh, g, {0, 0, -1});
  const SurfaceId right = surface_with_normal(mesh, g, {1, 0, 0});
  ASSERT_TRUE(bottom.valid() && right.valid());

  // On the plane exactly, in it to rounding.
  const auto expect_on_bottom = [](const ProjectionResult& r, double x, double y, double distance) {
    EXPECT_EQ(r.point[2], 0.0);
    EXPECT_NEAR(r.point[0], x, 1e-15);
    EXPECT_NEAR(r.point[1], y, 1e-15);
    EXPECT_NEAR(r.distance, distance, 1e-15);
  };
  auto r = projector.project_on_surface(bottom, {0.3, 0.7, -0.25});
  expect_on_bottom(r, 0.3, 0.7, 0.25);
  r = projector.project_on_surface(bottom, {0.3, 0.7, 0.4});  // from inside
  expect_on_bottom(r, 0.3, 0.7, 0.4);
  r = projector.project_on_surface(bottom, {1.5, 0.5, -1});  // beyond the face's edge
  EXPECT_EQ(r.point[0], 1.0);
  EXPECT_NEAR(r.point[1], 0.5, 1e-15);
  EXPECT_EQ(r.point[2], 0.0);
  EXPECT_DOUBLE_EQ(r.distance, std::sqrt(1.25));
  r = projector.project_on_surface(right, {0.9, 0.2, 0.6});
  EXPECT_EQ(r.point[0], 1.0);
  EXPECT_NEAR(r.point[1], 0.2, 1e-15);
  EXPECT_NEAR(r.point[2], 0.6, 1e-15);
  EXPECT_NEAR(r.distance, 0.1, 1e-15);

  const auto b = projector.project_on_boundary({0.45, 0.5, 0.1});
  EXPECT_EQ(b.surface, bottom);
  ASSERT_TRUE(b.face.valid());
  EXPECT_EQ(g.face_surface[b.face.index()], bottom);
  EXPECT_NEAR(b.distance, 0.1, 1e-15);
  EXPECT_EQ(b.point[2], 0.0);
}

TEST(BoundaryProjector, OntoACubeEdge) {
  const TetMesh mesh = make_mesh(grid_cube(3));
  const GeometryModel g = detect(mesh);
  const BoundaryProjector projector(mesh, g);
  const CurveId edge = curve_along_z(mesh, g, 0, 0);
  ASSERT_TRUE(edge.valid());
  auto r = projector.project_on_curve(edge, {-1, -1, 0.37});
  EXPECT_EQ(r.point[0], 0.0);
  EXPECT_EQ(r.point[1], 0.0);
  EXPECT_NEAR(r.point[2], 0.37, 1e-15);
  EXPECT_DOUBLE_EQ(r.distance, std::sqrt(2.0));
  r = projector.project_on_curve(edge, {0.5, 0, 1.5});  // past the end vertex
  EXPECT_EQ(r.point, (Vec3{0, 0, 1}));
  EXPECT_DOUBLE_EQ(r.distance, std::sqrt(0.5));
}

TEST(BoundaryProjector, RotatedCubeLandsOnThePlanes) {
  const Vec3 axis = normalized({1, 2, 3});
  const double angle = 0.7;
  const TetMesh mesh = make_mesh(grid_cube(3, axis, angle));
  const GeometryModel g = detect(mesh);
  const BoundaryProjector projector(mesh, g);
  const Vec3 centre{0.5, 0.5, 0.5};
  testing_geometry::Lcg rng(42);
  for (std::size_t s = 0; s < g.surfaces.size(); ++s) {
    const Vec3 n = mesh.boundary_face_normal(g.surfaces[s].faces[0]);
    for (int k = 0; k < 20; ++k) {
      // A point near the face's middle, off the plane by a known amount.
      const Vec3 t1 = normalized(cross(n, {0.3, 0.1, 0.9}));
      const Vec3 t2 = cross(n, t1);
      const double u = rng.uniform(-0.45, 0.45), v = rng.uniform(-0.45, 0.45), h = rng.uniform(-0.4, 0.4);
      const Vec3 on_plane = centre + 0.5 * n + u * t1 + v * t2;
      const auto r = projector.project_on_surface(SurfaceId(static_cast<std::uint32_t>(s)), on_plane + h * n);
      EXPECT_NEAR(dot(r.point - centre, n), 0.5, 1e-12);
      EXPECT_NEAR(norm(r.point - on_plane), 0.0, 1e-12);
      EXPECT_NEAR(r.distance, std::abs(h), 1e-12);
    }
  }
}

TEST(BoundaryProjector, TreeAgreesWithBruteForce) {
  const TetMesh mesh = make_mesh(grid_cube(4, {1, 1, 0}, 0.4));
  const GeometryModel g = detect(mesh);
  const BoundaryProjector projector(mesh, g);
  testing_geometry::Lcg rng(7);
  for (int k = 0; k < 200; ++k) {
    const Vec3 p{rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5)};
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < mesh.num_boundary_faces(); ++f) {
      const auto v = mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)));
      const Vec3 q = closest_point_on_triangle(p, mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]));
      best = std::min(best, norm(q - p));
    }
    EXPECT_EQ(projector.project_on_boundary(p).distance, best);
    for (std::size_t c = 0; c < g.curves.size(); ++c) {
      double best_c = std::numeric_limits<double>::infinity();
      for (const auto& s : g.curves[c].segments) {
        best_c = std::min(best_c, norm(closest_point_on_segment(p, mesh.point(s[0]), mesh.point(s[1])) - p));
      }
      EXPECT_EQ(projector.project_on_curve(CurveId(static_cast<std::uint32_t>(c)), p).distance, best_c);
    }
  }
}

TEST(BoundaryProjector, EmptyEntityGivesInfiniteDistance) {
  const TetMesh mesh = make_mesh(grid_cube(1));
  GeometryModel g = detect(mesh);
  g.surfaces.emplace_back();
  g.curves.emplace_back();
  const BoundaryProjector projector(mesh, g);
  const auto r = projector.project_on_surface(SurfaceId(6), {2, 3, 4});
  EXPECT_EQ(r.point, (Vec3{2, 3, 4}));
  EXPECT_TRUE(std::isinf(r.distance));
  EXPECT_TRUE(std::isinf(projector.project_on_curve(CurveId(12), {2, 3, 4}).distance));
}

// A CAD stand-in: the sphere of radius 2 for every surface, the z axis for every curve.
class FakeCad : public CadProjector {
 public:
  Vec3 project_on_curve(CurveId, const Vec3& p) const override { return {0, 0, p[2]}; }
  Vec3 project_on_surface(SurfaceId, const Vec3& p) const override { return 2.0 * normalized(p); }
};

TEST(BoundaryProjector, DelegatesToCad) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  GeometryModel g = detect(mesh);
  g.cad = std::make_shared<FakeCad>();
  const BoundaryProjector projector(mesh, g);
  auto r = projector.project_on_surface(SurfaceId(0), {3, 0, 0});
  EXPECT_EQ(r.point, (Vec3{2, 0, 0}));
  EXPECT_DOUBLE_EQ(r.distance, 1.0);
  r = projector.project_on_curve(CurveId(0), {3, 4, 5});
  EXPECT_EQ(r.point, (Vec3{0, 0, 5}));
  EXPECT_DOUBLE_EQ(r.distance, 5.0);
  const auto b = projector.project_on_boundary({0.5, 0.5, -1});
  EXPECT_EQ(b.surface, surface_with_normal(mesh, g, {0, 0, -1}));
  EXPECT_NEAR(norm(b.point - 2.0 * normalized(Vec3{0.5, 0.5, -1})), 0.0, 1e-15);
}


// A CAD whose entities are untrimmed: every surface the plane z = 0, every curve the whole z axis.
class UntrimmedCad : public CadProjector {
 public:
  Vec3 project_on_curve(CurveId, const Vec3& p) const override { return {0, 0, p[2]}; }
  Vec3 project_on_surface(SurfaceId, const Vec3& p) const override { return {p[0], p[1], 0}; }
};

TEST(BoundaryProjector, TrimmedProjectionsStayOnTheFace) {
  const TetMesh mesh = make_mesh(grid_cube(4));
  GeometryModel g = detect(mesh);
  g.cad = std::make_shared<UntrimmedCad>();
  const BoundaryProjector projector(mesh, g);
  const SurfaceId bottom = surface_with_normal(mesh, g, {0, 0, -1});
  const CurveId edge = curve_along_z(mesh, g, 0, 0);
  ASSERT_TRUE(bottom.valid() && edge.valid());
  // Over the face: the CAD's projection.
  auto r = projector.project_on_trimmed_surface(bottom, {0.3, 0.4, 0.7});
  EXPECT_EQ(r.point, (Vec3{0.3, 0.4, 0}));
  EXPECT_DOUBLE_EQ(r.distance, 0.7);
  // Beyond it: the untrimmed plane's point (3, 0.5, 0) is not on the face; the face's nearest point is.
  r = projector.project_on_trimmed_surface(bottom, {3, 0.5, 0.2});
  EXPECT_NEAR(norm(r.point - Vec3{1, 0.5, 0}), 0.0, 1e-12);
  EXPECT_NEAR(r.distance, std::hypot(2.0, 0.2), 1e-12);
  EXPECT_EQ(projector.project_on_surface(bottom, {3, 0.5, 0.2}).point, (Vec3{3, 0.5, 0}));  // untrimmed
  // The same for the curve: the edge x = y = 0 runs over z in [0, 1] only.
  r = projector.project_on_trimmed_curve(edge, {0.2, 0.1, 0.6});
  EXPECT_EQ(r.point, (Vec3{0, 0, 0.6}));
  r = projector.project_on_trimmed_curve(edge, {0.2, 0.1, 5});
  EXPECT_NEAR(norm(r.point - Vec3{0, 0, 1}), 0.0, 1e-12);
}

}  // namespace
}  // namespace dualblock
