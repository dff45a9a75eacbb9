#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

#include "dualblock/sheets/dual_sheet.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

class Lcg {
 public:
  explicit Lcg(std::uint64_t seed) : state_(seed) {}
  double uniform(double lo, double hi) {
    state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(state_ >> 11) / 9007199254740992.0;
  }

 private:
  std::uint64_t state_;
};


TEST(TetLocator, FindsTheTetContainingRandomPoints) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(7, {1, 2, 3}, 0.4));
  const TetLocator locator(mesh);
  Lcg rng(7);
  for (int i = 0; i < 2000; ++i) {
    // A random point inside a random tet (random barycentrics), so it is inside the mesh.
    const TetId t(static_cast<std::uint32_t>(rng.uniform(0, static_cast<double>(mesh.num_tets()))));
    std::array<double, 4> w;
    double sum = 0;
    for (double& wi : w) sum += (wi = rng.uniform(0.01, 1));
    Vec3 p{};
    for (int k = 0; k < 4; ++k) p = p + (w[k] / sum) * mesh.point(mesh.tet_vertex(t, k));
    EXPECT_TRUE(locator.inside(p));
    const TetId found = locator.locate(p);
    ASSERT_TRUE(found.valid());
    EXPECT_GE(min_barycentric(mesh, found, p), -1e-12);
    EXPECT_EQ(found, t);  // the point is strictly inside t only
  }
  // Vertices and face points are found too (in one of their tets).
  for (std::uint32_t v = 0; v < mesh.num_vertices(); v += 13) {
    const Vec3& p = mesh.point(VertexId(v));
    EXPECT_TRUE(locator.inside(p));
    EXPECT_GE(min_barycentric(mesh, locator.locate(p), p), -1e-10);
  }
}

TEST(TetLocator, ReportsOutsidePointsAndTheNearestTet) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(5));
  const TetLocator locator(mesh);
  Lcg rng(11);
  for (int i = 0; i < 300; ++i) {
    Vec3 p{rng.uniform(-1, 2), rng.uniform(-1, 2), rng.uniform(-1, 2)};
    const bool inside_cube = p[0] >= 0 && p[0] <= 1 && p[1] >= 0 && p[1] <= 1 && p[2] >= 0 && p[2] <= 1;
    if (inside_cube) continue;
    EXPECT_FALSE(locator.inside(p));
    const TetId t = locator.locate(p);
    ASSERT_TRUE(t.valid());
    // The nearest tet touches the cube's closest point to p.
    Vec3 q = p;
    for (double& c : q) c = std::clamp(c, 0.0, 1.0);
    EXPECT_GE(min_barycentric(mesh, t, q), -1e-9) << "p " << p[0] << " " << p[1] << " " << p[2];
  }
}

}  // namespace
}  // namespace dualblock
