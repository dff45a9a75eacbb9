#pragma once
// Hand-built tet meshes for tests. Every fixture except inverted_tet() is positively oriented.
// Cube vertex numbering: index = x + 2y + 4z for the corners of [0,1]^3.
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock::fixtures {

using TetList = std::vector<std::array<std::uint32_t, 4>>;

struct TetFixture {
  std::vector<Vec3> points;
  TetList tets;
};

inline std::vector<Vec3> unit_cube_corners() {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  return p;
}

// The corner tet of the unit cube at the origin.
inline TetFixture single_tet() { return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}}}; }

// single_tet() with local vertices 2 and 3 swapped: negative volume.
inline TetFixture inverted_tet() { return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 3, 2}}}; }

// Four corner tets around the central tet (0, 3, 5, 6); one diagonal per cube face.
inline TetFixture cube_5_tets() {
  return {unit_cube_corners(), {{0, 3, 6, 5}, {1, 0, 5, 3}, {2, 0, 3, 6}, {4, 0, 6, 5}, {7, 3, 5, 6}}};
}

// Kuhn split: six tets around the main diagonal 0-7, one per axis permutation.
inline TetList kuhn_cube_tets() {
  return {{0, 1, 3, 7}, {0, 1, 7, 5}, {0, 2, 7, 3}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 7, 6}};
}
inline TetFixture cube_6_tets() { return {unit_cube_corners(), kuhn_cube_tets()}; }

// Two tets touching at vertex 0 only (a non-manifold vertex; valid input for build_tet_mesh).
inline TetFixture two_tets_sharing_vertex() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}}, {{0, 1, 2, 3}, {0, 4, 6, 5}}};
}

// Two tets touching along edge 0-1 only (a non-manifold edge; valid input for build_tet_mesh).
inline TetFixture two_tets_sharing_edge() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}, {0, 0, -1}}, {{0, 1, 2, 3}, {0, 1, 4, 5}}};
}

// n^3 cubes of [0,1]^3, six Kuhn tets each (conforming, since every cube uses the same split).
// Vertex (i, j, k) has index i + (n+1) * (j + (n+1) * k). With a nonzero angle the points are
// rotated by `angle` radians about `axis` through the cube centre (orientation is preserved).
inline TetFixture grid_cube(int n, Vec3 axis = {0, 0, 1}, double angle = 0) {
  TetFixture f;
  const std::uint32_t m = static_cast<std::uint32_t>(n) + 1;
  const double h = 1.0 / n;
  f.points.reserve(std::size_t{m} * m * m);
  for (std::uint32_t k = 0; k < m; ++k)
    for (std::uint32_t j = 0; j < m; ++j)
      for (std::uint32_t i = 0; i < m; ++i) f.points.push_back({i * h, j * h, k * h});
  if (angle != 0) {
    // Rodrigues' rotation about the centre.
    const Vec3 u = normalized(axis);
    const Vec3 c = {0.5, 0.5, 0.5};
    const double cs = std::cos(angle), sn = std::sin(angle);
    for (Vec3& p : f.points) {
      const Vec3 r = p - c;
      p = c + cs * r + sn * cross(u, r) + ((1 - cs) * dot(u, r)) * u;
    }
  }
  const TetList local = kuhn_cube_tets();
  f.tets.reserve(6 * std::size_t(n) * n * n);
  for (std::uint32_t k = 0; k < m - 1; ++k)
    for (std::uint32_t j = 0; j < m - 1; ++j)
      for (std::uint32_t i = 0; i < m - 1; ++i) {
        std::array<std::uint32_t, 8> corner;
        for (std::uint32_t b = 0; b < 8; ++b)
          corner[b] = (i + (b & 1)) + m * ((j + ((b >> 1) & 1)) + m * (k + ((b >> 2) & 1)));
        for (const auto& t : local) f.tets.push_back({corner[t[0]], corner[t[1]], corner[t[2]], corner[t[3]]});
      }
  return f;
}

// Builds the mesh, throwing (a test failure) if the input is rejected.
inline TetMesh make_mesh(std::vector<Vec3> points, TetList tets) {
  auto result = build_tet_mesh(std::move(points), std::move(tets));
  if (!result.ok()) throw std::runtime_error("make_mesh: build_tet_mesh failed: " + result.error().message);
  return std::move(result).value().mesh;
}
inline TetMesh make_mesh(TetFixture fixture) { return make_mesh(std::move(fixture.points), std::move(fixture.tets)); }

}  // namespace dualblock::fixtures
