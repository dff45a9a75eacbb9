#include <gtest/gtest.h>

#include <random>

#include <tbb/global_control.h>

#include "dualblock/hex/hex_quality.h"
#include "dualblock/hex/smooth_hex_mesh.h"
#include "hex_test_util.h"

using namespace dualblock;
using namespace dualblock::testing;

namespace {

// The 8-block cube at 4 cells per edge with its volume and surface nodes shaken (seeded), surface
// nodes kept on their surface.
HexMesh shaken_cube(const PlaneBlocks& pb) {
  HexMeshOptions options;
  options.cells = 4;
  options.smooth = false;
  auto mesh = mesh_of(pb, options);
  EXPECT_TRUE(mesh.ok());
  HexMesh m = std::move(*mesh);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> shake(-0.025, 0.025);  // cells are about 0.125
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const Classification c = m.point_on[v];
    if (c.dim < 2) continue;
    Vec3 p = m.points[v] + Vec3{shake(rng), shake(rng), shake(rng)};
    if (c.dim == 2) p = pb.projector->project_on_surface(SurfaceId(c.id), p).point;
    m.points[v] = p;
  }
  return m;
}

TEST(HexSmoothing, NoHexGetsWorseAndBoundaryStaysOnTheGeometry) {
  const auto pb = plane_blocks(6, {{{0.33, 0.67}, {0.31, 0.69}, {0.29, 0.71}}});
  HexMesh mesh = shaken_cube(*pb);
  const HexQuality before = measure_hex_quality(mesh, pb->projector.get());
  ASSERT_EQ(before.inverted, 0u);
  SmoothOptions options;
  options.passes = 5;
  const auto report = smooth_hex_mesh(mesh, *pb->projector, options);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_GT(report->moves, 0u);
  const HexQuality after = measure_hex_quality(mesh, pb->projector.get());
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) EXPECT_GE(after.scaled_jacobian[h], before.scaled_jacobian[h]) << h;
  EXPECT_GT(after.min_scaled_jacobian, before.min_scaled_jacobian);
  EXPECT_GT(after.mean_scaled_jacobian, before.mean_scaled_jacobian);
  EXPECT_NEAR(report->min_scaled_jacobian_before, before.min_scaled_jacobian, 1e-15);
  EXPECT_NEAR(report->min_scaled_jacobian_after, after.min_scaled_jacobian, 1e-15);
  EXPECT_LT(after.max_boundary_distance, 1e-6 * bounding_diagonal(mesh.points));
  // Geometric-vertex nodes did not move.
  for (std::size_t v = 0; v < mesh.points.size(); ++v)
    if (mesh.point_on[v].dim == 0)
      EXPECT_EQ(mesh.points[v], pb->cube.geometry.vertices[mesh.point_on[v].id].position);
}

TEST(HexSmoothing, SameResultForAnyThreadCount) {
  const auto pb = plane_blocks(6, {{{0.33, 0.67}, {0.31, 0.69}, {0.29, 0.71}}});
  const HexMesh start = shaken_cube(*pb);
  HexMesh one = start, two = start;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    ASSERT_TRUE(smooth_hex_mesh(one, *pb->projector).ok());
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    ASSERT_TRUE(smooth_hex_mesh(two, *pb->projector).ok());
  }
  EXPECT_EQ(one.points, two.points);
  EXPECT_NE(one.points, start.points);
}

TEST(HexSmoothing, OnCadGeometryItNeverLowersAHex) {
  const JournalBlocks& j = l_block();
  HexMeshOptions options;
  options.cells = 4;
  options.smooth = false;
  const auto raw = mesh_of(j, options);
  ASSERT_TRUE(raw.ok()) << raw.error().message;
  options.smooth = true;
  const auto smoothed = mesh_of(j, options);
  ASSERT_TRUE(smoothed.ok()) << smoothed.error().message;
  ASSERT_EQ(raw->hexes, smoothed->hexes);
  const HexQuality a = measure_hex_quality(*raw, j.projector.get());
  const HexQuality b = measure_hex_quality(*smoothed, j.projector.get());
  for (std::size_t h = 0; h < raw->hexes.size(); ++h) EXPECT_GE(b.scaled_jacobian[h], a.scaled_jacobian[h]) << h;
  EXPECT_GE(b.min_scaled_jacobian, a.min_scaled_jacobian);
  EXPECT_LT(b.max_boundary_distance, 1e-6 * bounding_diagonal(smoothed->points));
}

TEST(HexSmoothing, BadInputIsAnErrorValue) {
  const auto pb = plane_blocks(4, {{{0.5}, {0.5}, {0.5}}});
  HexMeshOptions options;
  options.cells = 2;
  auto mesh = mesh_of(*pb, options);
  ASSERT_TRUE(mesh.ok());
  SmoothOptions negative;
  negative.passes = -1;
  EXPECT_FALSE(smooth_hex_mesh(*mesh, *pb->projector, negative).ok());
  HexMesh broken = *mesh;
  broken.point_on.pop_back();
  EXPECT_FALSE(smooth_hex_mesh(broken, *pb->projector).ok());
  broken = *mesh;
  broken.hexes[0][0] = static_cast<std::uint32_t>(broken.points.size());
  EXPECT_FALSE(smooth_hex_mesh(broken, *pb->projector).ok());
}

}  // namespace
