#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/dual/validity.h"
#include "support/plane_sheets.h"

using namespace dualblock;
using namespace dualblock::testing;

namespace {

BlockStructure blocks_of(const Cube& cube, const Planes& planes) {
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(cube.mesh, cube.geometry, cube.singularities, refs);
  const BoundaryProjector projector(cube.mesh, cube.geometry);
  auto blocks = extract_blocks(cube.mesh, cube.geometry, projector, refs, dual);
  EXPECT_TRUE(blocks.ok()) << (blocks.ok() ? "" : blocks.error().message);
  return blocks.ok() ? std::move(*blocks) : BlockStructure{};
}

TEST(Blocks, ThreeSheetsGiveOneBlockOnTheCubeCorners) {
  const Cube cube = make_cube(8);
  Planes planes;
  planes.sheets.push_back(plane_sheet(cube.mesh, {0.47, 0, 0}, {1, 0, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0.53, 0}, {0, 1, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0, 0.51}, {0, 0, 1}));
  const BlockStructure blocks = blocks_of(cube, planes);
  ASSERT_EQ(blocks.blocks.size(), 1u);
  EXPECT_EQ(blocks.used_nodes(), 8u);
  EXPECT_EQ(blocks.faces.size(), 6u);
  EXPECT_EQ(blocks.edges.size(), 12u);
  EXPECT_EQ(blocks.boundary_faces(), 6u);
  EXPECT_TRUE(blocks.conforming);
  // The nodes are the cube's corners, in VTK order: x fastest around the bottom, then the top.
  const std::array<Vec3, 8> expected = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
  for (int i = 0; i < 8; ++i) {
    const PrimalNode& node = blocks.nodes[blocks.blocks[0].nodes[i]];
    EXPECT_EQ(node.on.dim, 0);
    EXPECT_LT(norm(node.position - expected[i]), 1e-12) << i;
  }
  EXPECT_NEAR(blocks.blocks[0].min_corner_jacobian, 1.0, 1e-12);
  // Each face lies on a distinct surface, each edge on a distinct curve.
  std::set<std::uint32_t> surfaces, curves;
  for (const BlockFace& f : blocks.faces) {
    EXPECT_EQ(f.on.dim, 2);
    surfaces.insert(f.on.id);
  }
  for (const BlockEdge& e : blocks.edges) {
    EXPECT_EQ(e.on.dim, 1);
    curves.insert(e.on.id);
  }
  EXPECT_EQ(surfaces.size(), 6u);
  EXPECT_EQ(curves.size(), 12u);
}

TEST(Blocks, SixSheetsGiveEightConformingBlocks) {
  const Cube cube = make_cube(10);
  Planes planes;
  for (double x : {0.33, 0.67}) planes.sheets.push_back(plane_sheet(cube.mesh, {x, 0, 0}, {1, 0, 0}));
  for (double y : {0.31, 0.69}) planes.sheets.push_back(plane_sheet(cube.mesh, {0, y, 0}, {0, 1, 0}));
  for (double z : {0.29, 0.71}) planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0, z}, {0, 0, 1}));
  const BlockStructure blocks = blocks_of(cube, planes);
  ASSERT_EQ(blocks.blocks.size(), 8u);
  EXPECT_EQ(blocks.used_nodes(), 27u);
  EXPECT_EQ(blocks.faces.size(), 36u);           // 8*6 = 48 = 2*12 interior + 24 boundary
  EXPECT_EQ(blocks.boundary_faces(), 24u);
  EXPECT_EQ(blocks.edges.size(), 54u);
  EXPECT_TRUE(blocks.conforming);
  for (const Block& b : blocks.blocks) EXPECT_GT(b.min_corner_jacobian, 0.5);
  // Interior faces are shared by exactly two blocks, boundary faces lie on a surface.
  for (const BlockFace& f : blocks.faces) {
    if (f.blocks[1] == UINT32_MAX)
      EXPECT_EQ(f.on.dim, 2);
    else
      EXPECT_EQ(f.on.dim, 3);
  }
  std::size_t on_curve = 0, on_surface = 0, interior = 0;
  for (const BlockEdge& e : blocks.edges) {
    on_curve += e.on.dim == 1;
    on_surface += e.on.dim == 2;
    interior += e.on.dim == 3;
  }
  EXPECT_EQ(on_curve, 24u);
  EXPECT_EQ(on_surface, 24u);
  EXPECT_EQ(interior, 6u);
}

TEST(Blocks, HexScaledJacobian) {
  const std::array<Vec3, 8> cube = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
  EXPECT_NEAR(hex_min_scaled_jacobian(cube), 1.0, 1e-15);
  auto mirrored = cube;
  std::swap(mirrored[1], mirrored[3]);
  std::swap(mirrored[5], mirrored[7]);
  EXPECT_NEAR(hex_min_scaled_jacobian(mirrored), -1.0, 1e-15);
  auto sheared = cube;
  for (int i = 4; i < 8; ++i) sheared[i][0] += 1.0;  // 45 degrees
  EXPECT_NEAR(hex_min_scaled_jacobian(sheared), std::sqrt(0.5), 1e-12);
}

}  // namespace
