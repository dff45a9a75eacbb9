// A sheet meeting itself at a right angle: a square annulus around the z axis with the field
// F(phi) = Rz(phi) Rx(phi / 4) (continuous modulo the cube group: F(pi) and F(-pi) differ by Rx(90)).
// From phi = 0 the sheet with normal z becomes a ramp climbing both ways round the hole, its normal
// tilting towards +phi one way and -phi the other, so the two fronts meet behind the hole with
// normals 90 degrees apart and cross. (The field is not integrable: past the crossing the parts keep
// crossing each other; the test checks the bookkeeping, not a shape.)
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "dualblock/sheets/dual_sheet.h"
#include "sheet_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using Quat = Eigen::Quaterniond;

TEST(SelfIntersection, FrontsMeetingAtARightAngleCrossAsTwoLayers) {
  const int n = 16;
  auto grid = fixtures::grid_cube(n);
  for (Vec3& p : grid.points) p = {4 * p[0] - 2, 4 * p[1] - 2, 5 * p[2]};
  fixtures::TetList tets;
  for (const auto& t : grid.tets) {
    Vec3 c{};
    for (auto v : t) c = c + 0.25 * grid.points[v];
    if (std::abs(c[0]) > 1 || std::abs(c[1]) > 1) tets.push_back(t);
  }
  const TetMesh mesh = fixtures::make_mesh(grid.points, tets);
  FrameField field;
  field.source = "test";
  for (const Vec3& p : mesh.points()) {
    const double phi = std::atan2(p[1], p[0]);
    const Quat q = Quat(Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ())) * Quat(Eigen::AngleAxisd(phi / 4, Eigen::Vector3d::UnitX()));
    field.rotations.push_back(q);
    field.sh.push_back(sh_of_rotation(q.toRotationMatrix()));
  }
  const SingularityGraph sing = sheet_testing::empty_graph(mesh);
  const TetLocator locator(mesh);
  // Self-crossing layers are off by default (max_layers = 1): a front meeting the sheet with
  // another normal stops there. Allowed here.
  SheetOptions options;
  options.max_layers = 8;
  auto r = trace_sheet(mesh, field, sing, locator, {1.55, 0.02, 0.31}, {0, 0, 1}, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DualSheet& s = *r;
  EXPECT_GE(s.layers, 2u);
  EXPECT_LE(s.layers, options.max_layers);
  EXPECT_GT(s.self_intersections, 0u);
  // At most two pieces per tet, of different layers.
  std::map<std::uint32_t, std::vector<const SheetTetPiece*>> by_tet;
  for (const SheetTetPiece& p : s.pieces) by_tet[p.tet.value].push_back(&p);
  std::size_t doubles = 0;
  for (const auto& [t, ps] : by_tet) {
    ASSERT_LE(ps.size(), 2u);
    if (ps.size() < 2) continue;
    ++doubles;
    EXPECT_NE(ps[0]->layer, ps[1]->layer);
    EXPECT_EQ(ps[0]->piece, 0u);
    EXPECT_EQ(ps[1]->piece, 1u);
  }
  EXPECT_EQ(doubles, s.self_intersections);
  // The first crossing (the lowest wave of a second piece) is behind the hole, where the two fronts
  // meet with normals 90 degrees apart; the second piece is of a later layer.
  std::uint32_t first_wave = UINT32_MAX, first_tet = 0;
  for (const auto& [t, ps] : by_tet)
    if (ps.size() > 1 && ps[1]->wave < first_wave) first_wave = ps[1]->wave, first_tet = t;
  ASSERT_NE(first_wave, UINT32_MAX);
  EXPECT_LT(mesh.tet_centroid(TetId(first_tet))[0], -1.0);
  const auto& first = by_tet[first_tet];
  EXPECT_LT(dot(first[0]->normal, first[1]->normal), std::cos(std::numbers::pi / 4));
  // Same result again (the layer bookkeeping is deterministic).
  auto again = trace_sheet(mesh, field, sing, locator, {1.55, 0.02, 0.31}, {0, 0, 1}, options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->pieces.size(), s.pieces.size());
  EXPECT_EQ(again->surface_triangles, s.surface_triangles);
  EXPECT_EQ(again->layers, s.layers);
}

}  // namespace
}  // namespace dualblock
