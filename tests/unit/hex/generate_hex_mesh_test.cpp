#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <tbb/global_control.h>

#include "dualblock/hex/generate_hex_mesh.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/io/export_hex_mesh.h"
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
  // The writers' own consistency check accepts it.
  const Status check = check_hex_mesh("cube.vtu", *mesh);
  EXPECT_TRUE(check.ok()) << (check.ok() ? "" : check.error().message);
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

// The 24 rotations of the cube as permutations of VTK corners: new corner c takes old corner r[c].
std::vector<std::array<int, 8>> cube_rotations() {
  auto corner = [](int x, int y, int z) {
    static constexpr int from_bits[8] = {0, 1, 3, 2, 4, 5, 7, 6};  // index x + 2y + 4z
    return from_bits[x + 2 * y + 4 * z];
  };
  static constexpr int bits[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  std::array<int, 8> rz, rx, id;
  for (int c = 0; c < 8; ++c) {
    const int x = bits[c][0], y = bits[c][1], z = bits[c][2];
    rz[c] = corner(1 - y, x, z);
    rx[c] = corner(x, 1 - z, y);
    id[c] = c;
  }
  std::vector<std::array<int, 8>> all{id};
  for (std::size_t i = 0; i < all.size(); ++i)
    for (const auto& g : {rz, rx}) {
      std::array<int, 8> next;
      for (int c = 0; c < 8; ++c) next[c] = all[i][g[c]];
      if (std::find(all.begin(), all.end(), next) == all.end()) all.push_back(next);
    }
  return all;
}

// Neighbouring blocks listing their corners in any rotated order must give the same mesh: shared
// faces are matched whatever orientation each block sees them in.
TEST(HexMesh, BlockCornerOrderDoesNotMatter) {
  const auto pb = plane_blocks(6, {{{0.33, 0.67}, {0.31, 0.69}, {0.29, 0.71}}});
  ASSERT_EQ(pb->blocks.blocks.size(), 8u);
  const auto rotations = cube_rotations();
  ASSERT_EQ(rotations.size(), 24u);
  BlockStructure turned = pb->blocks;
  for (std::size_t b = 0; b < turned.blocks.size(); ++b) {
    const auto& r = rotations[(7 * b + 3) % 24];
    const auto old = turned.blocks[b].nodes;
    for (int c = 0; c < 8; ++c) turned.blocks[b].nodes[c] = old[r[c]];
    std::array<Vec3, 8> corners;
    for (int c = 0; c < 8; ++c) corners[c] = turned.nodes[turned.blocks[b].nodes[c]].position;
    ASSERT_GT(hex_min_scaled_jacobian(corners), 0.5) << "rotation " << (7 * b + 3) % 24 << " is not proper";
  }
  HexMeshOptions options;
  options.cells = 3;
  options.smooth = false;
  const auto a = mesh_of(*pb, options);
  const auto t = generate_hex_mesh(pb->cube.mesh, pb->cube.geometry, *pb->projector, turned, options);
  ASSERT_TRUE(a.ok() && t.ok());
  ASSERT_EQ(a->points.size(), t->points.size());
  EXPECT_EQ(t->points.size(), 7u * 7u * 7u);
  EXPECT_EQ(t->boundary.size(), a->boundary.size());
  expect_conforming(*t, *pb->projector, 1e-12);
  // The same nodes; those of corners, edges and faces even have the same index (they are numbered by
  // the structure, not by block order), those inside the blocks follow each block's axes.
  const std::size_t inside = 8 * 2 * 2 * 2;
  for (std::size_t i = 0; i + inside < a->points.size(); ++i) EXPECT_LT(norm(a->points[i] - t->points[i]), 1e-12) << i;
  auto rounded = [](std::vector<Vec3> p) {  // sort on a 1e-9 lattice so rounding noise keeps the order
    for (Vec3& v : p)
      for (double& x : v) x = std::round(x * 1e9) / 1e9;
    std::sort(p.begin(), p.end());
    return p;
  };
  const auto sorted_a = rounded(a->points), sorted_t = rounded(t->points);
  for (std::size_t i = 0; i < sorted_a.size(); ++i) EXPECT_LT(norm(sorted_a[i] - sorted_t[i]), 1e-12) << i;
  const HexQuality qa = measure_hex_quality(*a, nullptr), qt = measure_hex_quality(*t, nullptr);
  EXPECT_EQ(qt.inverted, 0u);
  EXPECT_NEAR(qt.min_scaled_jacobian, qa.min_scaled_jacobian, 1e-12);
}

TEST(HexMesh, SameMeshForAnyThreadCount) {
  const JournalBlocks& j = l_block();
  HexMeshOptions options;
  options.cells = 5;
  Expected<HexMesh> one = Error{}, two = Error{};
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = mesh_of(j, options);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = mesh_of(j, options);
  }
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->points, two->points);
  EXPECT_EQ(one->hexes, two->hexes);
  EXPECT_EQ(one->point_on, two->point_on);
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
