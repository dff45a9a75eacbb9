// Plane sheets: the level set of a plane through the part (see trace_plane_sheet in dual_sheet.h).
#include <cmath>
#include <string>
#include <unordered_set>
#include <vector>

#include <fmt/format.h>

#include "dualblock/sheets/sheet_engine.h"

namespace dualblock {
namespace {
std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p[0], p[1], p[2]); }
}  // namespace

Expected<DualSheet> trace_plane_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                      const TetLocator& locator, const Vec3& point, const Vec3& normal,
                                      const SheetOptions& options) {
  if (!(std::isfinite(point[0]) && std::isfinite(point[1]) && std::isfinite(point[2])))
    return input_error(fmt::format("picked point {} is not finite", point_text(point)));
  if (!(norm(normal) > 0) || !std::isfinite(norm(normal))) return input_error("the plane's normal must be a nonzero vector");
  if (!locator.inside(point)) {
    const TetId n = locator.locate(point);
    return input_error(fmt::format("picked point {} is outside the mesh (nearest tet {})", point_text(point),
                                   n.valid() ? static_cast<long>(n.value) : -1L));
  }
  const Vec3 n = (1.0 / norm(normal)) * normal;
  // The level set: vertices below the plane are the "layer" side; offset 0.
  sheet_detail::BoundaryLayer level;
  level.distance.resize(mesh.num_vertices());
  for (std::uint32_t v = 0; v < mesh.num_vertices(); ++v) level.distance[v] = dot(mesh.point(VertexId(v)) - point, n);
  level.offset = 0;

  // The tet holding the point, or (the point on a face or vertex of the mesh, all four vertices on one
  // side) the first crossed tet in breadth-first order from it.
  auto crossed = [&](TetId t) {
    int in = 0;
    for (int i = 0; i < 4; ++i) in += level.vertex_in(mesh, mesh.tet_vertex(t, i));
    return in > 0 && in < 4;
  };
  TetId start = locator.locate(point);
  if (!crossed(start)) {
    std::vector<TetId> bfs{start};
    std::unordered_set<std::uint32_t> seen{start.value};
    TetId found;
    for (std::size_t i = 0; i < bfs.size() && !found.valid() && i < 64; ++i)
      for (int f = 0; f < 4 && !found.valid(); ++f) {
        const TetId nb = mesh.tet_neighbour(bfs[i], f);
        if (!nb.valid() || !seen.insert(nb.value).second) continue;
        if (crossed(nb)) found = nb;
        bfs.push_back(nb);
      }
    if (!found.valid()) return input_error(fmt::format("no tet near {} is crossed by the plane", point_text(point)));
    start = found;
  }
  if (Status s = sheet_detail::check_trace_inputs(mesh, field, singularities, start, n); !s) return s.error();
  sheet_detail::StartSpec spec;
  spec.tet = start;
  spec.point = point;
  spec.at_centre = false;
  spec.direction = n;
  spec.kind = SheetKind::plane;
  spec.layer = &level;
  DualSheet sheet = sheet_detail::run_trace(mesh, field, singularities, options, spec);
  sheet_detail::orient_by_level_set(mesh, level, sheet);
  sheet.start_normal = n;  // the plane's, not the field axis the engine matched at the start
  return sheet;
}

}  // namespace dualblock
