// Verdict's hex scaled Jacobian (reference values from VTK 9.1's vtkMeshQuality::HexScaledJacobian,
// computed with Debian's python3-vtk9 on double-precision vtkPoints) and the quality summary of a mesh.
#include <gtest/gtest.h>

#include <cmath>

#include "dualblock/hex/hex_quality.h"

using namespace dualblock;

namespace {

using Hex = std::array<Vec3, 8>;
const Hex kCube = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

Hex from_flat(const std::array<double, 24>& v) {
  Hex h;
  for (int i = 0; i < 8; ++i) h[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return h;
}

TEST(HexQuality, VerdictOnKnownHexes) {
  EXPECT_NEAR(verdict_hex_scaled_jacobian(kCube), 1.0, 1e-15);
  Hex box = kCube;
  for (Vec3& p : box) p = {2 * p[0], 0.5 * p[1], 3 * p[2]};
  EXPECT_NEAR(verdict_hex_scaled_jacobian(box), 1.0, 1e-15);  // scale-free

  Hex sheared = kCube;
  for (int i = 4; i < 8; ++i) sheared[i][0] += 1.0;
  EXPECT_NEAR(verdict_hex_scaled_jacobian(sheared), 0.70710678118654746, 1e-12);

  const Hex mirrored = {kCube[0], kCube[3], kCube[2], kCube[1], kCube[4], kCube[7], kCube[6], kCube[5]};
  EXPECT_NEAR(verdict_hex_scaled_jacobian(mirrored), -1.0, 1e-15);

  const Hex frustum = {{{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0.5, 0.5, 1}, {1.5, 0.5, 1}, {1.5, 1.5, 1}, {0.5, 1.5, 1}}};
  EXPECT_NEAR(verdict_hex_scaled_jacobian(frustum), 0.81649658092772615, 1e-12);

  Hex dented = kCube;
  dented[6] = {0.2, 0.2, 0.2};
  EXPECT_NEAR(verdict_hex_scaled_jacobian(dented), -0.9231390846135491, 1e-12);

  // Top face turned by 60 degrees about the vertical axis.
  Hex twisted = kCube;
  const double a = M_PI / 3;
  for (int i = 4; i < 8; ++i) {
    const double x = kCube[i][0] - 0.5, y = kCube[i][1] - 0.5;
    twisted[i] = {0.5 + std::cos(a) * x - std::sin(a) * y, 0.5 + std::sin(a) * x + std::cos(a) * y, 1};
  }
  EXPECT_NEAR(verdict_hex_scaled_jacobian(twisted), 0.81649658092772603, 1e-12);

  // A collapsed edge: Verdict's VERDICT_DBL_MAX.
  Hex collapsed = kCube;
  collapsed[1] = collapsed[0];
  EXPECT_EQ(verdict_hex_scaled_jacobian(collapsed), kDegenerateScaledJacobian);
}

TEST(HexQuality, VerdictOnRandomHexes) {
  const std::array<std::pair<std::array<double, 24>, double>, 3> cases = {{
      {{-0.13101768645405432, 0.022114612647975929, -0.065022416725960375, 1.0519600192980971, 0.062860152054027008,
        -0.21723557038009345, 0.75658399577743707, 1.1687345410482299, -0.12032299283599618, -0.13283451947665181,
        1.2478224177552315, -0.014868246238776028, 0.16823072563719438, -0.011823395650332524, 1.069534070272081,
        0.82530821201176197, 0.067430329142594225, 1.1840226535716485, 1.0115906051916506, 1.1206259281007451,
        1.0857057376847963, -0.21798428088650135, 1.1291151231434087, 1.0455497914656589},
       0.8912575836690404},
      {{-0.099366170242143836, -0.234494124265125, 0.18276361848947281, 0.98637454433273342, 0.10941196203290154,
        0.18940640012774085, 1.1070647418056012, 1.2105493337919373, -0.052518297999628039, 0.15045438549261414,
        0.97231052802538032, 0.21779336085226053, 0.18943333016902081, -0.2012728451345614, 0.8179844301003345,
        0.85849347061656867, 0.23274006944910147, 0.96808093331371459, 1.0633241454334019, 0.90051309921275269,
        1.0036214919145299, -0.057066870577548723, 0.92545524438509008, 1.0425370537026817},
       0.64058990467911603},
      {{0.042125896485099457, 0.20210088542388754, 0.090991068317483326, 1.2144728006000085, 0.17820028319837783,
        0.24549482243440757, 1.0856367710812591, 0.83154981098553482, 0.18031876655813411, 0.23231647365453068,
        1.2023479922561182, 0.034553751737161742, 0.10690851008709962, -0.14443750816220086, 1.1658039651366772,
        1.0367661761756424, -0.1075212690068974, 0.78173028857261473, 1.17697124421134, 1.2449030074607905,
        0.79425904655486423, 0.15029766062875094, 0.95523091367295443, 0.82538268722640473},
       0.68456223743282374},
  }};
  for (const auto& [coords, expected] : cases) EXPECT_NEAR(verdict_hex_scaled_jacobian(from_flat(coords)), expected, 1e-12);
}

TEST(HexQuality, SummaryCountsHistogramAndInversions) {
  HexMesh mesh;
  mesh.points.assign(kCube.begin(), kCube.end());
  Hex sheared = kCube;
  for (int i = 4; i < 8; ++i) sheared[i][0] += 1.0;
  mesh.points.insert(mesh.points.end(), sheared.begin() + 4, sheared.end());  // points 8..11
  mesh.hexes = {{0, 1, 2, 3, 4, 5, 6, 7}, {0, 1, 2, 3, 8, 9, 10, 11}, {0, 3, 2, 1, 4, 7, 6, 5}, {0, 0, 2, 3, 4, 5, 6, 7}};
  mesh.point_on.assign(mesh.points.size(), Classification{3, 0});
  const HexQuality q = measure_hex_quality(mesh, nullptr);
  ASSERT_EQ(q.scaled_jacobian.size(), 4u);
  EXPECT_NEAR(q.scaled_jacobian[0], 1.0, 1e-15);
  EXPECT_NEAR(q.scaled_jacobian[1], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(q.scaled_jacobian[2], -1.0, 1e-15);
  EXPECT_EQ(q.scaled_jacobian[3], kDegenerateScaledJacobian);
  EXPECT_EQ(q.degenerate, 1u);
  EXPECT_EQ(q.inverted, 2u);  // the mirrored hex and the collapsed one
  EXPECT_NEAR(q.min_scaled_jacobian, -1.0, 1e-15);
  EXPECT_NEAR(q.mean_scaled_jacobian, std::sqrt(0.5) / 3.0, 1e-12);
  std::uint32_t total = 0;
  for (std::uint32_t c : q.histogram) total += c;
  EXPECT_EQ(total, 3u);
  EXPECT_EQ(q.histogram[0], 1u);                          // -1
  EXPECT_EQ(q.histogram[17], 1u);                         // 0.707 in [0.7, 0.8)
  EXPECT_EQ(q.histogram[kQualityHistogramBins - 1], 1u);  // exactly 1
  EXPECT_EQ(q.max_boundary_distance, 0.0);
}

}  // namespace
