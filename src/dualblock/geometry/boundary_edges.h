#pragma once
// BoundaryEdges: the edges of the boundary triangles of a TetMesh with their incident boundary
// faces, in CSR form. Shared by the algorithms that walk the boundary surface (feature detection,
// topology building, feature tagging, checks).
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "dualblock/core/ids.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct BoundaryEdges {
  // #BE by 2, lower vertex id first, sorted lexicographically (so numbering is deterministic).
  std::vector<std::array<VertexId, 2>> edges;
  // CSR: faces of edge i are faces[offsets[i] .. offsets[i+1]), ascending face id.
  // A manifold boundary edge has 2 faces; a non-manifold one has 4, 6, ...
  std::vector<std::uint32_t> offsets;
  std::vector<BoundaryFaceId> faces;
  // #BF by 3: boundary edge index of the face edge (v[i], v[(i+1)%3]) of boundary_face_vertices.
  std::vector<std::array<std::uint32_t, 3>> face_edges;

  std::size_t size() const { return edges.size(); }
  std::span<const BoundaryFaceId> edge_faces(std::size_t e) const {
    return {faces.data() + offsets[e], faces.data() + offsets[e + 1]};
  }
  // Index of the boundary edge joining a and b, if any. Cost: O(log #BE).
  std::optional<std::size_t> find(VertexId a, VertexId b) const;
};

// Cost: O(#BF log #BF) time, O(#BF) memory.
BoundaryEdges build_boundary_edges(const TetMesh& mesh);

}  // namespace dualblock
