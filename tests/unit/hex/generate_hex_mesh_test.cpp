#include <gtest/gtest.h>

#include <cmath>

#include "dualblock/hex/generate_hex_mesh.h"
#include "dualblock/hex/hex_quality.h"
#include "hex_test_util.h"

using namespace dualblock;
using namespace dualblock::testing;

namespace {

TEST(HexMesh, RotatedCubeOneBlockGivesPerfectCubes) {
  const auto pb = plane_blocks(6, {{{0.47}, {0.53}, {0.51}}}, normalized(Vec3{1, 2, 3}), 0.7);
  ASSERT_EQ(pb->blocks.blocks.size(), 1u);
  ASSERT_NEAR(pb->blocks.min_corner_jacobian, 1.0, 1e-12);
  HexMeshOptions options;
  options.cells = 4;
  const auto mesh = mesh_of(*pb, options);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->hexes.size(), 64u);
  EXPECT_EQ(mesh->points.size(), 125u);
  EXPECT_EQ(mesh->boundary.size(), 96u);
  ASSERT_EQ(mesh->blocks.size(), 1u);
  EXPECT_EQ(mesh->blocks[0].cells, (std::array<std::uint32_t, 3>{4, 4, 4}));
  EXPECT_EQ(mesh->blocks[0].nodes.size(), 125u);
  EXPECT_EQ(mesh->blocks[0].first_hex, 0u);
  for (std::uint32_t b : mesh->hex_block) EXPECT_EQ(b, 0u);
  const HexQuality q = measure_hex_quality(*mesh, pb->projector.get());
  for (double s : q.scaled_jacobian) EXPECT_NEAR(s, 1.0, 1e-9);
  EXPECT_EQ(q.inverted, 0u);
  EXPECT_LT(q.max_boundary_distance, 1e-12);
  for (const auto& h : mesh->hexes)
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(norm(mesh->points[h[(k + 1) % 4]] - mesh->points[h[k]]), 0.25, 1e-9);
  // Classification: 8 corners, 12 x 3 curve nodes, 6 x 9 surface nodes, 27 inside.
  std::array<int, 4> by_dim{};
  for (const Classification& c : mesh->point_on) ++by_dim[c.dim];
  EXPECT_EQ(by_dim, (std::array<int, 4>{8, 36, 54, 27}));
  // The block grid addresses the hexes: cell (i, j, k) has grid nodes (i, j, k) and (i+1, j+1, k+1).
  const HexBlockGrid& g = mesh->blocks[0];
  for (std::uint32_t k = 0; k < 4; ++k)
    for (std::uint32_t j = 0; j < 4; ++j)
      for (std::uint32_t i = 0; i < 4; ++i) {
        const auto& h = mesh->hexes[g.first_hex + i + 4 * (j + 4 * k)];
        EXPECT_EQ(h[0], g.nodes[i + 5 * (j + 5 * k)]);
        EXPECT_EQ(h[6], g.nodes[(i + 1) + 5 * ((j + 1) + 5 * (k + 1))]);
      }
  expect_conforming(*mesh, *pb->projector, 1e-9);
}

// A cube bent along x (z + 0.15 sin(pi x)): its x-running curves and top and bottom surfaces are
// curved; the mesh must follow them.
TEST(HexMesh, BentCubeEdgesFollowTheirCurves) {
  const auto bend = [](const Vec3& p) { return Vec3{p[0], p[1], p[2] + 0.15 * std::sin(M_PI * p[0])}; };
  const auto pb = plane_blocks(12, {{{0.5}, {0.5}, {0.5}}}, {0, 0, 1}, 0, bend);
  ASSERT_EQ(pb->blocks.blocks.size(), 1u);
  HexMeshOptions options;
  options.cells = 6;
  const auto mesh = mesh_of(*pb, options);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  const HexQuality q = measure_hex_quality(*mesh, pb->projector.get());
  EXPECT_EQ(q.inverted, 0u);
  EXPECT_LT(q.max_boundary_distance, 1e-12);  // on the discrete curves and surfaces
  expect_conforming(*mesh, *pb->projector, 1e-12);
  // The bottom front edge (y = 0, z = bent 0) runs along i; its nodes bend with the curve and are
  // equally spaced along it.
  const HexBlockGrid& g = mesh->blocks[0];
  double previous = -1;
  for (std::uint32_t i = 0; i <= 6; ++i) {
    const Vec3& p = mesh->points[g.nodes[i]];
    EXPECT_NEAR(p[1], 0.0, 1e-12);
    EXPECT_NEAR(p[2], 0.15 * std::sin(M_PI * p[0]), 0.15 * (1 - std::cos(M_PI / 12)) + 1e-12);  // polyline sag
    EXPECT_EQ(mesh->point_on[g.nodes[i]].dim, i == 0 || i == 6 ? 0 : 1);
    if (i > 0) {
      const double step = norm(p - mesh->points[g.nodes[i - 1]]);
      if (previous > 0) EXPECT_NEAR(step, previous, 0.02 * previous);
      previous = step;
    }
  }
  EXPECT_GT(mesh->points[g.nodes[3]][2], 0.1);  // the middle of the edge is lifted, not on the chord
}

TEST(HexMesh, EightBlockCubeIsConformingWithoutDuplicates) {
  const JournalBlocks& j = cube_8_blocks();
  ASSERT_EQ(j.blocks().blocks.size(), 8u);
  HexMeshOptions options;
  options.cells = 2;
  const auto mesh = mesh_of(j, options);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->hexes.size(), 64u);
  EXPECT_EQ(mesh->points.size(), 125u);
  EXPECT_EQ(mesh->boundary.size(), 96u);
  const double diagonal = bounding_diagonal(mesh->points);
  EXPECT_NEAR(diagonal, std::sqrt(3.0), 1e-6);
  EXPECT_GT(min_point_distance(mesh->points), 0.05);  // no node twice
  expect_conforming(*mesh, *j.projector, 1e-6 * diagonal);
  std::vector<int> per_block(8, 0);
  for (std::uint32_t b : mesh->hex_block) ++per_block[b];
  for (int n : per_block) EXPECT_EQ(n, 8);
  const HexQuality q = measure_hex_quality(*mesh, j.projector.get());
  EXPECT_EQ(q.inverted, 0u);
  EXPECT_GT(q.min_scaled_jacobian, 0.5);
  EXPECT_LT(q.max_boundary_distance, 1e-6 * diagonal);
}

TEST(HexMesh, LBlockIsConformingAndGood) {
  const JournalBlocks& j = l_block();
  ASSERT_EQ(j.blocks().blocks.size(), 3u);
  for (const HexMeshOptions& options : {HexMeshOptions{}, HexMeshOptions{std::nullopt, 3u}}) {
    const auto mesh = mesh_of(j, options);
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    if (options.cells) EXPECT_EQ(mesh->hexes.size(), 3u * 27u);
    const double diagonal = bounding_diagonal(mesh->points);
    EXPECT_GT(min_point_distance(mesh->points), 1e-3 * diagonal);
    expect_conforming(*mesh, *j.projector, 1e-6 * diagonal);
    const HexQuality q = measure_hex_quality(*mesh, j.projector.get());
    EXPECT_EQ(q.inverted, 0u);
    EXPECT_GT(q.min_scaled_jacobian, 0.9);
    EXPECT_LT(q.max_boundary_distance, 1e-6 * diagonal);
  }
}

TEST(HexMesh, SizeDrivenCountsOnTheEightBlockCube) {
  const JournalBlocks& j = cube_8_blocks();
  HexMeshOptions options;
  options.size = 0.125;  // block edges are about 0.5 long: 4 cells each
  options.smooth = false;
  const auto mesh = mesh_of(j, options);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  for (const HexBlockGrid& g : mesh->blocks)
    for (std::uint32_t c : g.cells) EXPECT_EQ(c, 4u);
  EXPECT_EQ(mesh->hexes.size(), 8u * 64u);
  expect_conforming(*mesh, *j.projector, 1e-6);
}

TEST(HexMesh, BadInputIsAnErrorValue) {
  const auto pb = plane_blocks(4, {{{0.5}, {0.5}, {0.5}}});
  ASSERT_EQ(pb->blocks.blocks.size(), 1u);
  HexMeshOptions zero;
  zero.cells = 0;
  EXPECT_FALSE(mesh_of(*pb, zero).ok());
  HexMeshOptions both;
  both.cells = 2;
  both.size = 0.1;
  const auto b = mesh_of(*pb, both);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().kind, ErrorKind::usage);
  HexMeshOptions negative;
  negative.size = -0.5;
  EXPECT_FALSE(mesh_of(*pb, negative).ok());
  HexMeshOptions passes;
  passes.smoothing_passes = -1;
  EXPECT_FALSE(mesh_of(*pb, passes).ok());
  HexMeshOptions huge;
  huge.cells = 100000;  // 1e15 hexes
  const auto h = mesh_of(*pb, huge);
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.error().message.find("exceed"), std::string::npos);

  HexMeshOptions good;
  good.cells = 2;
  BlockStructure empty;
  empty.conforming = true;
  EXPECT_FALSE(generate_hex_mesh(pb->cube.mesh, pb->cube.geometry, *pb->projector, empty, good).ok());
  BlockStructure broken = pb->blocks;
  broken.conforming = false;
  broken.conformity_problems = {"block face (1, 2, 3, 4) bounds only one block but lies on no surface"};
  const auto nc = generate_hex_mesh(pb->cube.mesh, pb->cube.geometry, *pb->projector, broken, good);
  ASSERT_FALSE(nc.ok());
  EXPECT_NE(nc.error().message.find("not conforming"), std::string::npos);
  BlockStructure collapsed = pb->blocks;
  collapsed.blocks[0].nodes[6] = collapsed.blocks[0].nodes[0];
  const auto c = generate_hex_mesh(pb->cube.mesh, pb->cube.geometry, *pb->projector, collapsed, good);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("block 0"), std::string::npos);
  // Still fine with the good options.
  EXPECT_TRUE(mesh_of(*pb, good).ok());
}

}  // namespace
