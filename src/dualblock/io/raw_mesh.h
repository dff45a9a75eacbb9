#pragma once
// RawTetMesh: what a mesh file holds, before validation and adjacency (see build_tet_mesh).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dualblock/core/vec3.h"

namespace dualblock {

// Per-point GMDS boundary colours; 0 means "not on such an entity".
struct VertexColors {
  std::vector<int> vertex;   // BND_VERTEX_COLOR
  std::vector<int> curve;    // BND_CURVE_COLOR
  std::vector<int> surface;  // BND_SURFACE_COLOR
};

struct RawTetMesh {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 4>> tets;  // 0-based vertex indices, file order

  // Boundary triangles with a reference (MEDIT Triangles), 0-based vertex indices.
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<int> triangle_refs;

  std::optional<VertexColors> colors;
  // Per point: the X, Y, Z frame axes as read (not yet orthonormalised).
  std::optional<std::vector<std::array<Vec3, 3>>> frame_axes;
  // Per kept tet (same order as `tets`): the file's singular-tet flag.
  std::optional<std::vector<int>> sing_tet;

  std::size_t ignored_cells = 0;  // non-tet cells skipped (VTK mixed grids)
};

}  // namespace dualblock
