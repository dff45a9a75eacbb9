// Multilevel hex generation: the target mesh interpolated in a coarse mesh of the same blocks.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "dualblock/hex/refine_hex_mesh.h"
#include "hex_test_util.h"

using namespace dualblock;
using namespace dualblock::testing;

namespace {

HexMesh plain(const PlaneBlocks& pb, std::uint32_t cells) {
  HexMeshOptions options;
  options.cells = cells;
  options.smooth = false;
  options.optimise = false;
  auto mesh = mesh_of(pb, options);
  EXPECT_TRUE(mesh.ok()) << mesh.error().message;
  return std::move(*mesh);
}

const PlaneBlocks& bent() {
  static const auto pb = plane_blocks(12, {{{0.5}, {0.5}, {0.5}}}, {0, 0, 1}, 0,
                                      [](const Vec3& p) { return Vec3{p[0], p[1], p[2] + 0.15 * std::sin(M_PI * p[0])}; });
  return *pb;
}

// Planar blocks: trilinear interpolation of the coarse grid is the fine TFI grid.
TEST(HexRefinement, PlanarBlocksGiveTheTfiMesh) {
  const auto pb = plane_blocks(6, {{{0.33, 0.67}, {0.31, 0.69}, {0.29, 0.71}}});
  ASSERT_EQ(pb->blocks.blocks.size(), 8u);
  const HexMesh coarse = plain(*pb, 2), tfi = plain(*pb, 6);
  HexMesh fine = tfi;
  ASSERT_TRUE(refine_from_coarse(coarse, *pb->projector, fine).ok());
  EXPECT_EQ(fine.hexes, tfi.hexes);
  ASSERT_EQ(fine.points.size(), tfi.points.size());
  for (std::size_t v = 0; v < fine.points.size(); ++v) {
    EXPECT_LT(norm(fine.points[v] - tfi.points[v]), 1e-12) << v;
    EXPECT_EQ(fine.point_on[v], tfi.point_on[v]) << v;
  }
}

// Curved surfaces: boundary nodes back on their entities, nothing inverted, the same for any thread count.
TEST(HexRefinement, CurvedBlocksStayOnTheGeometryAndValidForAnyThreadCount) {
  const PlaneBlocks& pb = bent();
  const HexMesh coarse = plain(pb, 3), tfi = plain(pb, 7);
  HexMesh one = tfi, two = tfi;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    ASSERT_TRUE(refine_from_coarse(coarse, *pb.projector, one).ok());
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    ASSERT_TRUE(refine_from_coarse(coarse, *pb.projector, two).ok());
  }
  EXPECT_EQ(one.points, two.points);
  const HexQuality q = measure_hex_quality(one, pb.projector.get());
  EXPECT_EQ(q.inverted, 0u);
  EXPECT_LT(q.max_boundary_distance, 1e-12);
  // The coarse nodes are fine nodes where the grids meet (fine 7 cells, coarse 3: only the corners);
  // the corners stay on their vertices.
  for (std::size_t v = 0; v < one.points.size(); ++v)
    if (one.point_on[v].dim == 0) EXPECT_EQ(one.points[v], pb.cube.geometry.vertices[one.point_on[v].id].position);
  expect_conforming(one, *pb.projector, 1e-12);
}

TEST(HexRefinement, MismatchedMeshesAreAnError) {
  const PlaneBlocks& pb = bent();
  const HexMesh coarse = plain(pb, 4);
  HexMesh fine = plain(pb, 3);  // coarser than the "coarse" one
  EXPECT_FALSE(refine_from_coarse(coarse, *pb.projector, fine).ok());
  HexMesh other = plain(*plane_blocks(4, {{{0.5}, {0.5}, {0.5}}}), 6);
  other.blocks.push_back(other.blocks.front());
  EXPECT_FALSE(refine_from_coarse(coarse, *pb.projector, other).ok());
}

// generate_hex_mesh names the pass; no coarse level when the target is no finer, or when turned off.
TEST(HexRefinement, GenerateReportsTheMultilevelPass) {
  const JournalBlocks& j = l_block();
  HexMeshOptions options;
  options.cells = 8;
  HexMeshPasses passes;
  auto mesh = generate_hex_mesh(j.model().mesh, j.model().geometry, *j.projector, j.blocks(), options, {}, &passes);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  ASSERT_TRUE(passes.optimised);
  ASSERT_FALSE(passes.optimisation.passes.empty());
  EXPECT_EQ(passes.optimisation.passes.front(), "multilevel");
  EXPECT_GT(passes.coarse_hexes, 0u);
  EXPECT_LT(passes.coarse_hexes, mesh->hexes.size());
  EXPECT_EQ(passes.optimisation.inverted_after, 0u);
  EXPECT_EQ(measure_hex_quality(*mesh, nullptr).inverted, 0u);
  for (std::uint32_t coarse_cells : {0u, 8u}) {
    options.coarse_cells = coarse_cells;
    passes = {};
    mesh = generate_hex_mesh(j.model().mesh, j.model().geometry, *j.projector, j.blocks(), options, {}, &passes);
    ASSERT_TRUE(mesh.ok());
    EXPECT_EQ(passes.coarse_hexes, 0u);
    EXPECT_TRUE(std::find(passes.optimisation.passes.begin(), passes.optimisation.passes.end(), "multilevel") ==
                passes.optimisation.passes.end());
  }
  options.optimise = false;
  passes = {};
  ASSERT_TRUE(generate_hex_mesh(j.model().mesh, j.model().geometry, *j.projector, j.blocks(), options, {}, &passes).ok());
  EXPECT_FALSE(passes.optimised);
  EXPECT_TRUE(passes.optimisation.passes.empty());
  EXPECT_EQ(passes.coarse_hexes, 0u);
}

}  // namespace
