// Boundary sheets (paper section 6.1): a sheet picked on a boundary face with the surface normal,
// kept in the layer of tets along that surface and the smooth surfaces joined to it.
#include <unordered_set>

#include <fmt/format.h>

#include "dualblock/sheets/sheet_engine.h"

namespace dualblock {
namespace sheet_detail {

bool BoundaryLayer::vertex_in(const TetMesh&, VertexId v) const {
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

}  // namespace sheet_detail

Expected<DualSheet> trace_boundary_sheet(const TetMesh& mesh, const GeometryModel& geometry, const FrameField& field,
                                         const SingularityGraph& singularities, BoundaryFaceId face,
                                         const SheetOptions& options) {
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

  // The layer: surfaces joined through smooth and seam curves; then every curve bounding one of them.
  sheet_detail::BoundaryLayer layer;
  layer.geometry = &geometry;
  layer.surfaces.assign(geometry.surfaces.size(), 0);
  layer.curves.assign(geometry.curves.size(), 0);
  std::vector<std::uint32_t> queue{surface.value};
  layer.surfaces[surface.index()] = 1;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for (CurveId c : geometry.surfaces[queue[i]].curves) {
      if (!c.valid() || c.index() >= geometry.curves.size()) continue;
      const GeomCurve& curve = geometry.curves[c.index()];
      layer.curves[c.index()] = 1;
      if (curve.kind == CurveKind::sharp) continue;
      for (SurfaceId s : curve.surfaces) {
        if (s.valid() && s.index() < geometry.surfaces.size() && !layer.surfaces[s.index()]) {
          layer.surfaces[s.index()] = 1;
          queue.push_back(s.value);
        }
      }
    }
  }

  // The face's tet, or (when all its vertices lie on the layer's surfaces, e.g. in a corner) the first
  // regular tet in breadth-first order over face neighbours inside the layer that the sheet crosses.
  TetId first = start;
  {
    auto crossed = [&](TetId t) {
      int in = 0;
      for (int i = 0; i < 4; ++i) in += layer.vertex_in(mesh, mesh.tet_vertex(t, i));
      return in > 0 && in < 4 && singularities.tet_class[t.index()] == TetSingularity::regular;
    };
    if (!crossed(start)) {
      first = TetId();
      std::vector<TetId> bfs{start};
      std::unordered_set<std::uint32_t> seen{start.value};
      for (std::size_t i = 0; i < bfs.size() && !first.valid(); ++i) {
        for (int f = 0; f < 4; ++f) {
          const TetId nb = mesh.tet_neighbour(bfs[i], f);
          if (!nb.valid() || !layer.contains(mesh, nb) || !seen.insert(nb.value).second) continue;
          if (crossed(nb)) {
            first = nb;
            break;
          }
          bfs.push_back(nb);
        }
      }
      if (!first.valid())
        return input_error(fmt::format("boundary face {}: no tet of its layer has vertices off the surface", face.value));
    }
  }
  sheet_detail::StartSpec spec;
  spec.tet = first;
  spec.point = mesh.tet_centroid(first);
  spec.at_centre = true;
  spec.direction = normal;
  spec.kind = SheetKind::boundary;
  spec.layer = &layer;
  return sheet_detail::run_trace(mesh, field, singularities, options, spec);
}

}  // namespace dualblock
