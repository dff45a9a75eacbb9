// Plane sheets: the level set of a plane, whatever the field.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dualblock/sheets/dual_sheet.h"
#include "sheet_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using sheet_testing::constant_field;
using sheet_testing::empty_graph;
using sheet_testing::plane_tets;
using Quat = Eigen::Quaterniond;

TEST(PlaneSheet, IsThePlaneWhateverTheField) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  // A field turned 30 degrees about z: its sheets would tilt; the plane does not.
  const FrameField field = constant_field(mesh, Quat(Eigen::AngleAxisd(std::numbers::pi / 6, Eigen::Vector3d::UnitZ())));
  const SingularityGraph sing = empty_graph(mesh);
  const TetLocator locator(mesh);
  const Vec3 at{0.43, 0.52, 0.47};
  const Vec3 normal = normalized(Vec3{1, 0.3, 0.1});
  auto r = trace_plane_sheet(mesh, field, sing, locator, at, 2.0 * normal);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->kind, SheetKind::plane);
  EXPECT_NEAR(norm(r->start_normal - normal), 0.0, 1e-12);
  EXPECT_EQ(r->status, SheetStatus::closed);
  for (const EdgeCut& c : r->cuts) EXPECT_NEAR(dot(c.point - at, normal), 0.0, 1e-9);
  for (const SheetTetPiece& p : r->pieces) EXPECT_NEAR(std::abs(dot(p.normal, normal)), 1.0, 1e-9);
  // Exactly the tets the plane separates (a vertex on it counts on the positive side).
  EXPECT_EQ(r->tets(), plane_tets(mesh, at, normal, 1));
  const auto edges = sheet_testing::surface_edges(*r);
  EXPECT_EQ(edges.overused, 0u);
  EXPECT_EQ(edges.misoriented, 0u);
  for (const auto& e : edges.open) {  // open only on the cube's boundary
    EXPECT_TRUE(sheet_testing::on_unit_cube_boundary(r->surface_points[e[0]]));
    EXPECT_TRUE(sheet_testing::on_unit_cube_boundary(r->surface_points[e[1]]));
  }
}

TEST(PlaneSheet, BadInputsAreErrors) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  const TetLocator locator(mesh);
  auto zero = trace_plane_sheet(mesh, field, sing, locator, {0.5, 0.5, 0.5}, {0, 0, 0});
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("nonzero"), std::string::npos);
  auto outside = trace_plane_sheet(mesh, field, sing, locator, {3, 0.5, 0.5}, {1, 0, 0});
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.error().message.find("outside"), std::string::npos);
}

}  // namespace
}  // namespace dualblock
