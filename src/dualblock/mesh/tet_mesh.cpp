#include "dualblock/mesh/tet_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include <fmt/format.h>

#include "dualblock/mesh/tet_shape.h"

namespace dualblock {

namespace {

constexpr std::uint32_t kInvalid = std::numeric_limits<std::uint32_t>::max();

std::string tet_text(std::size_t t, const std::array<std::uint32_t, 4>& v) {
  return fmt::format("tet {} (vertices {} {} {} {})", t, v[0], v[1], v[2], v[3]);
}

void sort3(std::uint32_t& a, std::uint32_t& b, std::uint32_t& c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
}

// Bucketing by the lowest vertex (a counting sort) leaves only tiny per-vertex sorts, so
// adjacency costs O(#T) plus small sorts and works for any 32-bit vertex ids.
std::vector<std::uint32_t> prefix_offsets(const std::vector<std::uint32_t>& counts) {
  std::vector<std::uint32_t> offsets(counts.size() + 1, 0);
  for (std::size_t i = 0; i < counts.size(); ++i) offsets[i + 1] = offsets[i] + counts[i];
  return offsets;
}

struct FaceRecord {
  std::uint32_t b, c;  // the two higher vertices of the sorted face
  std::uint32_t slot;  // 4 * tet + local face (unique, so sorting is deterministic)
  friend bool operator<(const FaceRecord& x, const FaceRecord& y) {
    if (x.b != y.b) return x.b < y.b;
    if (x.c != y.c) return x.c < y.c;
    return x.slot < y.slot;
  }
};

// Insertion sort wins on the typical bucket sizes (tens of entries).
template <class T>
void small_sort(T* first, T* last) {
  if (last - first > 32) {
    std::sort(first, last);
    return;
  }
  for (T* i = first + 1; i < last; ++i) {
    T x = *i;
    T* j = i;
    while (j > first && x < *(j - 1)) {
      *j = *(j - 1);
      --j;
    }
    *j = x;
  }
}

// Phases 1-3: finite coordinates, some tets, indices in range, no repeated vertex in a tet.
Status check_input(const std::vector<Vec3>& points, const std::vector<std::array<std::uint32_t, 4>>& tets) {
  const std::size_t nv = points.size();
  const std::size_t nt = tets.size();
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3& p = points[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      return input_error(fmt::format("point {} has a non-finite coordinate ({}, {}, {})", i, p[0], p[1], p[2]));
  }
  if (nt == 0) return input_error("the mesh has no tets");

  for (std::size_t t = 0; t < nt; ++t) {
    for (std::uint32_t v : tets[t]) {
      if (v >= nv)
        return input_error(fmt::format("{}: vertex index {} is out of range (the mesh has {} vertices)",
                                       tet_text(t, tets[t]), v, nv));
    }
  }

  for (std::size_t t = 0; t < nt; ++t) {
    const auto& v = tets[t];
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (v[i] == v[j])
          return input_error(fmt::format("tet {} repeats vertex {} (vertices {} {} {} {})", t, v[i], v[0], v[1],
                                         v[2], v[3]));
  }
  return Ok{};
}

std::array<double, 6> bounding_box_of(const std::vector<Vec3>& points) {
  std::array<double, 6> bbox = {0, 0, 0, 0, 0, 0};
  if (!points.empty()) {
    bbox = {points[0][0], points[0][1], points[0][2], points[0][0], points[0][1], points[0][2]};
    for (const Vec3& p : points)
      for (int k = 0; k < 3; ++k) {
        bbox[k] = std::min(bbox[k], p[k]);
        bbox[k + 3] = std::max(bbox[k + 3], p[k]);
      }
  }
  return bbox;
}

// Phase 4: degenerate and negative tets, flat relative to their own edges (tet_shape.h), whatever
// the part's size or the mesh size. Flips the negative ones when asked; returns the total volume.
Expected<double> check_shapes(const std::vector<Vec3>& points, std::vector<std::array<std::uint32_t, 4>>& tets,
                              const TetMeshBuildOptions& options, std::size_t& flipped_tets) {
  double total_volume = 0;
  for (std::size_t t = 0; t < tets.size(); ++t) {
    auto& v = tets[t];
    const double vol = signed_tet_volume(points[v[0]], points[v[1]], points[v[2]], points[v[3]]);
    const double shape = tet_shape(points[v[0]], points[v[1]], points[v[2]], points[v[3]]);
    if (shape <= options.flat_shape) {
      const Vec3 c = 0.25 * (points[v[0]] + points[v[1]] + points[v[2]] + points[v[3]]);
      return input_error(fmt::format("tet {} has zero volume relative to its edges (shape {:.3g}, 1 for a regular tet; "
                                     "volume {:.3g}) at ({:.6g}, {:.6g}, {:.6g}), vertices {} {} {} {}",
                                     t, shape, vol, c[0], c[1], c[2], v[0], v[1], v[2], v[3]));
    }
    if (vol < 0) {
      if (!options.fix_orientation)
        return input_error(fmt::format("{} is negatively oriented (volume {})", tet_text(t, v), vol));
      std::swap(v[2], v[3]);
      ++flipped_tets;
    }
    total_volume += std::abs(vol);
  }
  return total_volume;
}

// Phase 5: faces, bucketed by lowest vertex, buckets sorted by (b, c, slot); equal keys are the same
// face. `scratch` holds 4 * #T FaceRecords; `counts` has #V entries. tv: #T by 4.
Status build_face_adjacency(const std::uint32_t* tv, std::size_t nt, std::size_t nv, std::byte* scratch,
                            std::vector<std::uint32_t>& counts, std::vector<std::uint32_t>& neighbours,
                            std::vector<std::int8_t>& neighbour_face) {
  auto face_key = [tv](std::size_t s, std::uint32_t& a, std::uint32_t& b, std::uint32_t& c) {
    const std::uint32_t* v = tv + 4 * (s / 4);
    const auto& f = kLocalFaceVertices[s % 4];
    a = v[f[0]], b = v[f[1]], c = v[f[2]];
    sort3(a, b, c);
  };
  std::fill(counts.begin(), counts.end(), 0);
  for (std::size_t s = 0; s < 4 * nt; ++s) {
    std::uint32_t a, b, c;
    face_key(s, a, b, c);
    ++counts[a];
  }
  const std::vector<std::uint32_t> offsets = prefix_offsets(counts);
  auto* faces = reinterpret_cast<FaceRecord*>(scratch);
  std::copy(offsets.begin(), offsets.end() - 1, counts.begin());  // reuse as fill cursors
  for (std::size_t s = 0; s < 4 * nt; ++s) {
    std::uint32_t a, b, c;
    face_key(s, a, b, c);
    faces[counts[a]++] = {b, c, static_cast<std::uint32_t>(s)};
  }

  neighbours.assign(4 * nt, kInvalid);
  neighbour_face.assign(4 * nt, -1);

  // The first problem of each kind in face order; duplicates are reported before sharing.
  std::string duplicate_error, sharing_error;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> group;  // (opposite vertex, tet) in large groups
  for (std::size_t a = 0; a < nv; ++a) {
    FaceRecord* first = faces + offsets[a];
    FaceRecord* last = faces + offsets[a + 1];
    small_sort(first, last);
    for (FaceRecord* g = first; g < last;) {
      FaceRecord* e = g + 1;
      while (e < last && e->b == g->b && e->c == g->c) ++e;
      const std::size_t k = static_cast<std::size_t>(e - g);
      if (k == 2) {
        const std::uint32_t x = g[0].slot, y = g[1].slot;
        if (tv[x] == tv[y]) {  // same face and same opposite vertex: the same tet twice
          if (duplicate_error.empty())
            duplicate_error = fmt::format("tet {} duplicates tet {} (same vertices)", y / 4, x / 4);
        } else {
          neighbours[x] = y / 4;
          neighbour_face[x] = static_cast<std::int8_t>(y % 4);
          neighbours[y] = x / 4;
          neighbour_face[y] = static_cast<std::int8_t>(x % 4);
        }
      } else if (k > 2) {
        if (duplicate_error.empty()) {
          group.clear();
          for (FaceRecord* r = g; r < e; ++r) group.emplace_back(tv[r->slot], r->slot / 4);
          std::sort(group.begin(), group.end());
          for (std::size_t i = 1; i < group.size() && duplicate_error.empty(); ++i)
            if (group[i].first == group[i - 1].first)
              duplicate_error = fmt::format("tet {} duplicates tet {} (same vertices)", group[i].second,
                                            group[i - 1].second);
        }
        if (sharing_error.empty()) {
          std::string list;
          for (FaceRecord* r = g; r < e; ++r) list += fmt::format("{}{}", r == g ? "" : ", ", r->slot / 4);
          sharing_error = fmt::format("face ({}, {}, {}) is shared by {} tets ({}): the mesh is not manifold", a,
                                      g->b, g->c, k, list);
        }
      }
      g = e;
    }
  }
  if (!duplicate_error.empty()) return input_error(std::move(duplicate_error));
  if (!sharing_error.empty()) return input_error(std::move(sharing_error));
  return Ok{};
}

// Phase 6: edges, bucketed by lower vertex, buckets sorted by (higher vertex, 6 * tet + local edge).
// Edge ids follow (lower, higher) order, each edge's tets come out ascending, and record r of the
// sorted order is entry r of edge_tets. `scratch` holds 6 * #T u64; `counts` has #V entries.
void build_edges(const std::uint32_t* tv, std::size_t nt, std::size_t nv, std::byte* scratch,
                 std::vector<std::uint32_t>& counts, std::vector<std::uint32_t>& edge_vertices,
                 std::vector<std::uint32_t>& edge_tets_offsets, std::vector<TetId>& edge_tets,
                 std::vector<std::uint32_t>& tet_edges) {
  std::fill(counts.begin(), counts.end(), 0);
  for (std::size_t t = 0; t < nt; ++t)
    for (const auto& le : kLocalEdgeVertices) ++counts[std::min(tv[4 * t + le[0]], tv[4 * t + le[1]])];
  const std::vector<std::uint32_t> offsets = prefix_offsets(counts);
  std::copy(offsets.begin(), offsets.end() - 1, counts.begin());
  auto* records = reinterpret_cast<std::uint64_t*>(scratch);
  for (std::size_t t = 0; t < nt; ++t)
    for (int j = 0; j < 6; ++j) {
      const std::uint32_t p = tv[4 * t + kLocalEdgeVertices[j][0]], q = tv[4 * t + kLocalEdgeVertices[j][1]];
      records[counts[std::min(p, q)]++] = (std::uint64_t{std::max(p, q)} << 32) | (6 * t + j);
    }

  // Sort and count first so the edge arrays are allocated once, at their final size.
  std::size_t ne = 0;
  for (std::size_t a = 0; a < nv; ++a) {
    std::uint64_t* first = records + offsets[a];
    std::uint64_t* last = records + offsets[a + 1];
    small_sort(first, last);
    for (std::uint64_t* r = first; r < last; ++r) ne += r == first || (*r >> 32) != (*(r - 1) >> 32);
  }
  edge_vertices.resize(2 * ne);
  edge_tets_offsets.resize(ne + 1);
  edge_tets.resize(6 * nt);
  tet_edges.resize(6 * nt);
  std::size_t e = 0;
  for (std::size_t a = 0; a < nv; ++a)
    for (std::size_t r = offsets[a]; r < offsets[a + 1]; ++r) {
      const auto b = static_cast<std::uint32_t>(records[r] >> 32);
      const auto slot = static_cast<std::uint32_t>(records[r] & 0xffffffffu);
      if (r == offsets[a] || b != static_cast<std::uint32_t>(records[r - 1] >> 32)) {
        edge_vertices[2 * e] = static_cast<std::uint32_t>(a);
        edge_vertices[2 * e + 1] = b;
        edge_tets_offsets[e] = static_cast<std::uint32_t>(r);
        ++e;
      }
      tet_edges[slot] = static_cast<std::uint32_t>(e - 1);
      edge_tets[r] = TetId(slot / 6);
    }
  edge_tets_offsets[ne] = static_cast<std::uint32_t>(6 * nt);
}

// Phase 7: vertex -> tets and vertex -> edges (CSR), filled in id order so each list is sorted.
void build_vertex_adjacency(const std::uint32_t* tv, std::size_t nt, std::vector<std::uint32_t>& counts,
                            const std::vector<std::uint32_t>& edge_vertices,
                            std::vector<std::uint32_t>& vertex_tets_offsets, std::vector<TetId>& vertex_tets,
                            std::vector<std::uint32_t>& vertex_edges_offsets, std::vector<EdgeId>& vertex_edges) {
  std::fill(counts.begin(), counts.end(), 0);
  for (std::size_t s = 0; s < 4 * nt; ++s) ++counts[tv[s]];
  vertex_tets_offsets = prefix_offsets(counts);
  std::copy(vertex_tets_offsets.begin(), vertex_tets_offsets.end() - 1, counts.begin());
  vertex_tets.resize(4 * nt);
  for (std::size_t s = 0; s < 4 * nt; ++s) vertex_tets[counts[tv[s]]++] = TetId(static_cast<std::uint32_t>(s / 4));

  const std::size_t ne = edge_vertices.size() / 2;
  std::fill(counts.begin(), counts.end(), 0);
  for (std::uint32_t v : edge_vertices) ++counts[v];
  vertex_edges_offsets = prefix_offsets(counts);
  std::copy(vertex_edges_offsets.begin(), vertex_edges_offsets.end() - 1, counts.begin());
  vertex_edges.resize(2 * ne);
  for (std::size_t e = 0; e < ne; ++e)
    for (int k = 0; k < 2; ++k)
      vertex_edges[counts[edge_vertices[2 * e + k]]++] = EdgeId(static_cast<std::uint32_t>(e));
}

// Phase 8: boundary faces in (tet, local face) order, and which vertices lie on them.
void build_boundary_faces(const std::uint32_t* tv, std::size_t nt, std::size_t nv,
                          const std::vector<std::uint32_t>& neighbours, std::vector<std::uint32_t>& face_vertices,
                          std::vector<std::uint32_t>& face_tet, std::vector<std::int8_t>& face_local,
                          std::vector<std::uint8_t>& is_boundary_vertex) {
  is_boundary_vertex.assign(nv, 0);
  const auto nb = static_cast<std::size_t>(std::count(neighbours.begin(), neighbours.end(), kInvalid));
  face_vertices.reserve(3 * nb);
  face_tet.reserve(nb);
  face_local.reserve(nb);
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 4; ++i) {
      if (neighbours[4 * t + i] != kInvalid) continue;
      for (int k : kLocalFaceVertices[i]) {
        face_vertices.push_back(tv[4 * t + k]);
        is_boundary_vertex[tv[4 * t + k]] = 1;
      }
      face_tet.push_back(static_cast<std::uint32_t>(t));
      face_local.push_back(static_cast<std::int8_t>(i));
    }
}

// Unreferenced vertices stay (ids are the caller's) but are worth a warning.
void warn_unreferenced(const std::vector<std::uint32_t>& vertex_tets_offsets, TetMeshBuildResult& result) {
  const std::size_t nv = vertex_tets_offsets.size() - 1;
  std::size_t first_unreferenced = nv;
  for (std::size_t v = 0; v < nv; ++v)
    if (vertex_tets_offsets[v] == vertex_tets_offsets[v + 1]) {
      if (result.unreferenced_vertices == 0) first_unreferenced = v;
      ++result.unreferenced_vertices;
    }
  if (result.unreferenced_vertices > 0)
    result.warnings.push_back(fmt::format("{} unreferenced {} (the first is vertex {}): kept, but in no tet",
                                          result.unreferenced_vertices,
                                          result.unreferenced_vertices == 1 ? "vertex" : "vertices",
                                          first_unreferenced));
}

}  // namespace

Expected<TetMeshBuildResult> build_tet_mesh(std::vector<Vec3> points, std::vector<std::array<std::uint32_t, 4>> tets,
                                            const TetMeshBuildOptions& options) {
  const std::size_t nv = points.size();
  const std::size_t nt = tets.size();

  // Ids are 32-bit with the max value reserved as invalid; 6 * #T must fit for the edge slots.
  if (nv >= kInvalid) return input_error(fmt::format("the mesh has too many vertices ({})", nv));
  if (nt >= kInvalid / 6) return input_error(fmt::format("the mesh has too many tets ({})", nt));
  if (Status checked = check_input(points, tets); !checked) return checked.error();

  TetMeshBuildResult result;
  TetMesh& m = result.mesh;
  const std::array<double, 6> bbox = bounding_box_of(points);
  const Expected<double> total_volume = check_shapes(points, tets, options, result.flipped_tets);
  if (!total_volume) return total_volume.error();

  m.tet_vertices_.resize(4 * nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 4; ++i) m.tet_vertices_[4 * t + i] = tets[t][i];
  tets.clear();
  tets.shrink_to_fit();
  const std::uint32_t* tv = m.tet_vertices_.data();

  // One uninitialised scratch buffer serves the face and then the edge records: touching fresh
  // memory (page faults) is a large part of the cost. 4 * 12 bytes == 6 * 8 bytes per tet.
  static_assert(sizeof(FaceRecord) == 12 && 4 * sizeof(FaceRecord) == 6 * sizeof(std::uint64_t));
  std::unique_ptr<std::byte[]> scratch(new std::byte[6 * nt * sizeof(std::uint64_t)]);
  std::vector<std::uint32_t> counts(nv);
  if (Status faces = build_face_adjacency(tv, nt, nv, scratch.get(), counts, m.tet_neighbours_, m.tet_neighbour_face_);
      !faces)
    return faces.error();
  build_edges(tv, nt, nv, scratch.get(), counts, m.edge_vertices_, m.edge_tets_offsets_, m.edge_tets_, m.tet_edges_);
  scratch.reset();
  build_vertex_adjacency(tv, nt, counts, m.edge_vertices_, m.vertex_tets_offsets_, m.vertex_tets_,
                         m.vertex_edges_offsets_, m.vertex_edges_);
  build_boundary_faces(tv, nt, nv, m.tet_neighbours_, m.boundary_face_vertices_, m.boundary_face_tet_,
                       m.boundary_face_local_, m.is_boundary_vertex_);
  warn_unreferenced(m.vertex_tets_offsets_, result);

  m.points_ = std::move(points);
  m.bbox_ = bbox;
  m.total_volume_ = *total_volume;
  return result;
}

std::array<VertexId, 4> TetMesh::tet_vertices(TetId t) const {
  const std::uint32_t* v = tet_vertices_.data() + 4 * t.index();
  return {VertexId(v[0]), VertexId(v[1]), VertexId(v[2]), VertexId(v[3])};
}

int TetMesh::tet_neighbour_face(TetId t, int local) const { return tet_neighbour_face_[4 * t.index() + local]; }

std::array<VertexId, 3> TetMesh::tet_face_vertices(TetId t, int local) const {
  const auto& f = kLocalFaceVertices[local];
  return {tet_vertex(t, f[0]), tet_vertex(t, f[1]), tet_vertex(t, f[2])};
}

double TetMesh::tet_volume(TetId t) const {
  const std::uint32_t* v = tet_vertices_.data() + 4 * t.index();
  return signed_tet_volume(points_[v[0]], points_[v[1]], points_[v[2]], points_[v[3]]);
}

Vec3 TetMesh::tet_centroid(TetId t) const {
  const std::uint32_t* v = tet_vertices_.data() + 4 * t.index();
  return 0.25 * (points_[v[0]] + points_[v[1]] + points_[v[2]] + points_[v[3]]);
}

std::span<const TetId> TetMesh::edge_tets(EdgeId e) const {
  const std::uint32_t b = edge_tets_offsets_[e.index()], end = edge_tets_offsets_[e.index() + 1];
  return {edge_tets_.data() + b, end - b};
}

std::optional<EdgeId> TetMesh::find_edge(VertexId a, VertexId b) const {
  for (EdgeId e : vertex_edges(a)) {
    const std::uint32_t* ev = edge_vertices_.data() + 2 * e.index();
    if ((ev[0] == a.value && ev[1] == b.value) || (ev[0] == b.value && ev[1] == a.value)) return e;
  }
  return std::nullopt;
}

std::span<const TetId> TetMesh::vertex_tets(VertexId v) const {
  const std::uint32_t b = vertex_tets_offsets_[v.index()], end = vertex_tets_offsets_[v.index() + 1];
  return {vertex_tets_.data() + b, end - b};
}

std::span<const EdgeId> TetMesh::vertex_edges(VertexId v) const {
  const std::uint32_t b = vertex_edges_offsets_[v.index()], end = vertex_edges_offsets_[v.index() + 1];
  return {vertex_edges_.data() + b, end - b};
}

std::array<VertexId, 3> TetMesh::boundary_face_vertices(BoundaryFaceId f) const {
  const std::uint32_t* v = boundary_face_vertices_.data() + 3 * f.index();
  return {VertexId(v[0]), VertexId(v[1]), VertexId(v[2])};
}

BoundaryFaceId TetMesh::boundary_face_of(TetId t, int local) const {
  if (tet_neighbours_[4 * t.index() + local] != kInvalid) return BoundaryFaceId::invalid();
  // Boundary faces are sorted by (tet, local), so a tet's faces are one short run.
  auto it = std::lower_bound(boundary_face_tet_.begin(), boundary_face_tet_.end(), t.value);
  for (; it != boundary_face_tet_.end() && *it == t.value; ++it) {
    const auto f = static_cast<std::size_t>(it - boundary_face_tet_.begin());
    if (boundary_face_local_[f] == local) return BoundaryFaceId(static_cast<std::uint32_t>(f));
  }
  return BoundaryFaceId::invalid();
}

Vec3 TetMesh::boundary_face_normal(BoundaryFaceId f) const {
  const std::uint32_t* v = boundary_face_vertices_.data() + 3 * f.index();
  return normalized(cross(points_[v[1]] - points_[v[0]], points_[v[2]] - points_[v[0]]));
}

double TetMesh::boundary_face_area(BoundaryFaceId f) const {
  const std::uint32_t* v = boundary_face_vertices_.data() + 3 * f.index();
  return 0.5 * norm(cross(points_[v[1]] - points_[v[0]], points_[v[2]] - points_[v[0]]));
}

std::array<double, 6> TetMesh::bounding_box() const { return bbox_; }

double TetMesh::total_volume() const { return total_volume_; }

std::array<double, 4> barycentric(const TetMesh& mesh, TetId t, const Vec3& p) {
  std::array<Vec3, 4> x;
  for (int i = 0; i < 4; ++i) x[i] = mesh.point(mesh.tet_vertex(t, i));
  const double vol = signed_tet_volume(x[0], x[1], x[2], x[3]);
  std::array<double, 4> w{};
  for (int i = 0; i < 4; ++i) {
    auto y = x;
    y[i] = p;
    w[i] = signed_tet_volume(y[0], y[1], y[2], y[3]) / vol;
  }
  return w;
}

double min_barycentric(const TetMesh& mesh, TetId t, const Vec3& p) {
  const auto w = barycentric(mesh, t, p);
  return *std::min_element(w.begin(), w.end());
}

std::array<double, 4> interpolation_weights(const TetMesh& mesh, TetId t, const Vec3& p) {
  auto w = barycentric(mesh, t, p);
  double sum = 0;
  for (double& wi : w) {
    wi = std::isfinite(wi) ? std::max(0.0, wi) : 0.0;
    sum += wi;
  }
  for (double& wi : w) wi = sum > 0 ? wi / sum : 0.25;
  return w;
}

}  // namespace dualblock
