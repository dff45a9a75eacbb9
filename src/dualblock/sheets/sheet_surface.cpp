// The display surface of a sheet: one point per edge cut, 1 or 2 triangles per tet piece.
// Neighbouring pieces share the cuts of their common face, so the surface is watertight there.
#include "dualblock/sheets/sheet_engine.h"

namespace dualblock::sheet_detail {

void build_display_surface(const TetMesh& mesh, const std::vector<std::uint8_t>& piece_signs, DualSheet& sheet) {
  sheet.surface_points.clear();
  sheet.surface_triangles.clear();
  sheet.surface_points.reserve(sheet.cuts.size());
  for (const EdgeCut& c : sheet.cuts) sheet.surface_points.push_back(c.point);
  sheet.surface_triangles.reserve(2 * sheet.pieces.size());
  for (std::size_t i = 0; i < sheet.pieces.size(); ++i) {
    const SheetTetPiece& p = sheet.pieces[i];
    const std::uint8_t signs = piece_signs[i];
    // Cut point of each local edge.
    std::array<std::uint32_t, 6> at{kNone, kNone, kNone, kNone, kNone, kNone};
    for (int k = 0; k < p.num_cuts; ++k) {
      const EdgeId e = sheet.cuts[p.cuts[k]].edge;
      for (int le = 0; le < 6; ++le)
        if (mesh.tet_edge(p.tet, le) == e) at[le] = p.cuts[k];
    }
    std::array<int, 4> le{};
    const int n = polygon_cycle(signs, le);
    if (n == 3) {
      const std::array<std::uint32_t, 3> tri{at[le[0]], at[le[1]], at[le[2]]};
      if (tri[0] == kNone || tri[1] == kNone || tri[2] == kNone) continue;
      sheet.surface_triangles.push_back(tri);
    } else if (n == 4) {
      std::array<std::uint32_t, 4> quad{at[le[0]], at[le[1]], at[le[2]], at[le[3]]};
      if (quad[0] == kNone || quad[1] == kNone || quad[2] == kNone || quad[3] == kNone) continue;
      std::array<Vec3, 4> x;
      for (int k = 0; k < 4; ++k) x[k] = sheet.surface_points[quad[k]];
      // Orientation: the cycle's area vector against the direction from the negative to the positive side.
      Vec3 area{};
      for (int k = 1; k + 1 < 4; ++k) area = area + cross(x[k] - x[0], x[k + 1] - x[0]);
      Vec3 side{};  // two positive and two negative vertices: from the negative pair to the positive one
      for (int k = 0; k < 4; ++k) {
        const Vec3& pk = mesh.point(mesh.tet_vertex(p.tet, k));
        side = ((signs >> k) & 1) ? side + pk : side - pk;
      }
      if (dot(area, side) < 0) {
        std::swap(quad[1], quad[3]);
        std::swap(x[1], x[3]);
      }
      const Vec3 d02 = x[2] - x[0], d13 = x[3] - x[1];
      if (dot(d02, d02) <= dot(d13, d13)) {
        sheet.surface_triangles.push_back({quad[0], quad[1], quad[2]});
        sheet.surface_triangles.push_back({quad[0], quad[2], quad[3]});
      } else {
        sheet.surface_triangles.push_back({quad[1], quad[2], quad[3]});
        sheet.surface_triangles.push_back({quad[1], quad[3], quad[0]});
      }
    }
  }
}

}  // namespace dualblock::sheet_detail
