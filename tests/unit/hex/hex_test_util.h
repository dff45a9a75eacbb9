#pragma once
// Block structures for the hex stage: exact planar sheets on (rotated) grid cubes, and the
// committed journals run through a Session. Checks shared by the hex tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/hex/generate_hex_mesh.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/session/session.h"
#include "support/plane_sheets.h"

namespace dualblock::testing {

// A grid cube (rotated by `angle` about `axis` through its centre) cut by planar sheets at the
// given offsets along its three (rotated) axes, and its blocks.
struct PlaneBlocks {
  Cube cube;
  Vec3 axis{0, 0, 1};
  double angle = 0;
  std::unique_ptr<BoundaryProjector> projector;
  BlockStructure blocks;

  Vec3 rotate(const Vec3& p, bool as_point) const {
    if (angle == 0) return p;
    const Vec3 u = normalized(axis);
    const Vec3 c = as_point ? Vec3{0.5, 0.5, 0.5} : Vec3{0, 0, 0};
    const Vec3 r = p - c;
    const double cs = std::cos(angle), sn = std::sin(angle);
    return c + cs * r + sn * cross(u, r) + ((1 - cs) * dot(u, r)) * u;
  }
};

// warp, when given, moves every mesh point after the rotation (it must keep tets positive).
inline std::unique_ptr<PlaneBlocks> plane_blocks(int n, const std::array<std::vector<double>, 3>& offsets,
                                                 Vec3 axis = {0, 0, 1}, double angle = 0,
                                                 const std::function<Vec3(const Vec3&)>& warp = {}) {
  auto out = std::make_unique<PlaneBlocks>();
  out->axis = axis;
  out->angle = angle;
  Cube& c = out->cube;
  fixtures::TetFixture grid = fixtures::grid_cube(n, axis, angle);
  if (warp)
    for (Vec3& p : grid.points) p = warp(p);
  c.mesh = fixtures::make_mesh(std::move(grid));
  auto geometry = build_topology_from_face_labels(c.mesh, detect_surface_labels(c.mesh));
  EXPECT_TRUE(geometry.ok());
  if (geometry.ok()) c.geometry = std::move(*geometry);
  c.singularities.tet_class.assign(c.mesh.num_tets(), TetSingularity::regular);
  c.singularities.singular_faces.assign(c.mesh.num_tets(), 0);
  c.singularities.tet_line.assign(c.mesh.num_tets(), UINT32_MAX);
  c.singularities.tet_point.assign(c.mesh.num_tets(), UINT32_MAX);
  Planes planes;
  for (int a = 0; a < 3; ++a)
    for (double x : offsets[a]) {
      Vec3 origin{0, 0, 0}, normal{0, 0, 0};
      origin[a] = x;
      normal[a] = 1;
      planes.sheets.push_back(plane_sheet(c.mesh, out->rotate(origin, true), out->rotate(normal, false)));
    }
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(c.mesh, c.geometry, c.singularities, refs);
  out->projector = std::make_unique<BoundaryProjector>(c.mesh, c.geometry);
  auto blocks = extract_blocks(c.mesh, c.geometry, *out->projector, refs, dual);
  EXPECT_TRUE(blocks.ok()) << (blocks.ok() ? "" : blocks.error().message);
  if (blocks.ok()) out->blocks = std::move(*blocks);
  return out;
}

// A journal of tests/e2e run through a Session, with a projector on its model.
struct JournalBlocks {
  Session session;
  std::unique_ptr<BoundaryProjector> projector;
  const Model& model() const { return *session.model(); }
  const BlockStructure& blocks() const { return session.blocks()->blocks; }
};

inline std::unique_ptr<JournalBlocks> journal_blocks(const std::string& name) {
  auto out = std::make_unique<JournalBlocks>();
  const auto path = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e" / name;
  const JournalRunResult result = run_journal(out->session, path);
  EXPECT_TRUE(result.status.ok()) << (result.status.ok() ? "" : result.status.error().message);
  if (!result.status.ok() || out->session.blocks() == nullptr) return nullptr;
  out->projector = std::make_unique<BoundaryProjector>(out->session.model()->mesh, out->session.model()->geometry);
  return out;
}

// The journals, run once per test process (shared by every test file).
inline const JournalBlocks& cube_8_blocks() {
  static const std::unique_ptr<JournalBlocks> j = journal_blocks("cube_6_sheets.jsonl");
  if (!j) throw std::runtime_error("cube_6_sheets.jsonl did not give blocks");
  return *j;
}
inline const JournalBlocks& l_block() {
  static const std::unique_ptr<JournalBlocks> j = journal_blocks("l_block_5_sheets.jsonl");
  if (!j) throw std::runtime_error("l_block_5_sheets.jsonl did not give blocks");
  return *j;
}

inline Expected<HexMesh> mesh_of(const JournalBlocks& j, const HexMeshOptions& options) {
  return generate_hex_mesh(j.model().mesh, j.model().geometry, *j.projector, j.blocks(), options);
}
inline Expected<HexMesh> mesh_of(const PlaneBlocks& p, const HexMeshOptions& options) {
  return generate_hex_mesh(p.cube.mesh, p.cube.geometry, *p.projector, p.blocks, options);
}

inline double bounding_diagonal(const std::vector<Vec3>& points) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : points)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  return norm(hi - lo);
}

// Smallest distance between two distinct points (sort by x, compare within a window).
inline double min_point_distance(std::vector<Vec3> points) {
  std::sort(points.begin(), points.end());
  double best = 1e300;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size() && points[j][0] - points[i][0] < best; ++j)
      best = std::min(best, norm(points[j] - points[i]));
  return best;
}

// Conformity facts: every hex face is used once (then it is exactly one boundary quad, on a
// surface, outward) or twice (interior), never more; boundary quads are sorted by (surface, hex).
inline void expect_conforming(const HexMesh& mesh, const BoundaryProjector& projector, double tolerance) {
  static constexpr std::array<std::array<int, 4>, 6> faces = {
      {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};
  std::map<std::array<std::uint32_t, 4>, int> uses;
  for (const auto& h : mesh.hexes)
    for (const auto& f : faces) {
      std::array<std::uint32_t, 4> key{h[f[0]], h[f[1]], h[f[2]], h[f[3]]};
      std::sort(key.begin(), key.end());
      ++uses[key];
    }
  std::size_t once = 0;
  for (const auto& [key, n] : uses) {
    EXPECT_LE(n, 2);
    once += n == 1;
  }
  EXPECT_EQ(once, mesh.boundary.size());
  for (std::size_t i = 0; i < mesh.boundary.size(); ++i) {
    const BoundaryQuad& q = mesh.boundary[i];
    auto key = q.nodes;
    std::sort(key.begin(), key.end());
    ASSERT_TRUE(uses.count(key));
    EXPECT_EQ(uses[key], 1);
    if (i > 0)
      EXPECT_LE(std::make_pair(mesh.boundary[i - 1].surface.value, mesh.boundary[i - 1].hex),
                std::make_pair(q.surface.value, q.hex));
    Vec3 centre{0, 0, 0}, hex_centre{0, 0, 0};
    for (std::uint32_t v : q.nodes) {
      centre = centre + 0.25 * mesh.points[v];
      EXPECT_LT(projector.project_on_surface(q.surface, mesh.points[v]).distance, tolerance);
    }
    for (std::uint32_t v : mesh.hexes[q.hex]) hex_centre = hex_centre + 0.125 * mesh.points[v];
    const Vec3 normal = cross(mesh.points[q.nodes[1]] - mesh.points[q.nodes[0]], mesh.points[q.nodes[3]] - mesh.points[q.nodes[0]]);
    EXPECT_GT(dot(normal, centre - hex_centre), 0) << "boundary quad " << i << " points inwards";
  }
}

}  // namespace dualblock::testing
