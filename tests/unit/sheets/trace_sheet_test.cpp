#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include <tbb/global_control.h>

#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/sheets/sheet_engine.h"
#include "sheet_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using sheet_testing::constant_field;
using sheet_testing::empty_graph;
using sheet_testing::plane_tets;
using Quat = Eigen::Quaterniond;

Quat axis_angle(double angle, Vec3 axis) {
  const Vec3 u = normalized(axis);
  return Quat(Eigen::AngleAxisd(angle, Eigen::Vector3d(u[0], u[1], u[2])));
}
Vec3 column(const Quat& q, int k) {
  const Eigen::Vector3d c = q.toRotationMatrix().col(k);
  return {c.x(), c.y(), c.z()};
}

// Boundary faces containing each mesh edge: an open surface edge must lie in one of them.
bool segment_on_boundary(const TetMesh& mesh, EdgeId a, EdgeId b) {
  auto on_face = [&](BoundaryFaceId f, EdgeId e) {
    const auto fv = mesh.boundary_face_vertices(f);
    const auto ev = mesh.edge_vertices(e);
    int hits = 0;
    for (VertexId v : fv) hits += (v == ev[0]) + (v == ev[1]);
    return hits == 2;
  };
  const auto ev = mesh.edge_vertices(a);
  for (VertexId end : ev) {
    for (TetId t : mesh.vertex_tets(end)) {
      for (int f = 0; f < 4; ++f) {
        const BoundaryFaceId bf = mesh.boundary_face_of(t, f);
        if (bf.valid() && on_face(bf, a) && on_face(bf, b)) return true;
      }
    }
  }
  return false;
}

// Every surface edge is shared by exactly two triangles with opposite directions, except the edges
// lying in a boundary face of the mesh (or next to an excluded tet set, when given).
void expect_watertight(const TetMesh& mesh, const DualSheet& s) {
  const auto edges = sheet_testing::surface_edges(s);
  EXPECT_EQ(edges.overused, 0u);
  EXPECT_EQ(edges.misoriented, 0u);
  std::size_t interior_open = 0;
  for (const auto& e : edges.open)
    if (!segment_on_boundary(mesh, s.cuts[e[0]].edge, s.cuts[e[1]].edge)) ++interior_open;
  EXPECT_EQ(interior_open, 0u);
}

void expect_planar(const DualSheet& s, const Vec3& c, const Vec3& n, double tol = 1e-9) {
  double worst = 0;
  for (const EdgeCut& cut : s.cuts) {
    worst = std::max(worst, std::abs(dot(n, cut.point - c)));
    EXPECT_GT(cut.t, 0.0);
    EXPECT_LT(cut.t, 1.0);
  }
  EXPECT_LE(worst, tol);
}

void expect_oriented(const DualSheet& s) {
  // Each triangle turns along the normal of its piece (degenerate slivers excepted).
  std::size_t bad = 0;
  for (const auto& t : s.surface_triangles) {
    const Vec3 a = s.surface_points[t[0]], b = s.surface_points[t[1]], c = s.surface_points[t[2]];
    const Vec3 nt = cross(b - a, c - a);
    const Vec3 nc = s.cuts[t[0]].normal + s.cuts[t[1]].normal + s.cuts[t[2]].normal;
    if (norm(nt) > 1e-12 && dot(nt, nc) <= 0) ++bad;
  }
  EXPECT_EQ(bad, 0u);
}

TEST(TraceSheet, ConstantFieldAxisAlignedIsTheExactPlane) {
  const TetMesh mesh = make_mesh(grid_cube(6));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  for (std::uint32_t start : {0u, 517u, 700u, 1295u}) {
    for (const Vec3& dir : {Vec3{1, 0.2, -0.1}, Vec3{0.1, -0.9, 0.3}, Vec3{0, 0.3, -1}}) {
      auto r = trace_sheet(mesh, field, sing, TetId(start), dir);
      ASSERT_TRUE(r.ok()) << r.error().message;
      const DualSheet& s = *r;
      const Vec3 c = mesh.tet_centroid(TetId(start));
      const Vec3 n = s.start_normal;
      EXPECT_NEAR(std::max({std::abs(n[0]), std::abs(n[1]), std::abs(n[2])}), 1.0, 1e-12);
      EXPECT_GT(dot(n, dir), 0);
      EXPECT_EQ(s.status, SheetStatus::closed);
      EXPECT_TRUE(s.stops.empty());
      EXPECT_EQ(s.self_intersections, 0u);
      expect_planar(s, c, n);
      EXPECT_EQ(s.tets(), plane_tets(mesh, c, n)) << "start " << start;
      EXPECT_EQ(s.tets().size(), s.pieces.size());
      for (const SheetTetPiece& p : s.pieces) {
        EXPECT_NEAR(dot(p.normal, n), 1.0, 1e-12);
        EXPECT_TRUE(p.num_cuts == 3 || p.num_cuts == 4);
      }
      expect_watertight(mesh, s);
      expect_oriented(s);
      EXPECT_EQ(s.surface_points.size(), s.cuts.size());
    }
  }
}

TEST(TraceSheet, ConstantFieldRotatedIsTheExactPlane) {
  const TetMesh mesh = make_mesh(grid_cube(7, {1, 2, 3}, 0.7));
  const Quat q = axis_angle(0.5, {0.3, -0.5, 0.8});
  const FrameField field = constant_field(mesh, q);
  const SingularityGraph sing = empty_graph(mesh);
  for (std::uint32_t start : {3u, 1000u, 1029u, 2011u}) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 dir = column(q, k) + Vec3{0.1, -0.05, 0.08};
      auto r = trace_sheet(mesh, field, sing, TetId(start), dir);
      ASSERT_TRUE(r.ok()) << r.error().message;
      const DualSheet& s = *r;
      const Vec3 c = mesh.tet_centroid(TetId(start));
      EXPECT_NEAR(dot(s.start_normal, column(q, k)), 1.0, 1e-12);
      EXPECT_EQ(s.status, SheetStatus::closed);
      expect_planar(s, c, s.start_normal);
      EXPECT_EQ(s.tets(), plane_tets(mesh, c, s.start_normal));
      expect_watertight(mesh, s);
      expect_oriented(s);
    }
  }
}

TEST(TraceSheet, PlaneThroughMeshVerticesIsPerturbedConsistently) {
  const TetMesh mesh = make_mesh(grid_cube(4));  // vertices at multiples of 0.25: x = 0.5 is a grid plane
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  const TetLocator locator(mesh);
  for (const Vec3& p : {Vec3{0.5, 0.25, 0.61}, Vec3{0.5, 0.5, 0.5}, Vec3{0.25, 0.75, 0.75}}) {
    for (const Vec3& dir : {Vec3{1, 0, 0}, Vec3{0, -1, 0}}) {
      auto r = trace_sheet(mesh, field, sing, locator, p, dir);
      ASSERT_TRUE(r.ok()) << r.error().message;
      const DualSheet& s = *r;
      EXPECT_EQ(s.status, SheetStatus::closed);
      EXPECT_GT(s.snapped_cuts, 0u);
      // Cuts strictly inside their edges, within the perturbation of the plane.
      expect_planar(s, p, s.start_normal, 1e-9);
      const auto tets = s.tets();
      const bool plus = tets == plane_tets(mesh, p, s.start_normal, +1);
      const bool minus = tets == plane_tets(mesh, p, s.start_normal, -1);
      EXPECT_TRUE(plus || minus);
      expect_watertight(mesh, s);
      expect_oriented(s);
    }
  }
}

TEST(TraceSheet, SingularPointStopsItsFrontOnly) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const FrameField field = constant_field(mesh, Quat::Identity());
  SingularityGraph sing = empty_graph(mesh);
  // Cells (3..4)^3 hold a singular point.
  std::set<std::uint32_t> block;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    const std::uint32_t cell = t / 6, i = cell % n, j = (cell / n) % n, k = cell / (n * n);
    if (i >= 3 && i <= 4 && j >= 3 && j <= 4 && k >= 3 && k <= 4) {
      block.insert(t);
      sing.tet_class[t] = TetSingularity::point;
      sing.tet_point[t] = 0;
    }
  }
  SingularPoint point;
  point.position = {0.5, 0.5, 0.5};
  for (std::uint32_t t : block) point.tets.push_back(TetId(t));
  sing.points.push_back(point);
  // Start in cell (4, 1, 1): its tet 2 has centroid x = 4.5 h, a plane through the block.
  const TetId start((4 + n * (1 + n * 1)) * 6 + 2);
  auto r = trace_sheet(mesh, field, sing, start, {1, 0, 0});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DualSheet& s = *r;
  EXPECT_EQ(s.status, SheetStatus::stopped);
  ASSERT_EQ(s.stops.size(), 1u);
  EXPECT_EQ(s.stops[0].reason, SheetStop::Reason::singular_point);
  EXPECT_EQ(s.stops[0].singular_entity, 0u);
  EXPECT_TRUE(block.count(s.stops[0].tet.value));
  EXPECT_NE(s.stops[0].message.find("singular point 0"), std::string::npos) << s.stops[0].message;
  const Vec3 c = mesh.tet_centroid(start);
  std::vector<TetId> expected;
  for (TetId t : plane_tets(mesh, c, {1, 0, 0}))
    if (!block.count(t.value)) expected.push_back(t);
  EXPECT_EQ(s.tets(), expected);
  expect_planar(s, c, {1, 0, 0});
}

SingularityGraph column_line(const TetMesh& mesh, int n, int ci, int cj) {
  SingularityGraph sing = empty_graph(mesh);
  SingularLine line;
  line.direction = {0, 0, 1};
  line.valence = 3;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    const std::uint32_t cell = t / 6, i = cell % n, j = (cell / n) % n;
    if (static_cast<int>(i) == ci && static_cast<int>(j) == cj) {
      sing.tet_class[t] = TetSingularity::line;
      sing.tet_line[t] = 0;
      line.tets.push_back(TetId(t));
    }
  }
  sing.lines.push_back(line);
  return sing;
}

TEST(TraceSheet, SingularLineIsCrossedAlongItsDirection) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = column_line(mesh, n, 3, 3);
  const TetId start((1 + n * (1 + n * 4)) * 6 + 0);  // cell (1, 1, 4)
  auto r = trace_sheet(mesh, field, sing, start, {0.1, 0, 1});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DualSheet& s = *r;
  EXPECT_EQ(s.status, SheetStatus::closed);
  EXPECT_TRUE(s.stops.empty());
  const Vec3 c = mesh.tet_centroid(start);
  EXPECT_EQ(s.tets(), plane_tets(mesh, c, {0, 0, 1}));
  expect_planar(s, c, {0, 0, 1});
  expect_watertight(mesh, s);
  std::size_t line_tets = 0;
  for (TetId t : s.tets()) line_tets += sing.tet_class[t.index()] == TetSingularity::line;
  EXPECT_GT(line_tets, 0u);
}

TEST(TraceSheet, SingularLineStopsASheetAlongIt) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = column_line(mesh, n, 3, 3);
  const TetId start((3 + n * (0 + n * 0)) * 6 + 2);  // cell (3, 0, 0): x = 3.5 h, through the column
  auto r = trace_sheet(mesh, field, sing, start, {1, 0, 0});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DualSheet& s = *r;
  EXPECT_EQ(s.status, SheetStatus::stopped);
  ASSERT_EQ(s.stops.size(), 1u);
  EXPECT_EQ(s.stops[0].reason, SheetStop::Reason::singular_line);
  EXPECT_EQ(s.stops[0].singular_entity, 0u);
  EXPECT_GT(s.stops[0].tets, 1u);
  const Vec3 c = mesh.tet_centroid(start);
  // The near half of the plane (cells j < 3) is covered; no line tet is.
  const double h = 1.0 / n;
  std::size_t covered = 0, near_half = 0;
  const auto tets = s.tets();
  for (TetId t : plane_tets(mesh, c, {1, 0, 0})) {
    if (mesh.tet_centroid(t)[1] < 3 * h) {
      ++near_half;
      covered += std::binary_search(tets.begin(), tets.end(), t);
    }
  }
  EXPECT_EQ(covered, near_half);
  for (TetId t : tets) EXPECT_EQ(sing.tet_class[t.index()], TetSingularity::regular);
  expect_planar(s, c, {1, 0, 0});
}

bool same_sheet(const DualSheet& a, const DualSheet& b) {
  if (a.pieces.size() != b.pieces.size() || a.cuts.size() != b.cuts.size() || a.stops.size() != b.stops.size())
    return false;
  for (std::size_t i = 0; i < a.pieces.size(); ++i) {
    const auto &p = a.pieces[i], &q = b.pieces[i];
    if (p.tet != q.tet || p.piece != q.piece || p.normal != q.normal || p.wave != q.wave || p.layer != q.layer ||
        p.cuts != q.cuts)
      return false;
  }
  for (std::size_t i = 0; i < a.cuts.size(); ++i) {
    const auto &p = a.cuts[i], &q = b.cuts[i];
    if (p.edge != q.edge || p.piece != q.piece || p.t != q.t || p.point != q.point || p.normal != q.normal) return false;
  }
  for (std::size_t i = 0; i < a.stops.size(); ++i)
    if (a.stops[i].tet != b.stops[i].tet || a.stops[i].message != b.stops[i].message) return false;
  return a.surface_points == b.surface_points && a.surface_triangles == b.surface_triangles && a.status == b.status;
}

// A smooth field turning about z with x and y: sheets with normal x are curved.
FrameField twisted_field(const TetMesh& mesh, double rate) {
  FrameField f;
  f.source = "test";
  for (const Vec3& p : mesh.points()) {
    const Quat q = axis_angle(rate * (p[0] + 0.5 * p[1]), {0, 0, 1});
    f.rotations.push_back(q);
    f.sh.push_back(sh_of_rotation(q.toRotationMatrix()));
  }
  return f;
}

TEST(TraceSheet, DeterministicAcrossRunsAndThreadCounts) {
  const TetMesh mesh = make_mesh(grid_cube(8, {1, 1, 0}, 0.3));
  const FrameField field = twisted_field(mesh, 0.8);
  const SingularityGraph sing = empty_graph(mesh);
  const TetId start(1500);
  auto run = [&] {
    auto r = trace_sheet(mesh, field, sing, start, {1, 0.1, 0});
    EXPECT_TRUE(r.ok());
    return std::move(r).value();
  };
  const DualSheet a = run();
  const DualSheet b = run();
  EXPECT_TRUE(same_sheet(a, b));
  DualSheet one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = run();
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = run();
  }
  EXPECT_TRUE(same_sheet(a, one));
  EXPECT_TRUE(same_sheet(a, two));
  EXPECT_GT(a.pieces.size(), 100u);
}

TEST(TraceSheet, FollowsATwistedField) {
  const TetMesh mesh = make_mesh(grid_cube(10));
  const double rate = 0.6;
  const FrameField field = twisted_field(mesh, rate);
  const SingularityGraph sing = empty_graph(mesh);
  const TetId start(3000);
  // Normal z: the z axis is the same everywhere, the sheet is the plane z = c.
  {
    auto r = trace_sheet(mesh, field, sing, start, {0, 0, 1});
    ASSERT_TRUE(r.ok());
    const Vec3 c = mesh.tet_centroid(start);
    EXPECT_EQ(r->status, SheetStatus::closed);
    expect_planar(*r, c, {0, 0, 1}, 1e-9);
    EXPECT_EQ(r->tets(), plane_tets(mesh, c, {0, 0, 1}));
    expect_watertight(mesh, *r);
  }
  // Normal x: a curved sheet whose normal at each cut is the frame's matching axis, and whose
  // triangles are orthogonal to the field within a few degrees.
  {
    auto r = trace_sheet(mesh, field, sing, start, {1, 0, 0});
    ASSERT_TRUE(r.ok());
    const DualSheet& s = *r;
    EXPECT_EQ(s.status, SheetStatus::closed);
    expect_watertight(mesh, s);
    expect_oriented(s);
    for (const EdgeCut& c : s.cuts) {
      const double angle = rate * (c.point[0] + 0.5 * c.point[1]);
      const Vec3 expected{std::cos(angle), std::sin(angle), 0};
      EXPECT_GT(std::abs(dot(c.normal, expected)), std::cos(0.01));  // quaternion blend vs exact angle
    }
    double worst = 0;
    for (const auto& t : s.surface_triangles) {
      const Vec3 a = s.surface_points[t[0]], b = s.surface_points[t[1]], cc = s.surface_points[t[2]];
      const Vec3 nt = cross(b - a, cc - a);
      if (norm(nt) < 1e-8) continue;
      const Vec3 nf = normalized(s.cuts[t[0]].normal + s.cuts[t[1]].normal + s.cuts[t[2]].normal);
      worst = std::max(worst, std::acos(std::min(1.0, std::abs(dot(normalized(nt), nf)))));
    }
    EXPECT_LT(worst * 180 / std::numbers::pi, 5.0);
  }
}

TEST(TraceSheet, WaveLimitStopsTheSheet) {
  const TetMesh mesh = make_mesh(grid_cube(8));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  SheetOptions options;
  options.max_waves = 3;
  auto r = trace_sheet(mesh, field, sing, TetId(1500), {1, 0, 0}, options);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, SheetStatus::stopped);
  ASSERT_EQ(r->stops.size(), 1u);
  EXPECT_EQ(r->stops[0].reason, SheetStop::Reason::wave_limit);
  EXPECT_STREQ(to_string(r->stops[0].reason), "wave_limit");
  for (const SheetTetPiece& p : r->pieces) EXPECT_LE(p.wave, 3u);
  EXPECT_LT(r->pieces.size(), plane_tets(mesh, mesh.tet_centroid(TetId(1500)), {1, 0, 0}).size());
}

TEST(TraceSheet, PiecesAndCutsAreConsistent) {
  const TetMesh mesh = make_mesh(grid_cube(6, {0, 1, 1}, 0.4));
  const FrameField field = twisted_field(mesh, 0.7);
  const SingularityGraph sing = empty_graph(mesh);
  auto r = trace_sheet(mesh, field, sing, TetId(600), {0.3, 1, 0.2});
  ASSERT_TRUE(r.ok());
  const DualSheet& s = *r;
  EXPECT_EQ(s.status, SheetStatus::closed);
  // Pieces sorted by (tet, piece), cuts by (edge, piece); each piece lists 3 or 4 cuts on its own edges;
  // every tet around a cut edge holds a piece (the sheet is closed).
  for (std::size_t i = 1; i < s.pieces.size(); ++i)
    EXPECT_TRUE(s.pieces[i - 1].tet < s.pieces[i].tet ||
                (s.pieces[i - 1].tet == s.pieces[i].tet && s.pieces[i - 1].piece < s.pieces[i].piece));
  for (std::size_t i = 1; i < s.cuts.size(); ++i)
    EXPECT_TRUE(s.cuts[i - 1].edge < s.cuts[i].edge ||
                (s.cuts[i - 1].edge == s.cuts[i].edge && s.cuts[i - 1].piece < s.cuts[i].piece));
  std::vector<int> uses(s.cuts.size(), 0);
  for (const SheetTetPiece& p : s.pieces) {
    ASSERT_TRUE(p.num_cuts == 3 || p.num_cuts == 4);
    for (int k = 0; k < p.num_cuts; ++k) {
      const EdgeId e = s.cuts[p.cuts[k]].edge;
      bool own = false;
      for (int le = 0; le < 6; ++le) own = own || mesh.tet_edge(p.tet, le) == e;
      EXPECT_TRUE(own);
      ++uses[p.cuts[k]];
    }
    EXPECT_NEAR(norm(p.normal), 1.0, 1e-12);
  }
  const auto tets = s.tets();
  for (std::size_t i = 0; i < s.cuts.size(); ++i) {
    EXPECT_EQ(uses[i], static_cast<int>(mesh.edge_tets(s.cuts[i].edge).size()));
    for (TetId t : mesh.edge_tets(s.cuts[i].edge)) EXPECT_TRUE(std::binary_search(tets.begin(), tets.end(), t));
    const auto ev = mesh.edge_vertices(s.cuts[i].edge);
    EXPECT_LT(norm(s.cuts[i].point - ((1 - s.cuts[i].t) * mesh.point(ev[0]) + s.cuts[i].t * mesh.point(ev[1]))), 1e-12);
  }
  expect_watertight(mesh, s);
}

TEST(TraceSheet, SingularStartIsAnErrorNamingTheNearestRegularTet) {
  const int n = 6;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = column_line(mesh, n, 2, 2);
  const TetId start = sing.lines[0].tets[7];
  auto r = trace_sheet(mesh, field, sing, start, {1, 0, 0});
  ASSERT_FALSE(r.ok());
  const TetId nearest = nearest_regular_tet(mesh, sing, start);
  ASSERT_TRUE(nearest.valid());
  EXPECT_EQ(sing.tet_class[nearest.index()], TetSingularity::regular);
  // No regular tet has a closer centroid.
  const Vec3 c = mesh.tet_centroid(start);
  const double d = norm(mesh.tet_centroid(nearest) - c);
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t)
    if (sing.tet_class[t] == TetSingularity::regular) EXPECT_GE(norm(mesh.tet_centroid(TetId(t)) - c), d - 1e-12);
  EXPECT_NE(r.error().message.find("tet " + std::to_string(nearest.value)), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("singular line"), std::string::npos);
  // Zero direction and a missing tet are errors too.
  EXPECT_FALSE(trace_sheet(mesh, field, sing, nearest, {0, 0, 0}).ok());
  EXPECT_FALSE(trace_sheet(mesh, field, sing, TetId(static_cast<std::uint32_t>(mesh.num_tets())), {1, 0, 0}).ok());
}

}  // namespace
}  // namespace dualblock
