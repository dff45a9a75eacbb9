// Boundary sheets (paper section 6.1): a sheet picked on a boundary face with the surface normal,
// kept in the layer of tets along that surface and the smooth surfaces joined to it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_set>

#include <fmt/format.h>

#include "dualblock/geometry/aabb_tree.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/sheets/sheet_engine.h"

namespace dualblock {
namespace sheet_detail {

bool BoundaryLayer::vertex_in(const TetMesh&, VertexId v) const { return distance[v.index()] < offset; }

double BoundaryLayer::cut_parameter(VertexId a, VertexId b) const {
  const double da = distance[a.index()], db = distance[b.index()];
  if (!std::isfinite(da) || !std::isfinite(db) || da == db) return 0.5;
  return std::clamp((offset - da) / (db - da), 1e-6, 1 - 1e-6);
}

namespace {

// Approximate distance to the closure (multi-source Dijkstra carrying each vertex's nearest closure
// vertex: an upper bound of the exact distance), within a band of `band` around it. Cost: O(band
// vertices log).
std::vector<double> distance_to_closure(const TetMesh& mesh, const BoundaryLayer& layer, double band) {
  const std::size_t nv = mesh.num_vertices();
  std::vector<double> distance(nv, std::numeric_limits<double>::infinity());
  std::vector<Vec3> source(nv);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (mesh.is_boundary_vertex(VertexId(v)) && layer.on_closure(VertexId(v))) {
      distance[v] = 0;
      source[v] = mesh.point(VertexId(v));
      queue.push({0.0, v});
    }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[v] || d > band) continue;
    for (EdgeId e : mesh.vertex_edges(VertexId(v))) {
      const auto ev = mesh.edge_vertices(e);
      const std::uint32_t u = ev[0].value == v ? ev[1].value : ev[0].value;
      const double du = norm(mesh.point(VertexId(u)) - source[v]);
      if (du < distance[u]) {
        distance[u] = du;
        source[u] = source[v];
        queue.push({du, u});
      }
    }
  }
  return distance;
}

// Exact distance to the layer's surfaces (their boundary triangles, whose closure is the layer's
// closure) for every vertex with a finite `distance`; closure vertices stay at 0. One AABB tree over
// the faces of the layer's surfaces only (the discrete triangles also for CAD models: the level set
// lives on the mesh). Deterministic: the tree's ties go to the smallest face.
void exact_distance_in_band(const TetMesh& mesh, const GeometryModel& geometry, const BoundaryLayer& layer,
                            std::vector<double>& distance) {
  std::vector<BoundaryFaceId> faces;
  for (std::size_t s = 0; s < geometry.surfaces.size(); ++s)
    if (layer.surfaces[s])
      for (BoundaryFaceId f : geometry.surfaces[s].faces)
        if (f.valid() && f.index() < mesh.num_boundary_faces()) faces.push_back(f);
  if (faces.empty()) return;
  std::vector<Aabb> boxes(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (VertexId v : mesh.boundary_face_vertices(faces[i])) boxes[i].extend(mesh.point(v));
  const AabbTree tree(boxes);
  for (std::uint32_t v = 0; v < distance.size(); ++v) {
    if (!std::isfinite(distance[v]) || distance[v] == 0) continue;
    const Vec3 p = mesh.point(VertexId(v));
    const AabbNearest nearest = tree.nearest(p, [&](std::uint32_t i, const Vec3& x) {
      const auto fv = mesh.boundary_face_vertices(faces[i]);
      const Vec3 q = closest_point_on_triangle(x, mesh.point(fv[0]), mesh.point(fv[1]), mesh.point(fv[2]));
      return std::pair<double, Vec3>{dot(q - x, q - x), q};
    });
    if (nearest.primitive != std::numeric_limits<std::uint32_t>::max())
      distance[v] = std::min(distance[v], std::sqrt(nearest.squared_distance));
  }
}

}  // namespace

bool BoundaryLayer::on_closure(VertexId v) const {
  const Classification& c = geometry->vertex_classification[v.index()];
  if (c.dim == 2) return c.id < surfaces.size() && surfaces[c.id];
  if (c.dim == 1) return c.id < curves.size() && curves[c.id];
  if (c.dim == 0 && c.id < geometry->vertices.size()) {
    for (CurveId k : geometry->vertices[c.id].curves)
      if (k.valid() && k.index() < curves.size() && curves[k.index()]) return true;
  }
  return false;
}

bool BoundaryLayer::contains(const TetMesh& mesh, TetId t) const {
  for (int i = 0; i < 4; ++i)
    if (vertex_in(mesh, mesh.tet_vertex(t, i))) return true;
  return false;
}

// A boundary sheet follows the distance to its surfaces, not the field: around a hole the field's
// axis stays put while the sheet turns. Its normals are made geometric: each cut's from the outer
// end of its edge towards the inner (surface) end, each piece's the normal of its cut polygon, both
// pointing to the surface side, so that sides read from normals agree all around the sheet.
TetId first_crossed_tet(const TetMesh& mesh, const BoundaryLayer& layer, const SingularityGraph& singularities,
                        TetId start) {
  auto crossed = [&](TetId t) {
    int in = 0;
    for (int i = 0; i < 4; ++i) in += layer.vertex_in(mesh, mesh.tet_vertex(t, i));
    return in > 0 && in < 4 && singularities.tet_class[t.index()] == TetSingularity::regular;
  };
  if (crossed(start)) return start;
  std::vector<TetId> bfs{start};
  std::unordered_set<std::uint32_t> seen{start.value};
  for (std::size_t i = 0; i < bfs.size(); ++i)
    for (int f = 0; f < 4; ++f) {
      const TetId nb = mesh.tet_neighbour(bfs[i], f);
      if (!nb.valid() || !layer.contains(mesh, nb) || !seen.insert(nb.value).second) continue;
      if (crossed(nb)) return nb;
      bfs.push_back(nb);
    }
  return TetId();
}

void orient_by_level_set(const TetMesh& mesh, const BoundaryLayer& layer, DualSheet& sheet) {
  for (EdgeCut& c : sheet.cuts) {
    auto [a, b] = mesh.edge_vertices(c.edge);
    if (!layer.vertex_in(mesh, a)) std::swap(a, b);  // a: the surface side
    const Vec3 d = mesh.point(a) - mesh.point(b);
    const double len = norm(d);
    if (len > 0) c.normal = (1.0 / len) * d;
  }
  for (SheetTetPiece& piece : sheet.pieces) {
    std::array<Vec3, 4> p{};
    Vec3 towards_surface{0, 0, 0};
    int n = 0;
    for (std::uint8_t k = 0; k < piece.num_cuts && k < 4; ++k) {
      const EdgeCut& c = sheet.cuts[piece.cuts[k]];
      p[n++] = c.point;
      towards_surface = towards_surface + c.normal;
    }
    if (n < 3) continue;
    // The largest normal of the triangles on p[0] (any order of a quad's cuts).
    Vec3 g = cross(p[1] - p[0], p[2] - p[0]);
    if (n == 4)
      for (const Vec3& h : {cross(p[1] - p[0], p[3] - p[0]), cross(p[2] - p[0], p[3] - p[0])})
        if (norm(h) > norm(g)) g = dot(h, g) >= 0 ? h : -1.0 * h;
    const double len = norm(g);
    if (!(len > 0)) continue;
    g = (1.0 / len) * g;
    piece.normal = dot(g, towards_surface) >= 0 ? g : -1.0 * g;
  }
}

}  // namespace sheet_detail

namespace {

// A singular line running along the surface (across the picked normal; a line ending on the
// surface does not block) must stay wholly on one side: the sheet passes just short of its nearest
// tet vertex, or, when that leaves less than boundary_offset_min_edges, just beyond its farthest one
// (the line then runs inside the layer). Cost: O(#T).
void adjust_offset_to_lines(const TetMesh& mesh, const SingularityGraph& singularities, const Vec3& normal, double h,
                            const SheetOptions& options, sheet_detail::BoundaryLayer& layer) {
  const double reach = 2 * layer.offset;
  double line_near = std::numeric_limits<double>::infinity();
  std::vector<std::uint32_t> close_lines;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    const std::uint32_t line = singularities.tet_line[t];
    if (line == UINT32_MAX || line >= singularities.lines.size() || singularities.lines[line].spurious) continue;
    if (std::abs(dot(singularities.lines[line].direction, normal)) >= std::sqrt(0.5)) continue;
    for (VertexId v : mesh.tet_vertices(TetId(t))) {
      const double d = layer.distance[v.index()];
      if (std::isfinite(d) && d < reach) {
        line_near = std::min(line_near, d);
        close_lines.push_back(line);
      }
    }
  }
  if (std::isfinite(line_near)) {
    const double under = options.boundary_line_clearance * line_near;
    if (under >= options.boundary_offset_min_edges * h) {
      layer.offset = std::min(layer.offset, under);
    } else {
      std::sort(close_lines.begin(), close_lines.end());
      close_lines.erase(std::unique(close_lines.begin(), close_lines.end()), close_lines.end());
      // Only where the line hugs the surface (a tet within reach): farther on, the line may leave
      // the surface, and the sheet must not follow it out.
      double line_far = 0;
      for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
        const std::uint32_t line = singularities.tet_line[t];
        if (line == UINT32_MAX || !std::binary_search(close_lines.begin(), close_lines.end(), line)) continue;
        double near = std::numeric_limits<double>::infinity(), far = 0;
        for (VertexId v : mesh.tet_vertices(TetId(t))) {
          const double d = layer.distance[v.index()];
          near = std::min(near, d);
          if (std::isfinite(d)) far = std::max(far, d);
        }
        if (near < reach) line_far = std::max(line_far, far);
      }
      layer.offset = std::max(layer.offset, line_far + options.boundary_offset_min_edges * h);
    }
  }
}

}  // namespace

Expected<DualSheet> trace_boundary_sheet(const TetMesh& mesh, const GeometryModel& geometry, const FrameField& field,
                                         const SingularityGraph& singularities, BoundaryFaceId face,
                                         const SheetOptions& options, const BoundarySheetChoice& choice) {
  if (!face.valid() || face.index() >= mesh.num_boundary_faces())
    return input_error(fmt::format("boundary face {} does not exist (the mesh has {} boundary faces)",
                                   face.valid() ? static_cast<long>(face.value) : -1L, mesh.num_boundary_faces()));
  if (geometry.face_surface.size() != mesh.num_boundary_faces() ||
      geometry.vertex_classification.size() != mesh.num_vertices())
    return Error{ErrorKind::internal, "geometry does not match the mesh (face surfaces or vertex classification)"};
  const SurfaceId surface = geometry.face_surface[face.index()];
  if (!surface.valid() || surface.index() >= geometry.surfaces.size())
    return input_error(fmt::format("boundary face {} lies on no surface", face.value));
  const TetId start = mesh.boundary_face_tet(face);
  const Vec3 normal = mesh.boundary_face_normal(face);
  if (Status s = sheet_detail::check_trace_inputs(mesh, field, singularities, start, normal); !s) return s.error();
  for (SurfaceId s : choice.surfaces)
    if (!s.valid() || s.index() >= geometry.surfaces.size())
      return input_error(fmt::format("surface {} does not exist (the model has {} surfaces: `info --entities` lists them)",
                                     s.valid() ? static_cast<long>(s.value) : -1L, geometry.surfaces.size()));
  if (choice.offset && !(*choice.offset > 0 && std::isfinite(*choice.offset)))
    return input_error(fmt::format("the offset must be a positive distance, got {}", *choice.offset));

  // The layer: surfaces joined through smooth and seam curves; then every curve bounding one of them.
  sheet_detail::BoundaryLayer layer;
  layer.geometry = &geometry;
  layer.surfaces.assign(geometry.surfaces.size(), 0);
  layer.curves.assign(geometry.curves.size(), 0);
  std::vector<std::uint32_t> queue{surface.value};
  layer.surfaces[surface.index()] = 1;
  for (SurfaceId s : choice.surfaces)
    if (!layer.surfaces[s.index()]) {
      layer.surfaces[s.index()] = 1;
      queue.push_back(s.value);
    }
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for (CurveId c : geometry.surfaces[queue[i]].curves) {
      if (!c.valid() || c.index() >= geometry.curves.size()) continue;
      const GeomCurve& curve = geometry.curves[c.index()];
      layer.curves[c.index()] = 1;
      if (curve.kind == CurveKind::sharp || !choice.follow_smooth) continue;
      for (SurfaceId s : curve.surfaces) {
        if (s.valid() && s.index() < geometry.surfaces.size() && !layer.surfaces[s.index()]) {
          layer.surfaces[s.index()] = 1;
          queue.push_back(s.value);
        }
      }
    }
  }

  // The offset: 1.5 edge lengths (of the picked face), but at most half the distance to the nearest
  // singular line running along the surface (a boundary sheet may not cross it).
  const auto fv = mesh.boundary_face_vertices(face);
  const double h = (norm(mesh.point(fv[0]) - mesh.point(fv[1])) + norm(mesh.point(fv[1]) - mesh.point(fv[2])) +
                    norm(mesh.point(fv[2]) - mesh.point(fv[0]))) / 3;
  layer.offset = choice.offset.value_or(options.boundary_offset_edges * h);
  // The band (approximate distance, an upper bound of the exact one), then the exact distance in it.
  layer.distance = sheet_detail::distance_to_closure(mesh, layer, 4 * layer.offset);
  sheet_detail::exact_distance_in_band(mesh, geometry, layer, layer.distance);
  if (!choice.offset) adjust_offset_to_lines(mesh, singularities, normal, h, options, layer);
  // Only a closing sheet is kept from a try: the tries end at their first stop (the verdict), and the
  // rule's sheet is traced whole again when none closes.
  SheetOptions verdict_options = options;
  verdict_options.end_at_first_stop = true;
  const auto trace_at = [&](double offset, const SheetOptions& trace_options) -> Expected<DualSheet> {
    layer.offset = offset;
    // The face's tet, or (when all its vertices lie on the layer's surfaces, e.g. in a corner) the first
    // regular tet near it that the sheet crosses.
    const TetId first = sheet_detail::first_crossed_tet(mesh, layer, singularities, start);
    if (!first.valid())
      return input_error(fmt::format("boundary face {}: no tet of its layer has vertices off the surface", face.value));
    sheet_detail::StartSpec spec;
    spec.tet = first;
    spec.point = mesh.tet_centroid(first);
    spec.at_centre = true;
    spec.direction = normal;
    spec.kind = SheetKind::boundary;
    spec.layer = &layer;
    DualSheet sheet = sheet_detail::run_trace(mesh, field, singularities, trace_options, spec);
    sheet_detail::orient_by_level_set(mesh, layer, sheet);
    sheet.boundary_offset = offset;
    sheet.boundary_offset_rule = offset;
    return sheet;
  };
  const double rule = layer.offset;
  if (choice.offset) return trace_at(rule, options);
  Expected<DualSheet> sheet = trace_at(rule, verdict_options);
  if (!sheet || sheet->status == SheetStatus::closed) return sheet;  // closed: whole
  // The rule's offset stops (it passed beyond a line that then leaves the surface, or under one that
  // dips towards it): the first of a few offsets up to 3 edge lengths that closes; none closing, the
  // rule's sheet stays (its stops say where). A boundary sheet does not go past a line farther than
  // that from its surface to close.
  for (double edges : options.boundary_offset_tries) {
    const double offset = edges * h;
    if (std::abs(offset - rule) < 0.05 * h || offset > 4 * options.boundary_offset_edges * h) continue;
    Expected<DualSheet> trial = trace_at(offset, verdict_options);
    if (!trial || trial->status != SheetStatus::closed) continue;
    trial->boundary_offset_rule = rule;
    return trial;
  }
  return sheet->partial && !options.end_at_first_stop ? trace_at(rule, options) : sheet;
}

}  // namespace dualblock
