#include "dualblock/dual/dual_structure.h"

#include <algorithm>
#include <map>

namespace dualblock {

namespace {

template <class T>
void sort_unique(std::vector<T>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

// Calls f(neighbour) for every tet sharing an edge with t (t itself excluded; repeats possible).
template <class F>
void for_each_edge_neighbour(const TetMesh& mesh, TetId t, F&& f) {
  for (int e = 0; e < 6; ++e)
    for (TetId u : mesh.edge_tets(mesh.tet_edge(t, e)))
      if (u != t) f(u);
}

void build_memberships(const TetMesh& mesh, const std::vector<SheetRef>& sheets, DualStructure& dual) {
  const std::size_t nt = mesh.num_tets();
  std::vector<std::uint32_t> count(nt + 1, 0);
  for (const SheetRef& s : sheets)
    for (const SheetTetPiece& p : s.sheet->pieces) ++count[p.tet.index() + 1];
  for (std::size_t t = 0; t < nt; ++t) count[t + 1] += count[t];
  dual.membership_offsets = count;
  dual.memberships.assign(count[nt], SheetMembership{});
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (const SheetRef& s : sheets)
    for (const SheetTetPiece& p : s.sheet->pieces) dual.memberships[fill[p.tet.index()]++] = {s.id, p.piece};
  for (std::size_t t = 0; t < nt; ++t)
    std::sort(dual.memberships.begin() + dual.membership_offsets[t], dual.memberships.begin() + dual.membership_offsets[t + 1]);
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// Zones: the tets in no sheet, edge-connected (Algorithm 3), joined where their vertices are linked
// by mesh edges no sheet cuts. The band of cut tets around a sheet is wider than the sheet: where a
// thin layer (between a boundary sheet and its surface) or a crossing of bands pinches the uncut
// tets apart, or leaves none, the vertices still tell one region of the part minus the sheets.
// A region of at least kMinTetlessZoneVertices vertices without an uncut tet is a zone too (a layer
// one tet thick); fewer is a vertex boxed in where sheets cross, not a region.
constexpr std::size_t kMinTetlessZoneVertices = 4;

void build_zones(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                 const std::vector<SheetRef>& sheets, DualStructure& dual) {
  const std::size_t nt = mesh.num_tets(), nv = mesh.num_vertices();
  std::vector<char> cut(mesh.num_edges(), 0);
  for (const SheetRef& s : sheets)
    for (const EdgeCut& c : s.sheet->cuts) cut[c.edge.index()] = 1;
  std::vector<std::uint32_t> parent(nv);
  for (std::uint32_t v = 0; v < nv; ++v) parent[v] = v;
  for (std::uint32_t e = 0; e < mesh.num_edges(); ++e) {
    if (cut[e]) continue;
    const auto [a, b] = mesh.edge_vertices(EdgeId(e));
    const std::uint32_t ra = find_root(parent, a.index()), rb = find_root(parent, b.index());
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  // Number regions: first those holding uncut tets, by smallest tet; then the tetless ones, by
  // smallest vertex.
  std::vector<ZoneId> zone_of_root(nv);
  dual.tet_zone.assign(nt, ZoneId::invalid());
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (dual.pieces_in(TetId(t)) != 0) continue;
    const std::uint32_t root = find_root(parent, mesh.tet_vertices(TetId(t))[0].index());
    if (!zone_of_root[root].valid()) {
      zone_of_root[root] = ZoneId(static_cast<std::uint32_t>(dual.zones.size()));
      dual.zones.emplace_back();
    }
    dual.tet_zone[t] = zone_of_root[root];
    dual.zones[zone_of_root[root].index()].tets.push_back(TetId(t));
  }
  std::vector<std::uint32_t> region_size(nv, 0);
  for (std::uint32_t v = 0; v < nv; ++v) ++region_size[find_root(parent, v)];
  for (std::uint32_t v = 0; v < nv; ++v) {
    const std::uint32_t root = find_root(parent, v);
    if (zone_of_root[root].valid() || region_size[root] < kMinTetlessZoneVertices) continue;
    zone_of_root[root] = ZoneId(static_cast<std::uint32_t>(dual.zones.size()));
    dual.zones.emplace_back();
  }
  dual.vertex_zone.assign(nv, ZoneId::invalid());
  for (std::uint32_t v = 0; v < nv; ++v) {
    const ZoneId z = zone_of_root[find_root(parent, v)];
    dual.vertex_zone[v] = z;
    if (z.valid()) dual.zones[z.index()].vertices.push_back(VertexId(v));
  }
  // A sheet bounds the zones of the two ends of every edge it cuts.
  for (const SheetRef& s : sheets)
    for (const EdgeCut& c : s.sheet->cuts)
      for (VertexId v : mesh.edge_vertices(c.edge))
        if (const ZoneId z = dual.vertex_zone[v.index()]; z.valid()) dual.zones[z.index()].bounding_sheets.push_back(s.id);

  const bool classified = geometry.vertex_classification.size() == nv;
  for (std::size_t z = 0; z < dual.zones.size(); ++z) {
    DualZone& zone = dual.zones[z];
    double volume = 0;
    Vec3 weighted{0, 0, 0};
    for (TetId t : zone.tets) {
      const double vol = mesh.tet_volume(t);
      volume += vol;
      weighted = weighted + vol * mesh.tet_centroid(t);
      // Spurious features (too small to be the part's, singularity_graph.h) are no zone's lines or points.
      if (singularities.spurious_tet(t)) continue;
      if (t.index() < singularities.tet_point.size() && singularities.tet_point[t.index()] != kInvalidIndex)
        zone.points.push_back(singularities.tet_point[t.index()]);
      if (t.index() < singularities.tet_line.size() && singularities.tet_line[t.index()] != kInvalidIndex)
        zone.lines.push_back(singularities.tet_line[t.index()]);
    }
    sort_unique(zone.bounding_sheets);
    sort_unique(zone.points);
    sort_unique(zone.lines);
    // A thin zone (a layer one or two tets thick: fewer uncut tets than vertices) is its vertices:
    // its few whole tets sit anywhere along it and their centroid says nothing of where it lies.
    if (volume > 0 && zone.tets.size() >= zone.vertices.size()) {
      zone.centre = (1.0 / volume) * weighted;
    } else {
      Vec3 sum{0, 0, 0};
      for (VertexId v : zone.vertices) sum = sum + mesh.point(v);
      zone.centre = (1.0 / static_cast<double>(zone.vertices.size())) * sum;
    }
    double best = std::numeric_limits<double>::infinity();
    for (TetId t : zone.tets) {
      const double d = norm(mesh.tet_centroid(t) - zone.centre);
      if (d < best) best = d, zone.inside = mesh.tet_centroid(t);
    }
    if (zone.tets.empty())
      for (VertexId v : zone.vertices) {
        const double d = norm(mesh.point(v) - zone.centre);
        if (d < best) best = d, zone.inside = mesh.point(v);
      }
    zone.dim = 3;
    if (!classified) continue;
    for (VertexId v : zone.vertices) {
      const Classification c = geometry.vertex_classification[v.index()];
      if (c.dim < zone.dim) {
        zone.dim = c.dim;
        zone.entities.clear();
      }
      if (c.dim == zone.dim) zone.entities.push_back(c.id);
      if (c.dim == 0 && geometry.vertices[c.id].corner) zone.corners.push_back(GeomVertexId(c.id));
      if (c.dim == 1 && geometry.curves[c.id].kind == CurveKind::sharp) zone.sharp_curves.push_back(CurveId(c.id));
      if (c.dim == 0)
        for (CurveId curve : geometry.vertices[c.id].curves)
          if (geometry.curves[curve.index()].kind == CurveKind::sharp) zone.sharp_curves.push_back(curve);
    }
    sort_unique(zone.entities);
    sort_unique(zone.corners);
    sort_unique(zone.sharp_curves);
  }
}

void build_nodes(const TetMesh& mesh, DualStructure& dual) {
  // Each tet crossed by >= 3 pieces of distinct sheets contributes every such triple.
  std::map<std::array<SheetMembership, 3>, std::vector<TetId>> by_label;
  const std::size_t nt = mesh.num_tets();
  for (std::uint32_t t = 0; t < nt; ++t) {
    const std::uint32_t b = dual.membership_offsets[t], e = dual.membership_offsets[t + 1];
    if (e - b < 3) continue;
    for (std::uint32_t i = b; i < e; ++i)
      for (std::uint32_t j = i + 1; j < e; ++j)
        for (std::uint32_t k = j + 1; k < e; ++k) {
          const auto &a = dual.memberships[i], &c = dual.memberships[j], &d = dual.memberships[k];
          if (a.sheet == c.sheet && a.piece == c.piece) continue;
          if (a.sheet == d.sheet && a.piece == d.piece) continue;
          if (c.sheet == d.sheet && c.piece == d.piece) continue;
          by_label[{a, c, d}].push_back(TetId(t));
        }
  }
  // Split each label's tets into edge-connected clusters: two meetings of the same sheets are two nodes.
  std::vector<std::uint32_t> mark(nt, kInvalidIndex);
  for (auto& [label, tets] : by_label) {
    for (TetId t : tets) mark[t.index()] = 0;
    for (TetId seed : tets) {
      if (mark[seed.index()] != 0) continue;
      DualNode node;
      node.label = label;
      std::vector<TetId> queue{seed};
      mark[seed.index()] = 1;
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const TetId t = queue[head];
        node.tets.push_back(t);
        for_each_edge_neighbour(mesh, t, [&](TetId u) {
          if (mark[u.index()] != 0) return;
          mark[u.index()] = 1;
          queue.push_back(u);
        });
      }
      std::sort(node.tets.begin(), node.tets.end());
      Vec3 sum{0, 0, 0};
      for (TetId t : node.tets) sum = sum + mesh.tet_centroid(t);
      node.centre = (1.0 / static_cast<double>(node.tets.size())) * sum;
      dual.nodes.push_back(std::move(node));
    }
    for (TetId t : tets) mark[t.index()] = kInvalidIndex;
  }
}

}  // namespace

DualStructure build_dual_structure(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                                   const std::vector<SheetRef>& sheets) {
  DualStructure dual;
  build_memberships(mesh, sheets, dual);
  build_zones(mesh, geometry, singularities, sheets, dual);
  build_nodes(mesh, dual);
  return dual;
}

}  // namespace dualblock
