#include "dualblock/singularity/singularity_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numeric>
#include <random>
#include <set>

#include "dualblock/frame/frame_math.h"
#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/sheets/dual_sheet.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::TetFixture;
using Quat = Eigen::Quaterniond;

constexpr double kPi = 3.14159265358979323846;

Quat rot_z(double angle) { return Quat(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ())); }

FrameField make_field(const std::vector<Vec3>& points, const std::function<Quat(const Vec3&)>& frame) {
  FrameField field;
  field.source = "test";
  for (const Vec3& p : points) {
    const Quat q = frame(p).normalized();
    field.rotations.push_back(q);
    field.sh.push_back(sh_of_rotation(q.toRotationMatrix()));
  }
  return field;
}

// The field of a straight singular line along z through (x0, y0): Rz(sign * phi / 4).
std::function<Quat(const Vec3&)> line_field(double x0, double y0, double sign) {
  return [=](const Vec3& p) { return rot_z(sign * std::atan2(p[1] - y0, p[0] - x0) / 4); };
}

// Grid cube with n cells a side; the test lines sit at irrational offsets inside a cell column,
// away from the column's diagonal, so they cross tet interiors and face interiors only.
constexpr double kDx = 0.41421356237309515;  // sqrt(2) - 1
constexpr double kDy = 0.7320508075688772;   // sqrt(3) - 1

double distance_to_z_line(const Vec3& p, double x0, double y0) { return std::hypot(p[0] - x0, p[1] - y0); }

double tet_diameter(const TetMesh& mesh, TetId t) {
  double d = 0;
  const auto v = mesh.tet_vertices(t);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) d = std::max(d, norm(mesh.point(v[i]) - mesh.point(v[j])));
  return d;
}

std::size_t count_singular_faces(const SingularityGraph& g) {
  std::size_t n = 0;
  for (std::uint8_t b : g.singular_faces) n += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(b)));
  return n;
}

TEST(SingularityGraph, ConstantFieldIsRegular) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(6));
  for (const Quat q : {Quat::Identity(), Quat(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()))}) {
    const FrameField field = make_field(mesh.points(), [&](const Vec3&) { return q; });
    const SingularityGraph g = detect_singularities(mesh, field);
    ASSERT_EQ(g.tet_class.size(), mesh.num_tets());
    EXPECT_EQ(g.singular_tets(), 0u);
    EXPECT_EQ(count_singular_faces(g), 0u);
    EXPECT_TRUE(g.lines.empty());
    EXPECT_TRUE(g.points.empty());
  }
}

TEST(SingularityGraph, SmoothlyRotatingFieldIsRegular) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(8));
  // Rotation about z by 0.3 x, then a slow twist about x: a smooth regular field.
  const FrameField field = make_field(mesh.points(), [](const Vec3& p) {
    return rot_z(0.3 * p[0]) * Quat(Eigen::AngleAxisd(0.5 * p[2], Eigen::Vector3d::UnitX()));
  });
  const SingularityGraph g = detect_singularities(mesh, field);
  EXPECT_EQ(g.singular_tets(), 0u);
  EXPECT_EQ(count_singular_faces(g), 0u);
}

// Checks the one z line of a grid_cube-based mesh.
void expect_single_z_line(const TetMesh& mesh, const SingularityGraph& g, double x0, double y0, int valence) {
  ASSERT_EQ(g.lines.size(), 1u);
  EXPECT_TRUE(g.points.empty());
  const SingularLine& line = g.lines[0];
  EXPECT_EQ(line.valence, valence);
  EXPECT_FALSE(line.mixed_3_5);
  EXPECT_GT(std::abs(line.direction[2]), 0.999);
  EXPECT_NEAR(norm(line.direction), 1.0, 1e-12);
  // From the bottom face to the top face.
  ASSERT_EQ(line.ends[0].kind, LineEnd::Kind::boundary);
  ASSERT_EQ(line.ends[1].kind, LineEnd::Kind::boundary);
  const double z0 = line.ends[0].position[2], z1 = line.ends[1].position[2];
  EXPECT_NEAR(std::min(z0, z1), 0.0, 1e-12);
  EXPECT_NEAR(std::max(z0, z1), 1.0, 1e-12);
  // Direction oriented from ends[0] to ends[1].
  EXPECT_GT(line.direction[2] * (z1 - z0), 0);
  for (const LineEnd& end : line.ends) EXPECT_LE(distance_to_z_line(end.position, x0, y0), 1.0 / 8);
  EXPECT_GE(line.length, 1.0);
  EXPECT_LE(line.length, 1.6);
  // Every tet of the line lies within one tet of the true line, and the chain is face-connected.
  for (std::size_t k = 0; k < line.tets.size(); ++k) {
    const TetId t = line.tets[k];
    EXPECT_LE(distance_to_z_line(mesh.tet_centroid(t), x0, y0), tet_diameter(mesh, t)) << "tet " << t.value;
    EXPECT_EQ(g.tet_line[t.index()], 0u);
    if (k + 1 < line.tets.size()) {
      bool adjacent = false;
      for (int f = 0; f < 4; ++f) adjacent |= mesh.tet_neighbour(t, f) == line.tets[k + 1];
      EXPECT_TRUE(adjacent) << "tets " << k << " and " << k + 1;
    }
  }
  EXPECT_EQ(g.singular_tets(), line.tets.size());
  // The line crosses every horizontal layer of cells.
  std::set<int> layers;
  for (TetId t : line.tets) layers.insert(static_cast<int>(std::floor(mesh.tet_centroid(t)[2] * 8)));
  EXPECT_EQ(layers.size(), 8u);
  // Interior line tets have 2 singular interior faces; the two end tets touch the boundary.
  EXPECT_EQ(g.tet_class[line.tets.front().index()], TetSingularity::line_end);
  EXPECT_EQ(g.tet_class[line.tets.back().index()], TetSingularity::line_end);
  for (std::size_t k = 1; k + 1 < line.tets.size(); ++k) EXPECT_EQ(g.tet_class[line.tets[k].index()], TetSingularity::line);
}

TEST(SingularityGraph, PositiveQuarterTurnIsValence3) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(8));
  const double x0 = (4 + kDx) / 8, y0 = (4 + kDy) / 8;
  const FrameField field = make_field(mesh.points(), line_field(x0, y0, +1));
  const SingularityGraph g = detect_singularities(mesh, field);
  expect_single_z_line(mesh, g, x0, y0, 3);
}

TEST(SingularityGraph, NegativeQuarterTurnIsValence5) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(8));
  const double x0 = (3 + kDx) / 8, y0 = (4 + kDy) / 8;
  const FrameField field = make_field(mesh.points(), line_field(x0, y0, -1));
  const SingularityGraph g = detect_singularities(mesh, field);
  expect_single_z_line(mesh, g, x0, y0, 5);
}

// The sign rule at face level: the horizontal face pierced by a +phi/4 line, seen with its normal
// up (counter-clockwise from above), turns its frame by +90 degrees about +z.
TEST(SingularityGraph, FaceHolonomySignConvention) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(8));
  const double x0 = (4 + kDx) / 8, y0 = (4 + kDy) / 8;
  for (double sign : {+1.0, -1.0}) {
    const FrameField field = make_field(mesh.points(), line_field(x0, y0, sign));
    int checked = 0;
    for (std::uint32_t i = 0; i < mesh.num_tets(); ++i) {
      const TetId t(i);
      for (int f = 0; f < 4; ++f) {
        const FaceHolonomy h = face_holonomy(mesh, field, t, f);
        const bool horizontal = std::abs(h.normal[2]) > 0.999;
        if (h.element == 0) {
          EXPECT_EQ(h.valence, 4);
          continue;
        }
        EXPECT_EQ(h.angle_deg, 90);
        EXPECT_EQ(h.valence, sign > 0 ? 3 : 5);
        EXPECT_GT(std::abs(h.axis[2]), 1 - 1e-9);
        // World rotation +90 about `axis`; with the normal up the axis is +z for the +phi/4 field.
        const double up = h.normal[2] > 0 ? 1 : -1;
        if (horizontal) {
          EXPECT_NEAR(h.axis[2] * up, sign, 1e-9);
          EXPECT_NEAR(h.turning_deg, sign * 90, 1e-6);
          ++checked;
        }
      }
    }
    EXPECT_EQ(checked, 2 * 7 + 2);  // 7 interior horizontal faces seen from both sides, 2 boundary faces
  }
}

TEST(SingularityGraph, TwoLinesOfOppositeSign) {
  const int n = 12;
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(n));
  const double xa = (3 + kDx) / n, xb = (8 + kDx) / n, y0 = (6 + kDy) / n;
  const FrameField field = make_field(mesh.points(), [&](const Vec3& p) {
    return rot_z((std::atan2(p[1] - y0, p[0] - xa) - std::atan2(p[1] - y0, p[0] - xb)) / 4);
  });
  const SingularityGraph g = detect_singularities(mesh, field);
  ASSERT_EQ(g.lines.size(), 2u);
  EXPECT_TRUE(g.points.empty());
  std::multiset<int> valences;
  for (const SingularLine& line : g.lines) {
    EXPECT_FALSE(line.mixed_3_5);
    EXPECT_GT(std::abs(line.direction[2]), 0.999);
    for (const LineEnd& end : line.ends) EXPECT_EQ(end.kind, LineEnd::Kind::boundary);
    const Vec3 c = mesh.tet_centroid(line.tets[line.tets.size() / 2]);
    const int expected = std::abs(c[0] - xa) < std::abs(c[0] - xb) ? 3 : 5;
    EXPECT_EQ(line.valence, expected);
    valences.insert(line.valence);
    for (TetId t : line.tets) {
      const double d = std::min(distance_to_z_line(mesh.tet_centroid(t), xa, y0), distance_to_z_line(mesh.tet_centroid(t), xb, y0));
      EXPECT_LE(d, tet_diameter(mesh, t));
    }
  }
  EXPECT_EQ(valences, (std::multiset<int>{3, 5}));
}

// Signed solid angle of the triangle (a, b, c) seen from the origin (Van Oosterom and Strackee).
double triangle_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = norm(a), lb = norm(b), lc = norm(c);
  const double num = dot(a, cross(b, c));
  const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  return 2 * std::atan2(num, den);
}

// A closed rectangular line in the plane y = y0 whose field turns about the fixed axis z:
// Rz(solid angle / 8). Going up one vertical side and down the other, the holonomy axis keeps its
// direction while the line reverses: one side is valence 3, the other valence 5 (a 3-5 line).
TEST(SingularityGraph, RectangleLoopIsA35Line) {
  const int n = 12;
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(n));
  const double y0 = (6 + kDy) / n;
  const double x1 = (3 + kDx) / n, x2 = (8 + kDx) / n, z1 = (3 + 0.2360679774997898) / n, z2 = (8 + 0.6457513110645907) / n;
  const std::array<Vec3, 4> corners = {{{x1, y0, z1}, {x2, y0, z1}, {x2, y0, z2}, {x1, y0, z2}}};
  const FrameField field = make_field(mesh.points(), [&](const Vec3& p) {
    const Vec3 a = corners[0] - p, b = corners[1] - p, c = corners[2] - p, d = corners[3] - p;
    return rot_z((triangle_solid_angle(a, b, c) + triangle_solid_angle(a, c, d)) / 8);
  });
  const SingularityGraph g = detect_singularities(mesh, field);
  ASSERT_EQ(g.lines.size(), 1u);
  EXPECT_TRUE(g.points.empty());
  const SingularLine& line = g.lines[0];
  EXPECT_EQ(line.ends[0].kind, LineEnd::Kind::loop);
  EXPECT_EQ(line.ends[1].kind, LineEnd::Kind::loop);
  EXPECT_TRUE(line.mixed_3_5);
  EXPECT_EQ(g.mixed_lines(), 1u);
  EXPECT_FALSE(line.spurious);  // 20 cells round: a loop of the field, not of the mesh
  EXPECT_EQ(g.spurious_lines(), 0u);
  // Perimeter of the rectangle, about.
  const double perimeter = 2 * ((x2 - x1) + (z2 - z1));
  EXPECT_GT(line.length, 0.9 * perimeter);
  EXPECT_LT(line.length, 1.6 * perimeter);
  for (TetId t : line.tets) {
    const Vec3 c = mesh.tet_centroid(t);
    EXPECT_LE(std::abs(c[1] - y0), tet_diameter(mesh, t));
  }
  // The vertical sides carry the two labels. The corners run (x1,z1) -> (x2,z1) -> (x2,z2) -> (x1,z2),
  // so the solid angle grows by 4 pi on a loop counter-clockwise about +z around the side x = x2
  // (which runs up): there the frame turns by +90 degrees about +z, as Rz(+phi/4) does: valence 3.
  // Around the side x = x1 (running down) it turns by -90 degrees: valence 5.
  for (const auto& [x, valence] : {std::pair{x1, 5}, std::pair{x2, 3}}) {
    int faces = 0;
    for (TetId t : line.tets) {
      const Vec3 c = mesh.tet_centroid(t);
      if (c[2] < z1 + 2.0 / n || c[2] > z2 - 2.0 / n || std::abs(c[0] - x) > 1.0 / n) continue;
      for (int f = 0; f < 4; ++f)
        if (g.singular_faces[t.index()] & (1u << f)) {
          EXPECT_EQ(face_holonomy(mesh, field, t, f).valence, valence);
          ++faces;
        }
    }
    EXPECT_GT(faces, 0);
  }
}

// Relabels vertices and tets and permutes each tet's corners; returns new tet -> old tet.
std::vector<std::uint32_t> shuffle_fixture(TetFixture& fx, std::mt19937& rng) {
  std::vector<std::uint32_t> vperm(fx.points.size());
  std::iota(vperm.begin(), vperm.end(), 0u);
  std::shuffle(vperm.begin(), vperm.end(), rng);  // old vertex -> new vertex
  std::vector<Vec3> points(fx.points.size());
  for (std::size_t v = 0; v < vperm.size(); ++v) points[vperm[v]] = fx.points[v];
  std::vector<std::uint32_t> order(fx.tets.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  fixtures::TetList tets;
  for (std::uint32_t old : order) {
    auto t = fx.tets[old];
    for (auto& v : t) v = vperm[v];
    std::shuffle(t.begin(), t.end(), rng);  // build_tet_mesh fixes the orientation
    tets.push_back(t);
  }
  fx.points = std::move(points);
  fx.tets = std::move(tets);
  return order;
}

TEST(SingularityGraph, IndependentOfNumbering) {
  TetFixture fx = fixtures::grid_cube(8);
  const double xa = (2 + kDx) / 8, xb = (5 + kDx) / 8, y0 = (4 + kDy) / 8;
  const auto frame = [&](const Vec3& p) {
    return rot_z((std::atan2(p[1] - y0, p[0] - xa) - std::atan2(p[1] - y0, p[0] - xb)) / 4) *
           Quat(Eigen::AngleAxisd(0.2 * p[2], Eigen::Vector3d::UnitX()));
  };
  const TetMesh mesh = fixtures::make_mesh(fx);
  const SingularityGraph g = detect_singularities(mesh, make_field(mesh.points(), frame));
  ASSERT_EQ(g.lines.size(), 2u);
  std::set<std::uint32_t> singular;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t)
    if (g.tet_class[t] != TetSingularity::regular) singular.insert(t);

  std::mt19937 rng(12345);
  for (int trial = 0; trial < 3; ++trial) {
    TetFixture shuffled = fx;
    const auto old_of_new = shuffle_fixture(shuffled, rng);
    const TetMesh mesh2 = fixtures::make_mesh(shuffled);
    const SingularityGraph g2 = detect_singularities(mesh2, make_field(mesh2.points(), frame));
    EXPECT_EQ(g2.singular_tets(), g.singular_tets());
    EXPECT_EQ(count_singular_faces(g2), count_singular_faces(g));
    ASSERT_EQ(g2.lines.size(), g.lines.size());
    EXPECT_EQ(g2.points.size(), g.points.size());
    std::set<std::uint32_t> singular2;
    for (std::uint32_t t = 0; t < mesh2.num_tets(); ++t)
      if (g2.tet_class[t] != TetSingularity::regular) singular2.insert(old_of_new[t]);
    EXPECT_EQ(singular2, singular);
    std::multiset<int> v1, v2;
    for (const auto& l : g.lines) v1.insert(l.valence);
    for (const auto& l : g2.lines) v2.insert(l.valence);
    EXPECT_EQ(v1, v2);
    for (const auto& l : g2.lines) EXPECT_GT(std::abs(l.direction[2]), 0.99);
  }
}

TEST(SingularityGraph, InvariantUnderRigidRotation) {
  std::mt19937 rng(2024);
  std::normal_distribution<double> normal;
  TetFixture fx = fixtures::grid_cube(8);
  const double x0 = (4 + kDx) / 8, y0 = (3 + kDy) / 8;
  const Vec3 centre = {0.5, 0.5, 0.5};
  for (int trial = 0; trial < 3; ++trial) {
    const Quat q = Quat(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Matrix3d r = q.toRotationMatrix();
    for (double sign : {+1.0, -1.0}) {
      TetFixture rotated = fx;
      for (Vec3& p : rotated.points) {
        const Eigen::Vector3d x = r * Eigen::Vector3d(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]);
        p = {x[0] + centre[0], x[1] + centre[1], x[2] + centre[2]};
      }
      const TetMesh mesh = fixtures::make_mesh(rotated);
      // Frames of the rotated field: q * (frame at the unrotated point).
      const auto base = line_field(x0, y0, sign);
      const FrameField field = make_field(mesh.points(), [&](const Vec3& p) {
        const Eigen::Vector3d x = r.transpose() * Eigen::Vector3d(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]);
        return q * base({x[0] + centre[0], x[1] + centre[1], x[2] + centre[2]});
      });
      const SingularityGraph g = detect_singularities(mesh, field);
      ASSERT_EQ(g.lines.size(), 1u);
      EXPECT_TRUE(g.points.empty());
      EXPECT_EQ(g.lines[0].valence, sign > 0 ? 3 : 5);
      const Eigen::Vector3d axis = r.col(2);
      const Vec3& d = g.lines[0].direction;
      EXPECT_GT(std::abs(axis.dot(Eigen::Vector3d(d[0], d[1], d[2]))), 0.999);
      for (const LineEnd& end : g.lines[0].ends) EXPECT_EQ(end.kind, LineEnd::Kind::boundary);
    }
  }
}

// Frames that turn by nearly 45 degrees along an edge are ambiguous; the SH-path subdivision
// follows the blended field instead. The result equals the reference computed with a very fine
// subdivision.
TEST(SingularityGraph, SubdivisionAgreesWithFineSubdivision) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(4));
  // A coarse mesh around a line: steps between neighbouring frames are large.
  const double x0 = (2 + kDx) / 4, y0 = (1 + kDy) / 4;
  const FrameField field = make_field(mesh.points(), [&](const Vec3& p) {
    return line_field(x0, y0, 1)(p) * Quat(Eigen::AngleAxisd(0.6 * p[0], Eigen::Vector3d::UnitY()));
  });
  SingularityOptions fine;
  fine.subdivide_angle_deg = 5;
  fine.edge_step_deg = 2;
  fine.max_edge_steps = 32;
  const SingularityGraph a = detect_singularities(mesh, field);
  const SingularityGraph b = detect_singularities(mesh, field, fine);
  EXPECT_EQ(a.singular_faces, b.singular_faces);
  EXPECT_EQ(a.lines.size(), b.lines.size());
}

TEST(SingularityGraph, Deterministic) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(8));
  const FrameField field = make_field(mesh.points(), line_field((4 + kDx) / 8, (4 + kDy) / 8, 1));
  const SingularityGraph a = detect_singularities(mesh, field);
  const SingularityGraph b = detect_singularities(mesh, field);
  EXPECT_EQ(a.singular_faces, b.singular_faces);
  EXPECT_EQ(a.tet_line, b.tet_line);
  ASSERT_EQ(a.lines.size(), b.lines.size());
  EXPECT_EQ(a.lines[0].tets, b.lines[0].tets);
  EXPECT_EQ(a.lines[0].length, b.lines[0].length);
}

// A random field is singular almost everywhere: the graph's invariants must still hold.
void check_graph_invariants(const TetMesh& mesh, const SingularityGraph& g) {
  const std::size_t nt = mesh.num_tets();
  ASSERT_EQ(g.tet_class.size(), nt);
  ASSERT_EQ(g.singular_faces.size(), nt);
  ASSERT_EQ(g.tet_line.size(), nt);
  ASSERT_EQ(g.tet_point.size(), nt);
  const auto box = mesh.bounding_box();
  for (std::uint32_t i = 0; i < nt; ++i) {
    const TetId t(i);
    int count = 0, boundary = 0;
    for (int f = 0; f < 4; ++f) {
      const bool singular = g.singular_faces[i] & (1u << f);
      const TetId nb = mesh.tet_neighbour(t, f);
      if (nb.valid()) {
        // The same verdict on both sides of a face.
        EXPECT_EQ(singular, bool(g.singular_faces[nb.index()] & (1u << mesh.tet_neighbour_face(t, f))));
      } else if (singular) {
        ++boundary;
      }
      count += singular;
    }
    // Edge transitions are a discrete connection: a tet never has exactly one singular face.
    EXPECT_NE(count, 1) << "tet " << i;
    TetSingularity expected = count == 0   ? TetSingularity::regular
                              : count >= 3 ? TetSingularity::point
                              : boundary == 0 ? TetSingularity::line
                                              : TetSingularity::line_end;
    // A junction link's tets (two singular faces) are merged into their point.
    if (count == 2 && g.tet_class[i] == TetSingularity::point) expected = TetSingularity::point;
    EXPECT_EQ(g.tet_class[i], expected);
    const bool on_line = expected == TetSingularity::line || expected == TetSingularity::line_end;
    EXPECT_EQ(g.tet_line[i] != UINT32_MAX, on_line);
    EXPECT_EQ(g.tet_point[i] != UINT32_MAX, expected == TetSingularity::point);
  }
  std::size_t point_ends = 0;
  for (std::uint32_t li = 0; li < g.lines.size(); ++li) {
    const SingularLine& line = g.lines[li];
    ASSERT_FALSE(line.tets.empty());
    EXPECT_NEAR(norm(line.direction), 1.0, 1e-9);
    EXPECT_GT(line.length, 0);
    for (TetId t : line.tets) EXPECT_EQ(g.tet_line[t.index()], li);
    for (std::size_t k = 0; k + 1 < line.tets.size(); ++k) {
      bool linked = false;
      for (int f = 0; f < 4; ++f)
        linked |= mesh.tet_neighbour(line.tets[k], f) == line.tets[k + 1] && (g.singular_faces[line.tets[k].index()] & (1u << f));
      EXPECT_TRUE(linked) << "line " << li << " tets " << k << ", " << k + 1;
    }
    for (const LineEnd& end : line.ends) {
      EXPECT_NE(end.kind, LineEnd::Kind::open);
      if (end.kind == LineEnd::Kind::point) {
        ++point_ends;
        ASSERT_LT(end.point, g.points.size());
        const auto& lines = g.points[end.point].lines;
        EXPECT_NE(std::find(lines.begin(), lines.end(), li), lines.end());
      } else if (end.kind == LineEnd::Kind::boundary) {
        bool on_box = false;
        for (int k = 0; k < 3; ++k)
          on_box |= std::abs(end.position[k] - box[k]) < 1e-12 || std::abs(end.position[k] - box[k + 3]) < 1e-12;
        EXPECT_TRUE(on_box);
      }
    }
    EXPECT_EQ(line.ends[0].kind == LineEnd::Kind::loop, line.ends[1].kind == LineEnd::Kind::loop);
  }
  std::size_t incidences = 0;
  for (std::uint32_t pi = 0; pi < g.points.size(); ++pi) {
    const SingularPoint& point = g.points[pi];
    incidences += point.lines.size();
    EXPECT_TRUE(std::is_sorted(point.tets.begin(), point.tets.end()));
    bool boundary = false;
    for (TetId t : point.tets) {
      EXPECT_EQ(g.tet_point[t.index()], pi);
      for (int f = 0; f < 4; ++f) {
        const TetId nb = mesh.tet_neighbour(t, f);
        boundary |= !nb.valid();
        // Face-adjacent point tets belong to the same point.
        if (nb.valid() && g.tet_class[nb.index()] == TetSingularity::point) EXPECT_EQ(g.tet_point[nb.index()], pi);
      }
    }
    EXPECT_EQ(point.boundary, boundary);
  }
  EXPECT_EQ(incidences, point_ends);
  EXPECT_EQ(g.interior_points() + g.boundary_points(), g.points.size());
}

TEST(SingularityGraph, RandomFieldInvariants) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(5));
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 3; ++trial) {
    const FrameField field = make_field(mesh.points(), [&](const Vec3&) {
      return Quat(normal(rng), normal(rng), normal(rng), normal(rng));
    });
    const SingularityGraph g = detect_singularities(mesh, field);
    EXPECT_GT(g.singular_tets(), mesh.num_tets() / 4);
    EXPECT_FALSE(g.points.empty());
    check_graph_invariants(mesh, g);
  }
}

// A smooth field with a noisy ball in the middle: lines leave the ball's points for the boundary.
TEST(SingularityGraph, NoisyBallInvariants) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(10));
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  const FrameField field = make_field(mesh.points(), [&](const Vec3& p) {
    const Vec3 c = {0.5, 0.5, 0.5};
    if (norm(p - c) < 0.22) return Quat(normal(rng), normal(rng), normal(rng), normal(rng));
    return rot_z(0.2 * p[0]);
  });
  const SingularityGraph g = detect_singularities(mesh, field);
  EXPECT_GT(g.interior_points(), 0u);
  check_graph_invariants(mesh, g);
  // Singular tets stay near the ball, except for lines that may leave it.
  for (const SingularPoint& point : g.points)
    for (TetId t : point.tets) EXPECT_LT(norm(mesh.tet_centroid(t) - Vec3{0.5, 0.5, 0.5}), 0.22 + 0.2);
}

TEST(SingularityGraph, GmdsCubeFieldIsRegular) {
  const std::filesystem::path path = DUALBLOCK_SHARED_DIR "/models/gmds/simpleCubeV2_FF.vtk";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  auto model = load_model(path);
  ASSERT_TRUE(model.ok()) << model.error().message;
  ASSERT_TRUE(model->frame_axes.has_value());
  auto field = frame_field_from_axes(*model->frame_axes);
  ASSERT_TRUE(field.ok()) << field.error().message;
  ASSERT_EQ(field->size(), model->mesh.num_vertices());
  const SingularityGraph g = detect_singularities(model->mesh, *field);
  EXPECT_EQ(g.singular_tets(), 0u);
  EXPECT_TRUE(g.lines.empty());
  EXPECT_TRUE(g.points.empty());
}

// Generated fields on real parts: a triangular prism has one valence-3 line along its axis, a
// pentagonal prism one valence-5 line (the sign convention on fields we did not construct).
void expect_prism_line(const char* name, int valence) {
  const std::filesystem::path path = std::filesystem::path(DUALBLOCK_SHARED_DIR "/models/hexme") / name;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  LoadOptions options;
  options.target_tets = 15000;
  auto model = load_model(path, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto generated = generate_frame_field(model->mesh, model->geometry);
  ASSERT_TRUE(generated.ok()) << generated.error().message;
  const SingularityGraph g = detect_singularities(model->mesh, generated->field);
  check_graph_invariants(model->mesh, g);
  ASSERT_EQ(g.lines.size(), 1u);
  EXPECT_TRUE(g.points.empty());
  const SingularLine& line = g.lines[0];
  EXPECT_EQ(line.valence, valence);
  EXPECT_FALSE(line.mixed_3_5);
  EXPECT_GT(std::abs(line.direction[2]), 0.95);  // the extrusion axis
  const auto box = model->mesh.bounding_box();
  for (const LineEnd& end : line.ends) {
    EXPECT_EQ(end.kind, LineEnd::Kind::boundary);
    EXPECT_TRUE(std::abs(end.position[2] - box[2]) < 1e-9 || std::abs(end.position[2] - box[5]) < 1e-9);
  }
  EXPECT_NE(line.ends[0].position[2], line.ends[1].position[2]);
}

// Three face-adjacent interior tets of a small grid: a - link - b, and one more tet c beside a.
struct LinkedPoints {
  TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(3));
  TetId a, link, b, c;
  SingularityGraph graph;
  LinkedPoints() {
    // An interior tet with two interior neighbours of its own, each with another interior one.
    for (std::uint32_t t = 0; t < mesh.num_tets() && !b.valid(); ++t) {
      std::vector<TetId> nbs;
      for (int f = 0; f < 4; ++f)
        if (mesh.tet_neighbour(TetId(t), f).valid()) nbs.push_back(mesh.tet_neighbour(TetId(t), f));
      if (nbs.size() < 4) continue;
      for (int f = 0; f < 4; ++f) {
        const TetId n = mesh.tet_neighbour(nbs[0], f);
        if (n.valid() && n != TetId(t) && n != nbs[1]) {
          a = nbs[0], link = TetId(t), b = nbs[1], c = n;
          break;
        }
      }
    }
    const std::size_t nt = mesh.num_tets();
    graph.tet_class.assign(nt, TetSingularity::regular);
    graph.singular_faces.assign(nt, 0);
    graph.tet_line.assign(nt, UINT32_MAX);
    graph.tet_point.assign(nt, UINT32_MAX);
    graph.tet_class[a.index()] = graph.tet_class[b.index()] = TetSingularity::point;
    graph.tet_class[link.index()] = graph.tet_class[c.index()] = TetSingularity::line;
    graph.tet_point[a.index()] = a < b ? 0 : 1;
    graph.tet_point[b.index()] = a < b ? 1 : 0;
    for (TetId t : {a < b ? a : b, a < b ? b : a}) {
      SingularPoint p;
      p.tets = {t};
      p.position = mesh.tet_centroid(t);
      graph.points.push_back(p);
    }
    const std::uint32_t pa = graph.tet_point[a.index()], pb = graph.tet_point[b.index()];
    SingularLine l0;  // the link, valence 0
    l0.tets = {link};
    l0.valence = 0;
    l0.ends[0] = {LineEnd::Kind::point, pa, graph.points[pa].position};
    l0.ends[1] = {LineEnd::Kind::point, pb, graph.points[pb].position};
    SingularLine l1;  // a line leaving a (to an open end: only the ends matter here)
    l1.tets = {c};
    l1.valence = 3;
    l1.ends[0] = {LineEnd::Kind::point, pa, graph.points[pa].position};
    l1.ends[1] = {LineEnd::Kind::boundary, UINT32_MAX, mesh.tet_centroid(c)};
    graph.lines = {l0, l1};
    graph.tet_line[link.index()] = 0;
    graph.tet_line[c.index()] = 1;
    graph.points[pa].lines = {0, 1};
    graph.points[pb].lines = {0};
  }
};

// The field of a closed line round two cells of the grid (the rectangle loop's construction): a loop
// of a few tets, which no hex mesh has. It is flagged spurious (shorter than spurious_loop_edges of its
// tets' edges), kept in the graph, and sheets cross it; with the option off it is a line like any other.
FrameField tiny_loop_field(const TetMesh& mesh, int n) {
  const double y0 = (6 + kDy) / n;
  const double x1 = (5 + kDx) / n, x2 = x1 + 2.0 / n, z1 = (5 + 0.2360679774997898) / n, z2 = z1 + 2.0 / n;
  const std::array<Vec3, 4> corners = {{{x1, y0, z1}, {x2, y0, z1}, {x2, y0, z2}, {x1, y0, z2}}};
  return make_field(mesh.points(), [&](const Vec3& p) {
    const Vec3 a = corners[0] - p, b = corners[1] - p, c = corners[2] - p, d = corners[3] - p;
    return rot_z((triangle_solid_angle(a, b, c) + triangle_solid_angle(a, c, d)) / 8);
  });
}

TEST(SingularityGraph, TinyLoopIsSpuriousButKept) {
  const int n = 12;
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(n));
  const FrameField field = tiny_loop_field(mesh, n);
  const SingularityGraph g = detect_singularities(mesh, field);
  ASSERT_EQ(g.lines.size(), 1u);
  const SingularLine& line = g.lines[0];
  EXPECT_EQ(line.ends[0].kind, LineEnd::Kind::loop);
  EXPECT_TRUE(line.spurious);
  EXPECT_GT(line.edge_length, 1.0 / n);  // a grid tet's mean edge: (3 + 2 sqrt 2 + sqrt 3) / 6 cells
  EXPECT_LT(line.edge_length, 1.5 / n);
  EXPECT_LT(line.length, 6 * line.edge_length);
  EXPECT_EQ(g.spurious_lines(), 1u);
  for (TetId t : line.tets) EXPECT_TRUE(g.spurious_tet(t));
  SingularityOptions off;
  off.spurious_loop_edges = 0;
  const SingularityGraph kept = detect_singularities(mesh, field, off);
  ASSERT_EQ(kept.lines.size(), 1u);
  EXPECT_FALSE(kept.lines[0].spurious);
  EXPECT_EQ(kept.lines[0].tets, line.tets);

  // A sheet normal to x through the loop's middle meets its two sides along x (whose holonomy axis is
  // z, 90 degrees from the normal): stopped there when the loop is a line, crossing it when spurious
  // (this field still turns by 90 degrees across the loop's disk, so that sheet then meets itself
  // there and stops for that reason: a layer_limit stop, no line stop).
  const TetLocator locator(mesh);
  const Vec3 at{(6 + kDx) / n, 0.2, 0.2};
  auto crossed = trace_sheet(mesh, field, g, locator, at, {1, 0, 0});
  auto stopped = trace_sheet(mesh, field, kept, locator, at, {1, 0, 0});
  ASSERT_TRUE(crossed.ok() && stopped.ok());
  for (const SheetStop& stop : crossed->stops) EXPECT_NE(stop.reason, SheetStop::Reason::singular_line) << stop.message;
  std::size_t loop_tets_crossed = 0;
  const auto tets = crossed->tets();
  for (TetId t : line.tets) loop_tets_crossed += std::binary_search(tets.begin(), tets.end(), t);
  EXPECT_GT(loop_tets_crossed, 0u);
  EXPECT_EQ(stopped->status, SheetStatus::stopped);
  ASSERT_FALSE(stopped->stops.empty());
  EXPECT_EQ(stopped->stops[0].reason, SheetStop::Reason::singular_line);
}

// Two singular points a tet apart joined by a one-tet line are one junction: one point holding the
// three tets, the link gone, the other line now ending at the merged point.
TEST(SingularityGraph, JunctionLinkMergesTheTwoPoints) {
  LinkedPoints f;
  ASSERT_TRUE(f.b.valid());
  EXPECT_EQ(merge_junction_links(f.mesh, f.graph), 1u);
  ASSERT_EQ(f.graph.points.size(), 1u);
  ASSERT_EQ(f.graph.lines.size(), 1u);
  std::vector<TetId> tets = {f.a, f.link, f.b};
  std::sort(tets.begin(), tets.end());
  EXPECT_EQ(f.graph.points[0].tets, tets);
  EXPECT_EQ(f.graph.points[0].lines, std::vector<std::uint32_t>{0});
  EXPECT_EQ(f.graph.lines[0].valence, 3);
  EXPECT_EQ(f.graph.lines[0].ends[0].kind, LineEnd::Kind::point);
  EXPECT_EQ(f.graph.lines[0].ends[0].point, 0u);
  Vec3 mean{};
  for (TetId t : tets) mean = mean + (1.0 / 3) * f.mesh.tet_centroid(t);
  EXPECT_LT(norm(f.graph.points[0].position - mean), 1e-12);
  EXPECT_LT(norm(f.graph.lines[0].ends[0].position - mean), 1e-12);
  for (TetId t : tets) {
    EXPECT_EQ(f.graph.tet_class[t.index()], TetSingularity::point);
    EXPECT_EQ(f.graph.tet_point[t.index()], 0u);
    EXPECT_EQ(f.graph.tet_line[t.index()], UINT32_MAX);
  }
  EXPECT_EQ(f.graph.tet_line[f.c.index()], 0u);
}

// Points farther apart than junction_link_edges edges, or a link longer than junction_link_tets, stay.
TEST(SingularityGraph, DistantPointsAreNotMerged) {
  LinkedPoints far;
  const std::uint32_t pb = far.graph.tet_point[far.b.index()];
  far.graph.points[pb].position = far.graph.points[pb].position + Vec3{1.0, 0, 0};  // 3 cells of 1/3
  EXPECT_EQ(merge_junction_links(far.mesh, far.graph), 0u);
  EXPECT_EQ(far.graph.points.size(), 2u);
  EXPECT_EQ(far.graph.lines.size(), 2u);
  LinkedPoints off;
  SingularityOptions options;
  options.junction_link_tets = 0;
  EXPECT_EQ(merge_junction_links(off.mesh, off.graph, options), 0u);
  EXPECT_EQ(off.graph.points.size(), 2u);
}

// The rounded cube's field has a junction of three valence-3 lines at each of its 8 corners; at 20k
// tets one corner's point tets came out as two points joined by a one-tet valence-0 line.
TEST(SingularityGraph, RoundedCubeHasEightThreeLineJunctions) {
  const std::filesystem::path path = DUALBLOCK_SHARED_DIR "/models/hexme/s12o_cube_rounded_1.stp";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  LoadOptions options;
  options.target_tets = 20000;
  auto model = load_model(path, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto generated = generate_frame_field(model->mesh, model->geometry);
  ASSERT_TRUE(generated.ok()) << generated.error().message;
  const SingularityGraph g = detect_singularities(model->mesh, generated->field);
  check_graph_invariants(model->mesh, g);
  EXPECT_EQ(g.points.size(), 8u);
  EXPECT_EQ(g.lines.size(), 12u);
  for (const SingularPoint& p : g.points) EXPECT_EQ(p.lines.size(), 3u);
  for (const SingularLine& l : g.lines) EXPECT_EQ(l.valence, 3);
  SingularityOptions unmerged;
  unmerged.junction_link_tets = 0;
  const SingularityGraph raw = detect_singularities(model->mesh, generated->field, unmerged);
  EXPECT_EQ(raw.points.size(), 9u);
  EXPECT_EQ(raw.lines.size(), 13u);
}

TEST(SingularityGraph, GeneratedTriangularPrismHasOneValence3Line) { expect_prism_line("s02o_prism.geo", 3); }
TEST(SingularityGraph, GeneratedPentagonalPrismHasOneValence5Line) { expect_prism_line("s03o_pentagon.geo", 5); }

}  // namespace
}  // namespace dualblock
