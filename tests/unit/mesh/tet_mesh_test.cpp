#include "dualblock/mesh/tet_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "dualblock/mesh/tet_shape.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::TetFixture;

// Structural invariants that must hold for every mesh build_tet_mesh returns.
void check_invariants(const TetMesh& m) {
  const std::size_t nv = m.num_vertices(), nt = m.num_tets(), ne = m.num_edges(), nb = m.num_boundary_faces();

  double volume = 0;
  std::size_t open_faces = 0;
  std::set<std::array<std::uint32_t, 3>> faces;
  for (std::uint32_t t = 0; t < nt; ++t) {
    const TetId tid(t);
    EXPECT_GT(m.tet_volume(tid), 0) << "tet " << t;
    volume += m.tet_volume(tid);
    for (int i = 0; i < 4; ++i) {
      auto fv = m.tet_face_vertices(tid, i);
      std::array<std::uint32_t, 3> key = {fv[0].value, fv[1].value, fv[2].value};
      std::sort(key.begin(), key.end());
      faces.insert(key);
      // Face i is opposite local vertex i.
      for (VertexId v : fv) EXPECT_NE(v, m.tet_vertex(tid, i));

      const TetId n = m.tet_neighbour(tid, i);
      const int nf = m.tet_neighbour_face(tid, i);
      if (!n.valid()) {
        ++open_faces;
        EXPECT_EQ(nf, -1);
        const BoundaryFaceId bf = m.boundary_face_of(tid, i);
        ASSERT_TRUE(bf.valid()) << "tet " << t << " face " << i;
        EXPECT_EQ(m.boundary_face_tet(bf), tid);
        EXPECT_EQ(m.boundary_face_local(bf), i);
        continue;
      }
      EXPECT_FALSE(m.boundary_face_of(tid, i).valid());
      ASSERT_LT(n.index(), nt);
      ASSERT_GE(nf, 0);
      ASSERT_LT(nf, 4);
      EXPECT_NE(n, tid);
      // Involution: my neighbour's neighbour through the reported face is me, through my face.
      EXPECT_EQ(m.tet_neighbour(n, nf), tid);
      EXPECT_EQ(m.tet_neighbour_face(n, nf), i);
      auto nfv = m.tet_face_vertices(n, nf);
      std::array<std::uint32_t, 3> nkey = {nfv[0].value, nfv[1].value, nfv[2].value};
      std::sort(nkey.begin(), nkey.end());
      EXPECT_EQ(nkey, key);
      // Opposite vertices lie on opposite sides of the shared face.
      EXPECT_NE(m.tet_vertex(n, nf), m.tet_vertex(tid, i));
    }
  }
  EXPECT_EQ(faces.size(), m.num_faces());
  EXPECT_EQ(open_faces, nb);
  EXPECT_NEAR(m.total_volume(), volume, 1e-12 * std::max(1.0, volume));

  // Boundary faces: outward, sorted by (tet, local), consistent with the tet's face.
  std::vector<std::uint8_t> on_boundary(nv, 0);
  for (std::uint32_t f = 0; f < nb; ++f) {
    const BoundaryFaceId bf(f);
    const TetId t = m.boundary_face_tet(bf);
    const int local = m.boundary_face_local(bf);
    EXPECT_EQ(m.boundary_face_vertices(bf), m.tet_face_vertices(t, local));
    EXPECT_EQ(m.boundary_face_of(t, local), bf);
    if (f > 0) {
      const BoundaryFaceId prev(f - 1);
      EXPECT_LT(std::make_pair(m.boundary_face_tet(prev).value, m.boundary_face_local(prev)),
                std::make_pair(t.value, local));
    }
    const auto v = m.boundary_face_vertices(bf);
    const Vec3 nrm = m.boundary_face_normal(bf);
    EXPECT_NEAR(norm(nrm), 1.0, 1e-12);
    const Vec3 opposite = m.point(m.tet_vertex(t, local));
    EXPECT_LT(dot(nrm, opposite - m.point(v[0])), 0) << "boundary face " << f << " points inward";
    EXPECT_NEAR(m.boundary_face_area(bf),
                0.5 * norm(cross(m.point(v[1]) - m.point(v[0]), m.point(v[2]) - m.point(v[0]))), 1e-15);
    for (VertexId x : v) on_boundary[x.index()] = 1;
  }
  for (std::uint32_t v = 0; v < nv; ++v) EXPECT_EQ(m.is_boundary_vertex(VertexId(v)), on_boundary[v] != 0);

  // Edges: lower id first, unique and in (lower, higher) order; edge <-> tet consistent.
  std::size_t edge_tet_entries = 0;
  for (std::uint32_t e = 0; e < ne; ++e) {
    const auto ev = m.edge_vertices(EdgeId(e));
    EXPECT_LT(ev[0], ev[1]);
    if (e > 0) {
      const auto pv = m.edge_vertices(EdgeId(e - 1));
      EXPECT_LT(std::make_pair(pv[0].value, pv[1].value), std::make_pair(ev[0].value, ev[1].value));
    }
    const auto tets = m.edge_tets(EdgeId(e));
    EXPECT_FALSE(tets.empty());
    EXPECT_TRUE(std::adjacent_find(tets.begin(), tets.end(), [](TetId a, TetId b) { return !(a < b); }) == tets.end());
    for (TetId t : tets) {
      int hits = 0;
      for (int j = 0; j < 6; ++j) hits += m.tet_edge(t, j) == EdgeId(e);
      EXPECT_EQ(hits, 1) << "edge " << e << " tet " << t.value;
    }
    edge_tet_entries += tets.size();
    EXPECT_EQ(m.find_edge(ev[0], ev[1]), EdgeId(e));
    EXPECT_EQ(m.find_edge(ev[1], ev[0]), EdgeId(e));
  }
  EXPECT_EQ(edge_tet_entries, 6 * nt);
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int j = 0; j < 6; ++j) {
      const EdgeId e = m.tet_edge(TetId(t), j);
      ASSERT_LT(e.index(), ne);
      const auto ev = m.edge_vertices(e);
      const VertexId a = m.tet_vertex(TetId(t), kLocalEdgeVertices[j][0]);
      const VertexId b = m.tet_vertex(TetId(t), kLocalEdgeVertices[j][1]);
      EXPECT_EQ(ev[0], std::min(a, b));
      EXPECT_EQ(ev[1], std::max(a, b));
      const auto tets = m.edge_tets(e);
      EXPECT_TRUE(std::binary_search(tets.begin(), tets.end(), TetId(t)));
    }

  // Vertex -> tets and vertex -> edges.
  std::size_t vt_entries = 0, ve_entries = 0;
  for (std::uint32_t v = 0; v < nv; ++v) {
    const auto tets = m.vertex_tets(VertexId(v));
    EXPECT_TRUE(std::adjacent_find(tets.begin(), tets.end(), [](TetId a, TetId b) { return !(a < b); }) == tets.end());
    for (TetId t : tets) {
      const auto tv = m.tet_vertices(t);
      EXPECT_NE(std::find(tv.begin(), tv.end(), VertexId(v)), tv.end());
    }
    vt_entries += tets.size();
    const auto edges = m.vertex_edges(VertexId(v));
    EXPECT_TRUE(std::adjacent_find(edges.begin(), edges.end(), [](EdgeId a, EdgeId b) { return !(a < b); }) ==
                edges.end());
    for (EdgeId e : edges) {
      const auto ev = m.edge_vertices(e);
      EXPECT_TRUE(ev[0] == VertexId(v) || ev[1] == VertexId(v));
    }
    ve_entries += edges.size();
  }
  EXPECT_EQ(vt_entries, 4 * nt);
  EXPECT_EQ(ve_entries, 2 * ne);
  for (std::uint32_t t = 0; t < nt; ++t)
    for (VertexId v : m.tet_vertices(TetId(t))) {
      const auto tets = m.vertex_tets(v);
      EXPECT_TRUE(std::binary_search(tets.begin(), tets.end(), TetId(t)));
    }
}

long euler(const TetMesh& m) {
  return long(m.num_vertices()) - long(m.num_edges()) + long(m.num_faces()) - long(m.num_tets());
}

struct Counts {
  std::size_t v, t, e, f, bf;
};

void expect_counts(const TetMesh& m, Counts c) {
  EXPECT_EQ(m.num_vertices(), c.v);
  EXPECT_EQ(m.num_tets(), c.t);
  EXPECT_EQ(m.num_edges(), c.e);
  EXPECT_EQ(m.num_faces(), c.f);
  EXPECT_EQ(m.num_boundary_faces(), c.bf);
}

TetMeshBuildResult build_ok(TetFixture f, TetMeshBuildOptions options = {}) {
  auto r = build_tet_mesh(std::move(f.points), std::move(f.tets), options);
  if (!r.ok()) throw std::runtime_error(r.error().message);
  return std::move(r).value();
}

std::string build_error(TetFixture f, TetMeshBuildOptions options = {}) {
  auto r = build_tet_mesh(std::move(f.points), std::move(f.tets), options);
  EXPECT_FALSE(r.ok());
  if (r.ok()) return {};
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  return r.error().message;
}

TEST(TetMesh, SingleTet) {
  auto r = build_ok(fixtures::single_tet());
  EXPECT_EQ(r.flipped_tets, 0u);
  EXPECT_EQ(r.unreferenced_vertices, 0u);
  EXPECT_TRUE(r.warnings.empty());
  const TetMesh& m = r.mesh;
  expect_counts(m, {4, 1, 6, 4, 4});
  EXPECT_EQ(euler(m), 1);
  check_invariants(m);
  EXPECT_NEAR(m.total_volume(), 1.0 / 6, 1e-15);
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(m.tet_neighbour(TetId(0), i).valid());
    EXPECT_EQ(m.tet_neighbour_face(TetId(0), i), -1);
    EXPECT_EQ(m.boundary_face_of(TetId(0), i), BoundaryFaceId(i));
    EXPECT_TRUE(m.is_boundary_vertex(VertexId(i)));
  }
  // Edge ids follow (lower, higher) order: 01 02 03 12 13 23, which is also kLocalEdgeVertices here.
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(m.tet_edge(TetId(0), j), EdgeId(j));
    EXPECT_EQ(m.edge_vertices(EdgeId(j))[0], VertexId(kLocalEdgeVertices[j][0]));
    EXPECT_EQ(m.edge_vertices(EdgeId(j))[1], VertexId(kLocalEdgeVertices[j][1]));
  }
  EXPECT_EQ(m.vertex_edges(VertexId(0)).size(), 3u);
  // Face 0 is the slanted face x+y+z=1: area sqrt(3)/2, normal (1,1,1)/sqrt(3).
  const BoundaryFaceId slanted(0);
  EXPECT_NEAR(m.boundary_face_area(slanted), std::sqrt(3.0) / 2, 1e-15);
  const Vec3 n = m.boundary_face_normal(slanted);
  for (double c : n) EXPECT_NEAR(c, 1 / std::sqrt(3.0), 1e-15);
  const Vec3 c = m.tet_centroid(TetId(0));
  for (double x : c) EXPECT_DOUBLE_EQ(x, 0.25);
  EXPECT_EQ(m.bounding_box(), (std::array<double, 6>{0, 0, 0, 1, 1, 1}));
}

TEST(TetMesh, InvertedTetIsFlipped) {
  auto r = build_ok(fixtures::inverted_tet());
  EXPECT_EQ(r.flipped_tets, 1u);
  const TetMesh& m = r.mesh;
  expect_counts(m, {4, 1, 6, 4, 4});
  check_invariants(m);
  // Local vertices 2 and 3 swapped back.
  EXPECT_EQ(m.tet_vertices(TetId(0)), (std::array<VertexId, 4>{VertexId(0), VertexId(1), VertexId(2), VertexId(3)}));
  EXPECT_NEAR(m.tet_volume(TetId(0)), 1.0 / 6, 1e-15);
}

TEST(TetMesh, Cube5Tets) {
  auto r = build_ok(fixtures::cube_5_tets());
  EXPECT_EQ(r.flipped_tets, 0u);
  const TetMesh& m = r.mesh;
  // 12 cube edges + 6 face diagonals; 4 corner tets x 3 boundary faces + 4 interior faces.
  expect_counts(m, {8, 5, 18, 16, 12});
  EXPECT_EQ(euler(m), 1);
  check_invariants(m);
  EXPECT_NEAR(m.total_volume(), 1.0, 1e-12);
  EXPECT_NEAR(m.tet_volume(TetId(0)), 1.0 / 3, 1e-15);
  // The central tet touches each corner tet, and has no boundary face.
  std::set<std::uint32_t> around;
  for (int i = 0; i < 4; ++i) around.insert(m.tet_neighbour(TetId(0), i).value);
  EXPECT_EQ(around, (std::set<std::uint32_t>{1, 2, 3, 4}));
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(m.boundary_face_of(TetId(0), i).valid());
  // Edge 0-3 is a face diagonal (corner tets 1, 2 and the centre); 0-7 is not an edge.
  auto e03 = m.find_edge(VertexId(0), VertexId(3));
  ASSERT_TRUE(e03.has_value());
  EXPECT_EQ(std::vector<TetId>(m.edge_tets(*e03).begin(), m.edge_tets(*e03).end()),
            (std::vector<TetId>{TetId(0), TetId(1), TetId(2)}));
  EXPECT_FALSE(m.find_edge(VertexId(0), VertexId(7)).has_value());
  EXPECT_FALSE(m.find_edge(VertexId(1), VertexId(2)).has_value());
  double area = 0;
  for (std::uint32_t f = 0; f < m.num_boundary_faces(); ++f) area += m.boundary_face_area(BoundaryFaceId(f));
  EXPECT_NEAR(area, 6.0, 1e-12);
}

TEST(TetMesh, Cube6Tets) {
  auto r = build_ok(fixtures::cube_6_tets());
  EXPECT_EQ(r.flipped_tets, 0u);
  const TetMesh& m = r.mesh;
  // 12 cube edges + 6 face diagonals + the main diagonal; 6 interior faces around the diagonal.
  expect_counts(m, {8, 6, 19, 18, 12});
  EXPECT_EQ(euler(m), 1);
  check_invariants(m);
  EXPECT_NEAR(m.total_volume(), 1.0, 1e-12);
  auto diagonal = m.find_edge(VertexId(7), VertexId(0));
  ASSERT_TRUE(diagonal.has_value());
  EXPECT_EQ(m.edge_tets(*diagonal).size(), 6u);
  EXPECT_EQ(m.vertex_tets(VertexId(0)).size(), 6u);
  EXPECT_EQ(m.vertex_tets(VertexId(1)).size(), 2u);
  // Every tet has two boundary faces and two interior ones.
  for (std::uint32_t t = 0; t < 6; ++t) {
    int boundary = 0;
    for (int i = 0; i < 4; ++i) boundary += !m.tet_neighbour(TetId(t), i).valid();
    EXPECT_EQ(boundary, 2);
  }
}

TEST(TetMesh, TwoTetsSharingAVertex) {
  auto r = build_ok(fixtures::two_tets_sharing_vertex());
  const TetMesh& m = r.mesh;
  expect_counts(m, {7, 2, 12, 8, 8});
  EXPECT_EQ(euler(m), 1);
  check_invariants(m);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(m.tet_neighbour(TetId(0), i).valid());
  EXPECT_EQ(m.vertex_tets(VertexId(0)).size(), 2u);
  EXPECT_EQ(m.vertex_edges(VertexId(0)).size(), 6u);
  EXPECT_NEAR(m.total_volume(), 1.0 / 3, 1e-15);
}

TEST(TetMesh, TwoTetsSharingAnEdge) {
  auto r = build_ok(fixtures::two_tets_sharing_edge());
  const TetMesh& m = r.mesh;
  expect_counts(m, {6, 2, 11, 8, 8});
  EXPECT_EQ(euler(m), 1);
  check_invariants(m);
  auto e01 = m.find_edge(VertexId(0), VertexId(1));
  ASSERT_TRUE(e01.has_value());
  EXPECT_EQ(m.edge_tets(*e01).size(), 2u);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(m.tet_neighbour(TetId(1), i).valid());
}

TEST(TetMesh, GridCube3) {
  const int n = 3;
  auto r = build_ok(fixtures::grid_cube(n));
  EXPECT_EQ(r.flipped_tets, 0u);
  const TetMesh& m = r.mesh;
  // Edges: 3n(n+1)^2 axis + 3n^2(n+1) face diagonals + n^3 body diagonals = 144 + 108 + 27.
  // Faces: (4 * 162 + 108) / 2.
  expect_counts(m, {64, 162, 279, 378, 108});
  EXPECT_EQ(euler(m), 1);
  check_invariants(m);
  EXPECT_NEAR(m.total_volume(), 1.0, 1e-12);
  std::size_t interior = 0;
  for (std::uint32_t v = 0; v < m.num_vertices(); ++v) interior += !m.is_boundary_vertex(VertexId(v));
  EXPECT_EQ(interior, 8u);  // (n-1)^3
  EXPECT_FALSE(m.is_boundary_vertex(VertexId(1 + 4 * (1 + 4 * 1))));
}

TEST(TetMesh, RotatedGridCube) {
  auto r = build_ok(fixtures::grid_cube(2, {1, 2, 3}, 0.7));
  EXPECT_EQ(r.flipped_tets, 0u);
  const TetMesh& m = r.mesh;
  expect_counts(m, {27, 48, 54 + 36 + 8, (4 * 48 + 48) / 2, 48});
  EXPECT_EQ(euler(m), 1);
  check_invariants(m);
  EXPECT_NEAR(m.total_volume(), 1.0, 1e-12);
  const auto box = m.bounding_box();
  EXPECT_GT(box[3] - box[0], 1.0);  // rotated out of the axis-aligned box
}

TEST(TetMesh, NegativeTetWithoutFixIsAnError) {
  TetMeshBuildOptions options;
  options.fix_orientation = false;
  auto f = fixtures::cube_6_tets();
  std::swap(f.tets[4][2], f.tets[4][3]);
  const std::string msg = build_error(f, options);
  EXPECT_NE(msg.find("tet 4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("negatively oriented"), std::string::npos) << msg;
}

TEST(TetMesh, FlipsOnlyNegativeTets) {
  auto f = fixtures::grid_cube(2);
  for (std::size_t t = 0; t < f.tets.size(); t += 3) std::swap(f.tets[t][2], f.tets[t][3]);
  auto r = build_ok(f);
  EXPECT_EQ(r.flipped_tets, 16u);
  check_invariants(r.mesh);
  EXPECT_NEAR(r.mesh.total_volume(), 1.0, 1e-12);
}

TEST(TetMesh, NonFiniteCoordinate) {
  auto f = fixtures::cube_5_tets();
  f.points[7] = {std::numeric_limits<double>::quiet_NaN(), 0, 1};
  std::string msg = build_error(f);
  EXPECT_NE(msg.find("point 7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nan"), std::string::npos) << msg;

  f = fixtures::cube_5_tets();
  f.points[3][2] = -std::numeric_limits<double>::infinity();
  msg = build_error(f);
  EXPECT_NE(msg.find("point 3 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("inf"), std::string::npos) << msg;
}

TEST(TetMesh, IndexOutOfRange) {
  auto f = fixtures::cube_5_tets();
  f.tets[3] = {3, 4, 5, 99};
  const std::string msg = build_error(f);
  EXPECT_NE(msg.find("tet 3 (vertices 3 4 5 99)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vertex index 99 is out of range"), std::string::npos) << msg;
  EXPECT_NE(msg.find("8 vertices"), std::string::npos) << msg;
}

TEST(TetMesh, RepeatedVertex) {
  auto f = fixtures::cube_6_tets();
  f.tets[2] = {0, 7, 2, 7};
  const std::string msg = build_error(f);
  EXPECT_NE(msg.find("tet 2 repeats vertex 7"), std::string::npos) << msg;
}

TEST(TetMesh, ZeroVolume) {
  auto f = fixtures::cube_6_tets();
  f.tets.push_back({0, 1, 2, 3});  // the z = 0 square
  const std::string msg = build_error(f);
  EXPECT_NE(msg.find("tet 6 has zero volume"), std::string::npos) << msg;

  EXPECT_NE(msg.find("relative to its edges"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at (0.5, 0.5, 0)"), std::string::npos) << msg;  // where it is

  // Nearly flat but above the relative tolerance: accepted.
  auto g = fixtures::single_tet();
  g.points[3] = {0.3, 0.3, 1e-9};
  EXPECT_TRUE(build_tet_mesh(g.points, g.tets).ok());
  // The tolerance is relative to the tet's edges: the same shape scaled down is still fine.
  for (Vec3& p : g.points) p = 1e-6 * p;
  EXPECT_TRUE(build_tet_mesh(g.points, g.tets).ok());
  TetMeshBuildOptions strict;
  strict.flat_shape = 1e-6;
  const std::string strict_msg = build_error(g, strict);
  EXPECT_NE(strict_msg.find("tet 0 has zero volume"), std::string::npos) << strict_msg;
}

// A small well-shaped tet of a big part is not flat (an absolute threshold on the part's size
// rejected a 7e-7 volume tet of a part 300 across), and a flat one of a tiny part is.
TEST(TetMesh, FlatnessIsRelativeToTheTetNotThePart) {
  auto f = fixtures::single_tet();
  for (Vec3& p : f.points) p = 0.01 * p;  // volume ~1.7e-7
  f.points.push_back({300, 300, 300});    // unreferenced: the bounding box is 300 across
  auto built = build_tet_mesh(f.points, f.tets);
  ASSERT_TRUE(built.ok()) << built.error().message;
  EXPECT_EQ(built->unreferenced_vertices, 1u);

  auto g = fixtures::single_tet();
  for (Vec3& p : g.points) p = 1e-9 * p;
  g.points[3] = {0.3e-9, 0.3e-9, 1e-30};  // flat at any scale
  EXPECT_NE(build_error(g).find("tet 0 has zero volume"), std::string::npos);
}

TEST(TetShape, RegularIsOneFlatIsZeroAndScaleFree) {
  const Vec3 a{1, 1, 1}, b{1, -1, -1}, c{-1, 1, -1}, d{-1, -1, 1};
  EXPECT_NEAR(tet_shape(a, b, c, d), 1.0, 1e-12);
  EXPECT_NEAR(tet_shape(1e-5 * a, 1e-5 * b, 1e-5 * c, 1e-5 * d), 1.0, 1e-12);
  EXPECT_EQ(tet_shape(a, a, a, a), 0.0);
  EXPECT_NEAR(tet_shape({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}), 0.0, 1e-15);
  const std::vector<Vec3> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}};
  const auto s = summarise_tet_shapes(points, {{0, 1, 2, 3}, {0, 1, 2, 4}});
  EXPECT_EQ(s.flat_count, 1u);
  ASSERT_EQ(s.flat.size(), 1u);
  EXPECT_EQ(s.flat[0], 1u);
  EXPECT_EQ(s.min_shape_tet, 1u);
  EXPECT_EQ(s.slivers, 1u);
}

TEST(TetMesh, DuplicateTet) {
  auto f = fixtures::cube_5_tets();
  f.tets.push_back({7, 3, 5, 6});
  std::string msg = build_error(f);
  EXPECT_NE(msg.find("tet 5 duplicates tet 4"), std::string::npos) << msg;

  // The same vertices in another (even inverted) order are still a duplicate.
  f = fixtures::cube_5_tets();
  f.tets.insert(f.tets.begin(), {5, 3, 6, 0});
  msg = build_error(f);
  EXPECT_NE(msg.find("tet 1 duplicates tet 0"), std::string::npos) << msg;

  // Three copies: a duplicate is reported ahead of the face shared by three tets.
  f = fixtures::single_tet();
  f.tets = {{0, 1, 2, 3}, {0, 1, 2, 3}, {0, 1, 2, 3}};
  msg = build_error(f);
  EXPECT_NE(msg.find("duplicates tet"), std::string::npos) << msg;
}

TEST(TetMesh, FaceSharedByThreeTets) {
  auto f = fixtures::single_tet();
  f.points.push_back({1, 1, 1});
  f.points.push_back({2, 2, 2});
  f.tets.push_back({1, 2, 3, 4});
  f.tets.push_back({1, 2, 3, 5});
  const std::string msg = build_error(f);
  EXPECT_NE(msg.find("face (1, 2, 3) is shared by 3 tets (0, 1, 2)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not manifold"), std::string::npos) << msg;
}

TEST(TetMesh, NoTets) {
  const std::string msg = build_error({fixtures::unit_cube_corners(), {}});
  EXPECT_NE(msg.find("no tets"), std::string::npos) << msg;
}

TEST(TetMesh, ChecksComeInOrder) {
  // Both a bad point and a bad index: the point is reported.
  auto f = fixtures::cube_5_tets();
  f.points[2][0] = std::numeric_limits<double>::infinity();
  f.tets[1] = {0, 1, 2, 42};
  EXPECT_NE(build_error(f).find("point 2"), std::string::npos);
  // A bad index in a later tet wins over a repeated vertex in an earlier one.
  f = fixtures::cube_5_tets();
  f.tets[0] = {0, 0, 3, 5};
  f.tets[4] = {0, 1, 2, 42};
  EXPECT_NE(build_error(f).find("tet 4"), std::string::npos);
  // A repeated vertex wins over a zero-volume tet.
  f = fixtures::cube_6_tets();
  f.tets[0] = {0, 1, 2, 3};
  f.tets[5] = {0, 4, 4, 6};
  EXPECT_NE(build_error(f).find("tet 5 repeats"), std::string::npos);
}

TEST(TetMesh, UnreferencedVertex) {
  auto f = fixtures::single_tet();
  f.points.push_back({5, 5, 5});
  auto r = build_ok(f);
  EXPECT_EQ(r.unreferenced_vertices, 1u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("vertex 4"), std::string::npos) << r.warnings[0];
  const TetMesh& m = r.mesh;
  expect_counts(m, {5, 1, 6, 4, 4});
  check_invariants(m);
  EXPECT_TRUE(m.vertex_tets(VertexId(4)).empty());
  EXPECT_TRUE(m.vertex_edges(VertexId(4)).empty());
  EXPECT_FALSE(m.is_boundary_vertex(VertexId(4)));
  EXPECT_FALSE(m.find_edge(VertexId(4), VertexId(0)).has_value());
  EXPECT_EQ(m.bounding_box()[3], 5.0);
}

TEST(TetMesh, MakeMeshHelper) {
  const TetMesh m = fixtures::make_mesh(fixtures::cube_6_tets());
  EXPECT_EQ(m.num_tets(), 6u);
  EXPECT_THROW(fixtures::make_mesh(fixtures::unit_cube_corners(), {}), std::runtime_error);
}

TEST(TetMesh, Deterministic) {
  // Building twice gives identical ids.
  const TetMesh a = fixtures::make_mesh(fixtures::grid_cube(4));
  const TetMesh b = fixtures::make_mesh(fixtures::grid_cube(4));
  ASSERT_EQ(a.num_edges(), b.num_edges());
  for (std::uint32_t e = 0; e < a.num_edges(); ++e) EXPECT_EQ(a.edge_vertices(EdgeId(e)), b.edge_vertices(EdgeId(e)));
  for (std::uint32_t t = 0; t < a.num_tets(); ++t)
    for (int i = 0; i < 4; ++i) EXPECT_EQ(a.tet_neighbour(TetId(t), i), b.tet_neighbour(TetId(t), i));
}

// About 1M tets; run with --gtest_also_run_disabled_tests to time the build.
TEST(TetMesh, DISABLED_BuildsAMillionTets) {
  auto f = fixtures::grid_cube(55);
  const auto start = std::chrono::steady_clock::now();
  auto r = build_tet_mesh(std::move(f.points), std::move(f.tets));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->mesh.num_tets(), 6u * 55 * 55 * 55);
  EXPECT_EQ(euler(r->mesh), 1);
  EXPECT_LT(seconds, 2.0);
}

}  // namespace
}  // namespace dualblock
