#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "dualblock/hex/block_angles.h"
#include "dualblock/hex/hex_adjacency.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/hex/optimise_hex_mesh.h"
#include "hex_test_util.h"

using namespace dualblock;
using namespace dualblock::testing;

namespace {

const PlaneBlocks& cube() {
  static const auto pb = plane_blocks(6, {{{0.33, 0.67}, {0.31, 0.69}, {0.29, 0.71}}});
  return *pb;
}

HexMesh raw_mesh(const PlaneBlocks& pb, std::uint32_t cells) {
  HexMeshOptions options;
  options.cells = cells;
  options.smooth = false;
  options.optimise = false;
  auto mesh = mesh_of(pb, options);
  EXPECT_TRUE(mesh.ok());
  return std::move(*mesh);
}

// The 8-block cube at 4 cells per edge, folded: an interior node pushed one and a half cells past
// its neighbours, and a node of the face z = 0 slid a cell and a half along it.
HexMesh folded_cube(const PlaneBlocks& pb) {
  HexMesh m = raw_mesh(pb, 4);
  const Csr hexes_of = node_hexes(m);
  std::uint32_t inner = UINT32_MAX, face = UINT32_MAX;
  for (std::uint32_t v = 0; v < m.points.size(); ++v) {
    const Vec3& p = m.points[v];
    if (inner == UINT32_MAX && m.point_on[v].dim == 3 && std::abs(p[0] - 0.5) < 0.2 && std::abs(p[1] - 0.5) < 0.2 &&
        std::abs(p[2] - 0.5) < 0.2)
      inner = v;
    if (face == UINT32_MAX && m.point_on[v].dim == 2 && std::abs(p[2]) < 1e-12 && std::abs(p[0] - 0.5) < 0.2 &&
        std::abs(p[1] - 0.5) < 0.2)
      face = v;
  }
  EXPECT_NE(inner, UINT32_MAX);
  EXPECT_NE(face, UINT32_MAX);
  m.points[inner] = m.points[inner] + Vec3{0.12, 0.1, -0.11};
  m.points[face] = m.points[face] + Vec3{0.12, -0.12, 0.0};
  return m;
}

TEST(HexOptimisation, UntanglesAFoldedMeshKeepingTheBoundaryOnTheGeometry) {
  const PlaneBlocks& pb = cube();
  HexMesh mesh = folded_cube(pb);
  const HexQuality before = measure_hex_quality(mesh, pb.projector.get());
  ASSERT_GT(before.inverted, 0u);
  const auto report = optimise_hex_mesh(mesh, *pb.projector);
  ASSERT_TRUE(report.ok()) << report.error().message;
  const HexQuality after = measure_hex_quality(mesh, pb.projector.get());
  EXPECT_EQ(after.inverted, 0u);
  EXPECT_GT(after.min_scaled_jacobian, 0.5);
  EXPECT_EQ(report->passes, (std::vector<std::string>{"untangle", "quality"}));
  EXPECT_EQ(report->inverted_before, before.inverted);
  EXPECT_EQ(report->inverted_after, 0u);
  EXPECT_DOUBLE_EQ(report->min_scaled_jacobian_before, before.min_scaled_jacobian);
  EXPECT_DOUBLE_EQ(report->min_scaled_jacobian_after, after.min_scaled_jacobian);
  EXPECT_DOUBLE_EQ(report->mean_scaled_jacobian_after, after.mean_scaled_jacobian);
  EXPECT_GT(report->untangle_iterations, 0);
  EXPECT_GT(report->region_nodes, 0u);
  EXPECT_LT(after.max_boundary_distance, 1e-6 * bounding_diagonal(mesh.points));
  for (std::size_t v = 0; v < mesh.points.size(); ++v)
    if (mesh.point_on[v].dim == 0) EXPECT_EQ(mesh.points[v], pb.cube.geometry.vertices[mesh.point_on[v].id].position);
}

TEST(HexOptimisation, SameResultForAnyThreadCount) {
  const HexMesh start = folded_cube(cube());
  HexMesh one = start, two = start;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    ASSERT_TRUE(optimise_hex_mesh(one, *cube().projector).ok());
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    ASSERT_TRUE(optimise_hex_mesh(two, *cube().projector).ok());
  }
  EXPECT_EQ(one.points, two.points);
  EXPECT_NE(one.points, start.points);
}

// Fixed points (the multilevel start's coarse level at flat block angles) stay; the others still untangle.
TEST(HexOptimisation, FixedPointsStay) {
  const PlaneBlocks& pb = cube();
  HexMesh mesh = folded_cube(pb);
  const HexMesh start = mesh;
  HexOptimiseOptions options;
  options.fixed.assign(mesh.points.size(), 0);
  std::size_t fixed = 0;
  for (std::size_t v = 0; v < mesh.points.size(); ++v)
    if (mesh.point_on[v].dim == 2 && mesh.points[v][2] > 1 - 1e-12) options.fixed[v] = 1, ++fixed;  // the face z = 1
  ASSERT_GT(fixed, 0u);
  const auto report = optimise_hex_mesh(mesh, *pb.projector, options);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->inverted_after, 0u);
  for (std::size_t v = 0; v < mesh.points.size(); ++v)
    if (options.fixed[v]) EXPECT_EQ(mesh.points[v], start.points[v]) << v;
  EXPECT_NE(mesh.points, start.points);
}

TEST(HexOptimisation, AGoodMeshIsLeftAsItIs) {
  HexMesh mesh = raw_mesh(cube(), 3);
  const HexMesh start = mesh;
  const auto report = optimise_hex_mesh(mesh, *cube().projector);
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(report->passes.empty());
  EXPECT_EQ(report->moves, 0u);
  EXPECT_EQ(mesh.points, start.points);
  EXPECT_TRUE(find_flat_block_angles(cube().blocks).empty());
}

TEST(HexOptimisation, GenerateRunsItUnlessTurnedOff) {
  HexMeshOptions options;
  options.cells = 3;
  HexMeshPasses passes;
  const PlaneBlocks& pb = cube();
  auto mesh = generate_hex_mesh(pb.cube.mesh, pb.cube.geometry, *pb.projector, pb.blocks, options, {}, &passes);
  ASSERT_TRUE(mesh.ok());
  EXPECT_TRUE(passes.optimised);
  EXPECT_TRUE(passes.smoothed);
  EXPECT_EQ(passes.optimisation.inverted_after, 0u);
  options.optimise = false;
  passes = {};
  mesh = generate_hex_mesh(pb.cube.mesh, pb.cube.geometry, *pb.projector, pb.blocks, options, {}, &passes);
  ASSERT_TRUE(mesh.ok());
  EXPECT_FALSE(passes.optimised);
}

TEST(HexOptimisation, BlockCornerAnglesAreRightInABoxAndOver180WhereACornerFolds) {
  HexMesh mesh = raw_mesh(cube(), 2);
  const std::vector<double> angles = block_corner_angles(mesh);
  ASSERT_EQ(angles.size(), mesh.blocks.size());
  for (double a : angles) EXPECT_NEAR(a, 90.0, 1e-9);
  // Block 0's corner 0 pushed past the opposite corner of its hex: the corner folds.
  const HexBlockGrid& g = mesh.blocks[0];
  const std::uint32_t corner = mesh.hexes[g.first_hex][0], opposite = mesh.hexes[g.first_hex][6];
  mesh.points[corner] = mesh.points[opposite] + 0.1 * (mesh.points[opposite] - mesh.points[corner]);
  EXPECT_GT(block_corner_angles(mesh)[0], 180.0);
}

TEST(HexOptimisation, BadInputIsAnErrorValue) {
  HexMesh mesh = raw_mesh(cube(), 2);
  HexOptimiseOptions bad;
  bad.rings = -1;
  EXPECT_FALSE(optimise_hex_mesh(mesh, *cube().projector, bad).ok());
  bad = {};
  bad.volume_weight = 1.0;
  EXPECT_FALSE(optimise_hex_mesh(mesh, *cube().projector, bad).ok());
  HexMesh broken = mesh;
  broken.point_on.pop_back();
  EXPECT_FALSE(optimise_hex_mesh(broken, *cube().projector).ok());
  broken = mesh;
  broken.hexes[0][0] = static_cast<std::uint32_t>(broken.points.size());
  EXPECT_FALSE(optimise_hex_mesh(broken, *cube().projector).ok());
  broken = mesh;
  broken.point_on[0] = Classification{2, 1000};
  EXPECT_FALSE(optimise_hex_mesh(broken, *cube().projector).ok());
}

}  // namespace
