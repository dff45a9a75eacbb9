// Plane sheets: the level set of a plane through the part (see trace_plane_sheet in dual_sheet.h).
#include <cmath>

#include <fmt/format.h>

#include "dualblock/sheets/sheet_engine.h"

namespace dualblock {

Expected<DualSheet> trace_plane_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                      const TetLocator& locator, const Vec3& point, const Vec3& normal,
                                      const SheetOptions& options) {
  if (!(norm(normal) > 0) || !std::isfinite(norm(normal))) return input_error("the plane's normal must be a nonzero vector");
  const Expected<TetId> located = sheet_detail::locate_pick(locator, point);
  if (!located) return located.error();
  const Vec3 n = (1.0 / norm(normal)) * normal;
  // The level set: vertices below the plane are the "layer" side; offset 0.
  sheet_detail::BoundaryLayer level;
  level.distance.resize(mesh.num_vertices());
  for (std::uint32_t v = 0; v < mesh.num_vertices(); ++v) level.distance[v] = dot(mesh.point(VertexId(v)) - point, n);
  level.offset = 0;
  // The point's tet, or (the point on a face or vertex of the mesh, or in a singular tet) the nearest
  // regular tet the plane crosses.
  const TetId start = sheet_detail::first_crossed_tet(mesh, level, singularities, *located);
  if (!start.valid())
    return input_error(fmt::format("no regular tet near {} is crossed by the plane", sheet_detail::fmt_point(point)));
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
