#pragma once
// TetMesh: an immutable tetrahedral mesh with flat connectivity arrays and typed ids.
//
// Conventions
// - Every tet is positively oriented: signed_tet_volume(v0,v1,v2,v3) > 0.
// - Local face i of a tet is the face opposite its local vertex i; kLocalFaceVertices[i] lists
//   its local vertices ordered so that the face normal points out of the tet.
// - Local edge j of a tet joins kLocalEdgeVertices[j][0] and [1].
// - Edges are unique, stored with the lower vertex id first; edge -> tets and vertex -> tets are
//   CSR arrays sorted by tet id.
// - Boundary faces are the tet faces without a neighbour, outward oriented, sorted by (tet, local face).
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/core/ids.h"
#include "dualblock/core/vec3.h"

namespace dualblock {

inline constexpr std::array<std::array<int, 3>, 4> kLocalFaceVertices = {{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
inline constexpr std::array<std::array<int, 2>, 6> kLocalEdgeVertices = {{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};

struct TetMeshBuildOptions {
  // Flip negatively oriented tets (swap local vertices 2 and 3) instead of rejecting them.
  bool fix_orientation = true;
  // A tet whose shape (tet_shape.h: 6√2·|V|/l_rms³, 1 when regular) is at most this is flat: an
  // error naming it and where it is. Relative to the tet's own edges, never to the part's size.
  double flat_shape = 1e-10;
};

class TetMesh;

struct TetMeshBuildResult;

// Builds the mesh and all its adjacency. points: #V; tets: #T by 4 vertex indices.
// Errors (value, naming the element): NaN/Inf coordinate, index out of range, repeated vertex in a
// tet, zero-volume tet, duplicate tet, face shared by more than two tets, no tets.
// Cost: O(#T log #T) time, O(#T) memory.
Expected<TetMeshBuildResult> build_tet_mesh(std::vector<Vec3> points, std::vector<std::array<std::uint32_t, 4>> tets,
                                            const TetMeshBuildOptions& options = {});

class TetMesh {
 public:
  TetMesh() = default;

  std::size_t num_vertices() const { return points_.size(); }
  std::size_t num_tets() const { return tet_vertices_.size() / 4; }
  std::size_t num_edges() const { return edge_vertices_.size() / 2; }
  std::size_t num_boundary_faces() const { return boundary_face_vertices_.size() / 3; }
  // Number of distinct triangular faces (interior ones counted once).
  std::size_t num_faces() const { return (4 * num_tets() + num_boundary_faces()) / 2; }

  const std::vector<Vec3>& points() const { return points_; }
  const Vec3& point(VertexId v) const { return points_[v.index()]; }

  VertexId tet_vertex(TetId t, int local) const { return VertexId(tet_vertices_[4 * t.index() + local]); }
  std::array<VertexId, 4> tet_vertices(TetId t) const;
  // Neighbour across local face `local` (opposite local vertex `local`); invalid on the boundary.
  TetId tet_neighbour(TetId t, int local) const { return TetId(tet_neighbours_[4 * t.index() + local]); }
  // Local face index of the shared face as seen from the neighbour; -1 on the boundary.
  int tet_neighbour_face(TetId t, int local) const;
  EdgeId tet_edge(TetId t, int local_edge) const { return EdgeId(tet_edges_[6 * t.index() + local_edge]); }
  // Outward oriented vertices of local face `local` of tet t.
  std::array<VertexId, 3> tet_face_vertices(TetId t, int local) const;
  double tet_volume(TetId t) const;
  Vec3 tet_centroid(TetId t) const;

  std::array<VertexId, 2> edge_vertices(EdgeId e) const {
    return {VertexId(edge_vertices_[2 * e.index()]), VertexId(edge_vertices_[2 * e.index() + 1])};
  }
  std::span<const TetId> edge_tets(EdgeId e) const;
  // The edge joining a and b, if any. Cost: O(degree of a).
  std::optional<EdgeId> find_edge(VertexId a, VertexId b) const;

  std::span<const TetId> vertex_tets(VertexId v) const;
  std::span<const EdgeId> vertex_edges(VertexId v) const;

  // Outward oriented boundary triangle.
  std::array<VertexId, 3> boundary_face_vertices(BoundaryFaceId f) const;
  TetId boundary_face_tet(BoundaryFaceId f) const { return TetId(boundary_face_tet_[f.index()]); }
  int boundary_face_local(BoundaryFaceId f) const { return boundary_face_local_[f.index()]; }
  // Boundary face on local face `local` of t; invalid when that face is interior. Cost: O(log #F).
  BoundaryFaceId boundary_face_of(TetId t, int local) const;
  bool is_boundary_vertex(VertexId v) const { return is_boundary_vertex_[v.index()] != 0; }
  // Unit outward normal and area of a boundary face.
  Vec3 boundary_face_normal(BoundaryFaceId f) const;
  double boundary_face_area(BoundaryFaceId f) const;

  // Axis-aligned bounding box {xmin,ymin,zmin,xmax,ymax,zmax} of all points, and total volume.
  std::array<double, 6> bounding_box() const;
  double total_volume() const;

 private:
  friend Expected<TetMeshBuildResult> build_tet_mesh(std::vector<Vec3>, std::vector<std::array<std::uint32_t, 4>>,
                                                     const TetMeshBuildOptions&);

  std::vector<Vec3> points_;
  std::vector<std::uint32_t> tet_vertices_;    // #T*4
  std::vector<std::uint32_t> tet_neighbours_;  // #T*4, invalid on boundary
  std::vector<std::int8_t> tet_neighbour_face_;  // #T*4, -1 on boundary
  std::vector<std::uint32_t> tet_edges_;       // #T*6
  std::vector<std::uint32_t> edge_vertices_;   // #E*2, lower id first
  std::vector<std::uint32_t> edge_tets_offsets_;  // #E+1
  std::vector<TetId> edge_tets_;
  std::vector<std::uint32_t> vertex_tets_offsets_;  // #V+1
  std::vector<TetId> vertex_tets_;
  std::vector<std::uint32_t> vertex_edges_offsets_;  // #V+1
  std::vector<EdgeId> vertex_edges_;
  std::vector<std::uint32_t> boundary_face_vertices_;  // #BF*3
  std::vector<std::uint32_t> boundary_face_tet_;
  std::vector<std::int8_t> boundary_face_local_;
  std::vector<std::uint8_t> is_boundary_vertex_;
  std::array<double, 6> bbox_{};  // over all points, unreferenced ones included
  double total_volume_ = 0;
};

// Barycentric coordinates of p in tet t (summing to 1; negative outside). O(1).
std::array<double, 4> barycentric(const TetMesh& mesh, TetId t, const Vec3& p);
// Smallest barycentric coordinate of p in tet t: >= 0 inside (or on) the tet. O(1).
double min_barycentric(const TetMesh& mesh, TetId t, const Vec3& p);
// Interpolation weights of p in tet t: the barycentric coordinates clamped at 0 and renormalised
// (a point just outside gets the weights of the nearest part of the tet; all 0.25 if degenerate). O(1).
std::array<double, 4> interpolation_weights(const TetMesh& mesh, TetId t, const Vec3& p);

struct TetMeshBuildResult {
  TetMesh mesh;
  std::size_t flipped_tets = 0;           // negatively oriented tets that were flipped
  std::size_t unreferenced_vertices = 0;  // vertices used by no tet (a warning, kept in the mesh)
  std::vector<std::string> warnings;
};

}  // namespace dualblock
