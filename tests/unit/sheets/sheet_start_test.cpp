// Where a sheet starts: the frame axis a field sheet takes for the requested direction (and the
// warning when two axes are about as close), and the normal a plane sheet tests singular lines with.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "dualblock/frame/frame_math.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"
#include "sheet_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using sheet_testing::constant_field;
using sheet_testing::empty_graph;
using Quat = Eigen::Quaterniond;

constexpr double kDeg = std::numbers::pi / 180;

Vec3 in_xy(double deg) { return {std::cos(deg * kDeg), std::sin(deg * kDeg), 0}; }

TEST(SheetStart, DirectionBetweenTwoAxesWarnsWithBothAngles) {
  const TetMesh mesh = make_mesh(grid_cube(4));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  const TetLocator locator(mesh);
  // 47 degrees from x, 43 from y: the sheet takes y, and says it could have been x.
  auto between = trace_sheet(mesh, field, sing, locator, {0.43, 0.52, 0.47}, in_xy(47));
  ASSERT_TRUE(between.ok()) << between.error().message;
  EXPECT_LT(norm(between->start_normal - Vec3{0, 1, 0}), 1e-9);
  EXPECT_NEAR(between->start_angle_deg, 43.0, 1e-6);
  EXPECT_NEAR(between->start_next_angle_deg, 47.0, 1e-6);
  EXPECT_LT(norm(between->start_direction - in_xy(47)), 1e-12);
  ASSERT_EQ(between->warnings.size(), 1u);
  EXPECT_NE(between->warnings[0].find("43.0 deg from the axis taken (0, 1, 0)"), std::string::npos) << between->warnings[0];
  EXPECT_NE(between->warnings[0].find("47.0 deg from the next one (1, 0, 0)"), std::string::npos) << between->warnings[0];
  // 30 / 60: clear, no warning; the angle is still reported.
  auto clear = trace_sheet(mesh, field, sing, locator, {0.43, 0.52, 0.47}, in_xy(30));
  ASSERT_TRUE(clear.ok());
  EXPECT_LT(norm(clear->start_normal - Vec3{1, 0, 0}), 1e-9);
  EXPECT_NEAR(clear->start_angle_deg, 30.0, 1e-6);
  EXPECT_NEAR(clear->start_next_angle_deg, 60.0, 1e-6);
  EXPECT_TRUE(clear->warnings.empty());
  // The threshold is an option.
  SheetOptions strict;
  strict.ambiguous_axis_deg = 31;
  auto warned = trace_sheet(mesh, field, sing, locator, {0.43, 0.52, 0.47}, in_xy(30), strict);
  ASSERT_TRUE(warned.ok());
  EXPECT_EQ(warned->warnings.size(), 1u);
}

// A straight valence-3 line along z through (x0, y0): the field Rz(phi / 4).
FrameField line_field(const TetMesh& mesh, double x0, double y0) {
  FrameField f;
  f.source = "test";
  for (const Vec3& p : mesh.points()) {
    const Quat q(Eigen::AngleAxisd(std::atan2(p[1] - y0, p[0] - x0) / 4, Eigen::Vector3d::UnitZ()));
    f.rotations.push_back(q);
    f.sh.push_back(sh_of_rotation(q.toRotationMatrix()));
  }
  return f;
}

// A plane sheet crosses a singular line by the angle of the plane's own normal to the line, not by
// that of the nearest field axis: within 45 degrees it crosses, beyond it stops and says how far.
TEST(SheetStart, PlaneSheetTestsLinesWithItsOwnNormal) {
  const TetMesh mesh = make_mesh(grid_cube(8));
  const double x0 = (4 + 0.41421356237309515) / 8, y0 = (4 + 0.7320508075688772) / 8;
  const FrameField field = line_field(mesh, x0, y0);
  const SingularityGraph sing = detect_singularities(mesh, field);
  ASSERT_EQ(sing.lines.size(), 1u);
  ASSERT_GT(std::abs(sing.lines[0].direction[2]), 0.999);
  const TetLocator locator(mesh);
  const Vec3 at{x0 - 0.2, y0, 0.5};
  const auto tilted = [](double deg) { return Vec3{std::sin(deg * kDeg), 0, std::cos(deg * kDeg)}; };
  // Normal 40 degrees from the line: crosses it.
  auto crosses = trace_plane_sheet(mesh, field, sing, locator, at, tilted(40));
  ASSERT_TRUE(crosses.ok()) << crosses.error().message;
  for (const SheetStop& s : crosses->stops) EXPECT_NE(s.reason, SheetStop::Reason::singular_line) << s.message;
  EXPECT_EQ(crosses->status, SheetStatus::closed);
  EXPECT_EQ(crosses->start_angle_deg, 0);
  EXPECT_TRUE(crosses->warnings.empty());
  // Normal 50 degrees from the line: stops there, reporting 50 degrees (the plane's normal).
  auto stops = trace_plane_sheet(mesh, field, sing, locator, at, tilted(50));
  ASSERT_TRUE(stops.ok()) << stops.error().message;
  EXPECT_EQ(stops->status, SheetStatus::stopped);
  const SheetStop* line_stop = nullptr;
  for (const SheetStop& s : stops->stops)
    if (s.reason == SheetStop::Reason::singular_line) line_stop = &s;
  ASSERT_NE(line_stop, nullptr);
  const auto pos = line_stop->message.find("plane normal ");
  ASSERT_NE(pos, std::string::npos) << line_stop->message;
  double angle = 0;
  ASSERT_EQ(std::sscanf(line_stop->message.c_str() + pos, "plane normal %lf deg from the line", &angle), 1);
  EXPECT_NEAR(angle, 50.0, 1.0) << line_stop->message;
}

}  // namespace
}  // namespace dualblock
