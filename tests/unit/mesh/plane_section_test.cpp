#include "dualblock/mesh/plane_section.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.h"

namespace dualblock {
namespace {

double triangle_area(const PlaneSection& s, std::size_t i) {
  const auto& t = s.triangles[i];
  return 0.5 * norm(cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]));
}

TEST(PlaneSection, CornerTetGivesOneTriangleOnThePlane) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::single_tet());
  // x + y + z = 0.5 cuts the three edges at the origin at their middles.
  const PlaneSection s = section_tets_by_plane(mesh, {0.5, 0, 0}, {2, 2, 2});
  ASSERT_EQ(s.triangles.size(), 1u);
  ASSERT_EQ(s.points.size(), 3u);
  EXPECT_EQ(s.triangle_tet[0], TetId(0));
  for (const Vec3& p : s.points) EXPECT_NEAR(p[0] + p[1] + p[2], 0.5, 1e-15);
  EXPECT_NEAR(norm(s.normal), 1.0, 1e-15);
  EXPECT_NEAR(triangle_area(s, 0), std::sqrt(3.0) / 8, 1e-15);
}

TEST(PlaneSection, QuadSectionIsTwoTrianglesFacingTheNormal) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::single_tet());
  // x + y = 0.5 separates vertices {0, 3} from {1, 2}: a quad.
  const PlaneSection s = section_tets_by_plane(mesh, {0.25, 0.25, 0}, {1, 1, 0});
  ASSERT_EQ(s.triangles.size(), 2u);
  ASSERT_EQ(s.points.size(), 4u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& t = s.triangles[i];
    const Vec3 n = cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]);
    EXPECT_GT(dot(n, s.normal), 0) << "triangle " << i << " is not ordered counter-clockwise about the normal";
  }
}

TEST(PlaneSection, PlaneMissingEveryTetGivesNothing) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::cube_6_tets());
  const PlaneSection s = section_tets_by_plane(mesh, {0, 0, 2}, {0, 0, 1});
  EXPECT_TRUE(s.triangles.empty());
  EXPECT_TRUE(s.points.empty());
}

TEST(PlaneSection, MidPlaneOfACubeCutsEveryKuhnTet) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::cube_6_tets());
  const PlaneSection s = section_tets_by_plane(mesh, {0, 0, 0.5}, {0, 0, 1});
  double area = 0;
  for (std::size_t i = 0; i < s.triangles.size(); ++i) area += triangle_area(s, i);
  EXPECT_NEAR(area, 1.0, 1e-14);
  EXPECT_EQ(s.triangle_tet.size(), s.triangles.size());
}

}  // namespace
}  // namespace dualblock
