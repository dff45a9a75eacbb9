#include "dualblock/mesh/wall_thickness.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.h"

using namespace dualblock;

namespace {

// A 1 x 1 x 0.1 plate of 4^3 Kuhn cubes: a ray across a cube at a generic point crosses 3 of its 6
// tets, so every ray crosses 12; rays from the big faces travel 0.1, the others 1. Its tets' edges
// are about 0.24 long: the big faces' walls are thin (0.4 edges across), the sides' not (4).
TEST(WallThickness, PlateIsThickAsItsHeightWithTwelveTetsAcross) {
  auto fixture = fixtures::grid_cube(4);
  for (Vec3& p : fixture.points) p[2] *= 0.1;
  const TetMesh mesh = fixtures::make_mesh(std::move(fixture));
  const WallThickness walls = measure_wall_thickness(mesh);
  ASSERT_EQ(walls.face_thickness.size(), mesh.num_boundary_faces());
  std::size_t big = 0;
  for (std::uint32_t i = 0; i < mesh.num_boundary_faces(); ++i) {
    const Vec3 n = mesh.boundary_face_normal(BoundaryFaceId(i));
    const double expected = std::abs(n[2]) > 0.5 ? 0.1 : 1.0;
    big += std::abs(n[2]) > 0.5;
    EXPECT_NEAR(walls.face_thickness[i], expected, 1e-12) << "face " << i;
    EXPECT_EQ(walls.face_tets_crossed[i], 12u) << "face " << i;
    EXPECT_EQ(walls.face_edges_across[i] < 1, std::abs(n[2]) > 0.5) << "face " << i;
    EXPECT_GT(walls.face_edges_across[i], 0.3) << "face " << i;
  }
  EXPECT_EQ(big, 2u * 4 * 4 * 2);
  EXPECT_EQ(walls.faces_thin, big);
  ASSERT_TRUE(walls.thinnest);
  EXPECT_NEAR(walls.thinnest->thickness, 0.1, 1e-12);
  EXPECT_NEAR(walls.thinnest->at[2], 0.05, 1e-12);  // the ray's middle
  EXPECT_NEAR(walls.fewest->thickness, 0.1, 1e-12);
  // The big faces' area over the boundary's: 2 / (2 + 4 * 0.1).
  EXPECT_NEAR(walls.thin_area_fraction, 2 / 2.4, 1e-12);
  WallThicknessOptions loose;
  loose.thin_edges_across = 0.1;
  EXPECT_EQ(measure_wall_thickness(mesh, loose).faces_thin, 0u);
}

// Rotated, the rays run oblique to the axes and still measure 1 from every face. Every Kuhn tet of a
// cube of side h has edges h, h, h, h√2, h√2, h√3: 1 / mean = 18 / (3 + 2√2 + √3) edges across.
TEST(WallThickness, RotatedCubeIsOneThickFromEveryFace) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(3, {1, 2, 3}, 0.7));
  const WallThickness walls = measure_wall_thickness(mesh);
  for (std::uint32_t i = 0; i < mesh.num_boundary_faces(); ++i) {
    EXPECT_NEAR(walls.face_thickness[i], 1.0, 1e-9) << "face " << i;
    EXPECT_EQ(walls.face_tets_crossed[i], 9u) << "face " << i;
    EXPECT_NEAR(walls.face_edges_across[i], 18 / (3 + 2 * std::sqrt(2.0) + std::sqrt(3.0)), 1e-9) << "face " << i;
  }
}

// An L (a 2 x 2 x 2 grid without its (1, 1) column): legs 0.5 thick, the rest 1.
TEST(WallThickness, LShapeLegsAreHalfThick) {
  auto fixture = fixtures::grid_cube(2);
  // Drop the cube (1, 1, *) of the 2 x 2 x 2 grid: tets 6 * (i + 2 (j + 2 k)) for i = j = 1.
  fixtures::TetList kept;
  for (std::size_t t = 0; t < fixture.tets.size(); ++t) {
    const std::size_t cube = t / 6, i = cube % 2, j = (cube / 2) % 2;
    if (!(i == 1 && j == 1)) kept.push_back(fixture.tets[t]);
  }
  const TetMesh mesh = fixtures::make_mesh(fixture.points, kept);
  const WallThickness walls = measure_wall_thickness(mesh);
  std::size_t counted = 0;
  for (std::uint32_t i = 0; i < mesh.num_boundary_faces(); ++i) {
    if (!std::isfinite(walls.face_thickness[i])) continue;
    ++counted;
    EXPECT_TRUE(std::abs(walls.face_thickness[i] - 0.5) < 1e-12 || std::abs(walls.face_thickness[i] - 1.0) < 1e-12)
        << "face " << i << ": " << walls.face_thickness[i];
  }
  EXPECT_EQ(counted, mesh.num_boundary_faces());  // axis-aligned: every ray reaches an opposite face
  EXPECT_NEAR(walls.thinnest->thickness, 0.5, 1e-12);
}

}  // namespace
