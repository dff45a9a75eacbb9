#include "dualblock/mesh/wall_thickness.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.h"

using namespace dualblock;

namespace {

// A 1 x 1 x 0.1 plate of 4^3 Kuhn cubes: a ray across a cube at a generic point crosses 3 of its 6
// tets, so every ray crosses 12; rays from the big faces travel 0.1, the others 1.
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
    EXPECT_EQ(walls.face_tets_across[i], 12u) << "face " << i;
  }
  EXPECT_EQ(big, 2u * 4 * 4 * 2);
  ASSERT_TRUE(walls.thinnest);
  EXPECT_NEAR(walls.thinnest->thickness, 0.1, 1e-12);
  EXPECT_NEAR(walls.thinnest->at[2], 0.05, 1e-12);  // the ray's middle
  EXPECT_EQ(walls.fewest->tets_across, 12u);
  EXPECT_EQ(walls.faces_thin, 0u);
  EXPECT_EQ(walls.thin_area_fraction, 0.0);
  WallThicknessOptions strict;
  strict.thin_tets_across = 13;
  const WallThickness thin = measure_wall_thickness(mesh, strict);
  EXPECT_EQ(thin.faces_thin, mesh.num_boundary_faces());
  EXPECT_NEAR(thin.thin_area_fraction, 1.0, 1e-12);
}

// Rotated, the rays run oblique to the axes and still measure 1 from every face.
TEST(WallThickness, RotatedCubeIsOneThickFromEveryFace) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(3, {1, 2, 3}, 0.7));
  const WallThickness walls = measure_wall_thickness(mesh);
  for (std::uint32_t i = 0; i < mesh.num_boundary_faces(); ++i) {
    EXPECT_NEAR(walls.face_thickness[i], 1.0, 1e-9) << "face " << i;
    EXPECT_EQ(walls.face_tets_across[i], 9u) << "face " << i;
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
