#include "dualblock/geometry/topology_from_labels.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "dualblock/geometry/boundary_edges.h"

namespace dualblock {
namespace {

// Compressed vertex -> items lists, items ascending per vertex.
struct VertexLists {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> items;
  std::span<const std::uint32_t> of(std::size_t v) const {
    return {items.data() + offsets[v], items.data() + offsets[v + 1]};
  }
};

// pairs: (vertex, item), any order; result sorted by vertex then item.
VertexLists make_vertex_lists(std::size_t num_vertices, std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs) {
  std::sort(pairs.begin(), pairs.end());
  VertexLists lists;
  lists.offsets.assign(num_vertices + 1, 0);
  lists.items.reserve(pairs.size());
  for (const auto& [v, item] : pairs) {
    ++lists.offsets[v + 1];
    lists.items.push_back(item);
  }
  for (std::size_t v = 0; v < num_vertices; ++v) lists.offsets[v + 1] += lists.offsets[v];
  return lists;
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[b] = a;  // the smaller id is the root: roots are the smallest member
  }
};

template <class IdT>
void push_unique(std::vector<IdT>& list, IdT id) {
  if (std::find(list.begin(), list.end(), id) == list.end()) list.push_back(id);
}

// Surfaces, one per distinct label, ascending.
void add_surfaces(const std::vector<int>& face_labels, GeometryModel& model) {
  std::vector<int> labels = face_labels;
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  model.surfaces.resize(labels.size());
  for (std::size_t s = 0; s < labels.size(); ++s) model.surfaces[s].source_tag = labels[s];
  model.face_surface.resize(face_labels.size());
  for (std::size_t f = 0; f < face_labels.size(); ++f) {
    const auto s = static_cast<std::uint32_t>(std::lower_bound(labels.begin(), labels.end(), face_labels[f]) - labels.begin());
    model.face_surface[f] = SurfaceId(s);
    model.surfaces[s].faces.push_back(BoundaryFaceId(static_cast<std::uint32_t>(f)));
  }
}

// The boundary edges, the surfaces along each, which are curve edges and the curve edges at each vertex.
struct CurveEdges {
  BoundaryEdges edges;
  std::vector<std::vector<SurfaceId>> edge_surfaces;  // per boundary edge, ascending
  std::vector<std::uint8_t> is_curve_edge;
  VertexLists vertex_curve_edges;
};

CurveEdges find_curve_edges(const TetMesh& mesh, const GeometryModel& model) {
  CurveEdges out;
  out.edges = build_boundary_edges(mesh);
  const std::size_t ne = out.edges.size();
  out.edge_surfaces.resize(ne);
  out.is_curve_edge.assign(ne, 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> vertex_edge_pairs;
  for (std::size_t e = 0; e < ne; ++e) {
    const auto faces = out.edges.edge_faces(e);
    auto& surfaces = out.edge_surfaces[e];
    for (BoundaryFaceId f : faces) surfaces.push_back(model.face_surface[f.index()]);
    std::sort(surfaces.begin(), surfaces.end());
    surfaces.erase(std::unique(surfaces.begin(), surfaces.end()), surfaces.end());
    if (faces.size() != 2 || surfaces.size() > 1) {
      out.is_curve_edge[e] = 1;
      for (VertexId v : out.edges.edges[e]) vertex_edge_pairs.emplace_back(v.value, static_cast<std::uint32_t>(e));
    }
  }
  out.vertex_curve_edges = make_vertex_lists(mesh.num_vertices(), std::move(vertex_edge_pairs));
  return out;
}

VertexLists boundary_faces_of_vertices(const TetMesh& mesh) {
  const std::size_t nf = mesh.num_boundary_faces();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> vertex_face_pairs;
  vertex_face_pairs.reserve(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    for (VertexId v : mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)))) {
      vertex_face_pairs.emplace_back(v.value, static_cast<std::uint32_t>(f));
    }
  }
  return make_vertex_lists(mesh.num_vertices(), std::move(vertex_face_pairs));
}

// Geometric vertices: where the curve edges are not 2, or the surfaces along them change, or (off
// curves) where surfaces touch at a point. Returns the geometric vertex of each mesh vertex.
std::vector<GeomVertexId> add_geometric_vertices(const TetMesh& mesh, const CurveEdges& ce, const VertexLists& vertex_faces,
                                                 GeometryModel& model) {
  const std::size_t nv = mesh.num_vertices();
  std::vector<GeomVertexId> geom_of(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const auto incident = ce.vertex_curve_edges.of(v);
    bool split = false;
    if (incident.size() == 2) {
      split = ce.edge_surfaces[incident[0]] != ce.edge_surfaces[incident[1]];
    } else if (!incident.empty()) {
      split = true;
    } else {
      const auto faces = vertex_faces.of(v);
      for (std::uint32_t f : faces) split = split || model.face_surface[f] != model.face_surface[faces[0]];
    }
    if (!split) continue;
    geom_of[v] = GeomVertexId(static_cast<std::uint32_t>(model.vertices.size()));
    GeomVertex vertex;
    vertex.position = mesh.point(VertexId(static_cast<std::uint32_t>(v)));
    model.vertices.push_back(vertex);
  }
  return geom_of;
}

// The segments of curve c (its edges `chain`), walked from its first end (or the smallest vertex
// of a closed chain) towards its smaller neighbour.
void walk_curve(const CurveEdges& ce, const std::vector<GeomVertexId>& geom_of, const std::vector<CurveId>& edge_curve,
                CurveId c, const std::vector<std::uint32_t>& chain, GeomCurve& curve) {
  const auto is_split = [&](std::uint32_t v) { return geom_of[v].valid(); };
  // Ends: (edge endpoint at a split vertex) occurrences; a chain has 0 or 2 of them.
  std::vector<std::uint32_t> ends;
  std::uint32_t smallest_vertex = ce.edges.edges[chain[0]][0].value;
  for (std::uint32_t e : chain) {
    for (VertexId v : ce.edges.edges[e]) {
      if (is_split(v.value)) ends.push_back(v.value);
      smallest_vertex = std::min(smallest_vertex, v.value);
    }
    for (SurfaceId s : ce.edge_surfaces[e]) push_unique(curve.surfaces, s);
  }
  std::sort(curve.surfaces.begin(), curve.surfaces.end());
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  for (std::uint32_t v : ends) curve.vertices.push_back(geom_of[v]);

  const std::uint32_t start = ends.empty() ? smallest_vertex : ends[0];
  const auto other_end = [&](std::uint32_t e, std::uint32_t v) {
    return ce.edges.edges[e][0].value == v ? ce.edges.edges[e][1].value : ce.edges.edges[e][0].value;
  };
  std::uint32_t edge = 0, best_other = 0;
  bool found = false;
  for (std::uint32_t e : ce.vertex_curve_edges.of(start)) {
    if (edge_curve[e] != c) continue;
    const std::uint32_t o = other_end(e, start);
    if (!found || o < best_other) {
      edge = e;
      best_other = o;
      found = true;
    }
  }
  std::uint32_t current = start;
  for (std::size_t step = 0; step < chain.size(); ++step) {
    const std::uint32_t next_vertex = other_end(edge, current);
    curve.segments.push_back({VertexId(current), VertexId(next_vertex)});
    const std::uint32_t previous_edge = edge;
    current = next_vertex;
    if (is_split(current) || current == start) break;
    for (std::uint32_t e : ce.vertex_curve_edges.of(current)) {
      if (e != previous_edge && edge_curve[e] == c) edge = e;
    }
  }
}

// Curves: curve edges chained across non-split vertices; ascending edge order numbers the curves.
// Returns the curve of each boundary edge (invalid off curves).
std::vector<CurveId> add_curves(const CurveEdges& ce, const std::vector<GeomVertexId>& geom_of, GeometryModel& model) {
  const std::size_t ne = ce.edges.size();
  std::vector<CurveId> edge_curve(ne);
  for (std::size_t e0 = 0; e0 < ne; ++e0) {
    if (!ce.is_curve_edge[e0] || edge_curve[e0].valid()) continue;
    const CurveId c(static_cast<std::uint32_t>(model.curves.size()));
    std::vector<std::uint32_t> stack{static_cast<std::uint32_t>(e0)};
    std::vector<std::uint32_t> chain;
    edge_curve[e0] = c;
    while (!stack.empty()) {
      const std::uint32_t e = stack.back();
      stack.pop_back();
      chain.push_back(e);
      for (VertexId v : ce.edges.edges[e]) {
        if (geom_of[v.index()].valid()) continue;
        for (std::uint32_t next : ce.vertex_curve_edges.of(v.index())) {
          if (edge_curve[next].valid()) continue;
          edge_curve[next] = c;
          stack.push_back(next);
        }
      }
    }
    GeomCurve curve;
    walk_curve(ce, geom_of, edge_curve, c, chain, curve);
    model.curves.push_back(std::move(curve));
  }
  // Adjacency: curves of vertices and surfaces (ascending since curves are visited in order).
  for (std::size_t c = 0; c < model.curves.size(); ++c) {
    const CurveId id(static_cast<std::uint32_t>(c));
    for (GeomVertexId g : model.curves[c].vertices) push_unique(model.vertices[g.index()].curves, id);
    for (SurfaceId s : model.curves[c].surfaces) push_unique(model.surfaces[s.index()].curves, id);
  }
  return edge_curve;
}

// Volumes: edge-connected components of tets, numbered by smallest tet, and their surfaces.
// Returns the volume of each tet.
std::vector<VolumeId> add_volumes(const TetMesh& mesh, GeometryModel& model) {
  const std::size_t nt = mesh.num_tets();
  UnionFind components(nt);
  for (std::size_t e = 0; e < mesh.num_edges(); ++e) {
    const auto tets = mesh.edge_tets(EdgeId(static_cast<std::uint32_t>(e)));
    for (std::size_t i = 1; i < tets.size(); ++i) components.unite(tets[0].value, tets[i].value);
  }
  std::vector<VolumeId> tet_volume(nt);
  std::vector<VolumeId> root_volume(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t root = components.find(static_cast<std::uint32_t>(t));
    if (!root_volume[root].valid()) {
      root_volume[root] = VolumeId(static_cast<std::uint32_t>(model.volumes.size()));
      model.volumes.emplace_back();
    }
    tet_volume[t] = root_volume[root];
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> volume_surface;
  for (std::size_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    const TetId t = mesh.boundary_face_tet(BoundaryFaceId(static_cast<std::uint32_t>(f)));
    volume_surface.emplace_back(tet_volume[t.index()].value, model.face_surface[f].value);
  }
  std::sort(volume_surface.begin(), volume_surface.end());
  volume_surface.erase(std::unique(volume_surface.begin(), volume_surface.end()), volume_surface.end());
  for (const auto& [vol, s] : volume_surface) {
    model.volumes[vol].surfaces.push_back(SurfaceId(s));
    model.surfaces[s].volumes.push_back(VolumeId(vol));
  }
  for (GeomSurface& surface : model.surfaces) std::sort(surface.volumes.begin(), surface.volumes.end());
  return tet_volume;
}

}  // namespace

Expected<GeometryModel> build_topology_from_face_labels(const TetMesh& mesh, const std::vector<int>& face_labels,
                                                        const TopologyOptions& options) {
  const std::size_t nf = mesh.num_boundary_faces();
  const std::size_t nv = mesh.num_vertices();
  if (face_labels.size() != nf) {
    return input_error("face labels: " + std::to_string(face_labels.size()) + " labels for " + std::to_string(nf) +
                       " boundary faces");
  }

  GeometryModel model;
  model.source = options.source;
  add_surfaces(face_labels, model);
  const CurveEdges curve_edges = find_curve_edges(mesh, model);
  const VertexLists vertex_faces = boundary_faces_of_vertices(mesh);
  const std::vector<GeomVertexId> geom_of = add_geometric_vertices(mesh, curve_edges, vertex_faces, model);
  const std::vector<CurveId> edge_curve = add_curves(curve_edges, geom_of, model);
  const std::vector<VolumeId> tet_volume = add_volumes(mesh, model);

  // Classification.
  const VertexLists& vertex_curve_edges = curve_edges.vertex_curve_edges;
  model.vertex_classification.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    Classification& cls = model.vertex_classification[v];
    if (geom_of[v].valid()) {
      cls = {0, geom_of[v].value};
    } else if (!vertex_curve_edges.of(v).empty()) {
      cls = {1, edge_curve[vertex_curve_edges.of(v)[0]].value};
    } else if (!vertex_faces.of(v).empty()) {
      cls = {2, model.face_surface[vertex_faces.of(v)[0]].value};
    } else {
      const auto tets = mesh.vertex_tets(VertexId(static_cast<std::uint32_t>(v)));
      cls = {3, tets.empty() ? 0u : tet_volume[tets[0].index()].value};
    }
  }

  tag_features(mesh, model, options.tagging);
  return model;
}

}  // namespace dualblock
