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

void build_zones(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                 DualStructure& dual) {
  const std::size_t nt = mesh.num_tets();
  dual.tet_zone.assign(nt, UINT32_MAX);
  std::vector<TetId> queue;
  for (std::uint32_t seed = 0; seed < nt; ++seed) {
    if (dual.tet_zone[seed] != UINT32_MAX || dual.pieces_in(TetId(seed)) != 0) continue;
    const auto zone_id = static_cast<std::uint32_t>(dual.zones.size());
    DualZone zone;
    queue.assign(1, TetId(seed));
    dual.tet_zone[seed] = zone_id;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const TetId t = queue[head];
      zone.tets.push_back(t);
      for_each_edge_neighbour(mesh, t, [&](TetId u) {
        if (dual.tet_zone[u.index()] != UINT32_MAX || dual.pieces_in(u) != 0) return;
        dual.tet_zone[u.index()] = zone_id;
        queue.push_back(u);
      });
    }
    std::sort(zone.tets.begin(), zone.tets.end());
    dual.zones.push_back(std::move(zone));
  }

  const bool classified = geometry.vertex_classification.size() == mesh.num_vertices();
  for (std::size_t z = 0; z < dual.zones.size(); ++z) {
    DualZone& zone = dual.zones[z];
    std::vector<VertexId> vertices;
    vertices.reserve(zone.tets.size() * 4);
    double volume = 0;
    Vec3 weighted{0, 0, 0};
    for (TetId t : zone.tets) {
      for (VertexId v : mesh.tet_vertices(t)) vertices.push_back(v);
      const double vol = mesh.tet_volume(t);
      volume += vol;
      weighted = weighted + vol * mesh.tet_centroid(t);
      for (int f = 0; f < 4; ++f) {
        const TetId n = mesh.tet_neighbour(t, f);
        if (!n.valid()) continue;
        for (std::uint32_t k = dual.membership_offsets[n.index()]; k < dual.membership_offsets[n.index() + 1]; ++k)
          zone.bounding_sheets.push_back(dual.memberships[k].sheet);
      }
      if (t.index() < singularities.tet_point.size() && singularities.tet_point[t.index()] != UINT32_MAX)
        zone.points.push_back(singularities.tet_point[t.index()]);
      if (t.index() < singularities.tet_line.size() && singularities.tet_line[t.index()] != UINT32_MAX)
        zone.lines.push_back(singularities.tet_line[t.index()]);
    }
    sort_unique(vertices);
    sort_unique(zone.bounding_sheets);
    sort_unique(zone.points);
    sort_unique(zone.lines);
    zone.centre = volume > 0 ? (1.0 / volume) * weighted : mesh.tet_centroid(zone.tets.front());
    double best = std::numeric_limits<double>::infinity();
    for (TetId t : zone.tets) {
      const double d = norm(mesh.tet_centroid(t) - zone.centre);
      if (d < best) best = d, zone.inside = mesh.tet_centroid(t);
    }
    zone.dim = 3;
    if (!classified) continue;
    for (VertexId v : vertices) {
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
  std::vector<std::uint32_t> mark(nt, UINT32_MAX);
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
    for (TetId t : tets) mark[t.index()] = UINT32_MAX;
  }
}

}  // namespace

DualStructure build_dual_structure(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                                   const std::vector<SheetRef>& sheets) {
  DualStructure dual;
  build_memberships(mesh, sheets, dual);
  build_zones(mesh, geometry, singularities, dual);
  build_nodes(mesh, dual);
  return dual;
}

}  // namespace dualblock
