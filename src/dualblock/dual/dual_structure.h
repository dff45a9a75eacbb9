#pragma once
// The dual structure (paper section 4): sheet membership per tet, dual zones, their classification
// and the singularities they hold.
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/core/ids.h"
#include "dualblock/core/vec3.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {

// A sheet as the dual structure sees it: the session's id and the traced sheet.
struct SheetRef {
  std::uint32_t id = 0;
  const DualSheet* sheet = nullptr;
};

// One sheet piece crossing a tet.
struct SheetMembership {
  std::uint32_t sheet = 0;  // SheetRef::id
  std::uint32_t piece = 0;
  friend bool operator==(const SheetMembership&, const SheetMembership&) = default;
  friend auto operator<=>(const SheetMembership&, const SheetMembership&) = default;
};

struct DualZone {
  std::vector<TetId> tets;            // sorted; the tets crossed by no sheet (none in a layer one tet thick)
  std::vector<VertexId> vertices;     // sorted; the mesh vertices of the region
  std::uint8_t dim = 3;               // lowest dimension of the geometric entities its vertices lie on
  std::vector<std::uint32_t> entities;  // ids of the entities of that dimension (sorted)
  std::vector<GeomVertexId> corners;  // geometric corner vertices among its vertices (sorted)
  std::vector<CurveId> sharp_curves;  // sharp curves its vertices lie on (sorted)
  std::vector<std::uint32_t> bounding_sheets;  // SheetRef ids of the sheets cutting an edge at its vertices (sorted)
  std::vector<std::uint32_t> points;  // singular points held (index into SingularityGraph::points)
  std::vector<std::uint32_t> lines;   // singular lines crossing it (index into SingularityGraph::lines)
  Vec3 centre{};                      // volume-weighted centroid of its tets
  Vec3 inside{};                      // centroid of the zone tet nearest `centre`: a point inside it
  bool boundary() const { return dim < 3; }
};

// Where three sheet pieces meet: a cluster of edge-adjacent tets crossed by the same three pieces.
struct DualNode {
  std::array<SheetMembership, 3> label;  // sorted
  std::vector<TetId> tets;               // sorted
  Vec3 centre{};                         // mean of its tets' centroids
};

struct DualStructure {
  // Per tet, the sheet pieces crossing it (CSR: membership_offsets has #T+1 entries).
  std::vector<std::uint32_t> membership_offsets;
  std::vector<SheetMembership> memberships;
  std::vector<ZoneId> tet_zone;     // #T; invalid for tets in a sheet
  std::vector<ZoneId> vertex_zone;  // #V; invalid for a vertex boxed in by sheets
  std::vector<DualZone> zones;
  std::vector<DualNode> nodes;  // sorted by (label, smallest tet)

  std::size_t pieces_in(TetId t) const { return membership_offsets[t.index() + 1] - membership_offsets[t.index()]; }
};

// Zones are the regions of the part that no sheet separates: the connected sets of tets crossed by
// no sheet, through shared edges (Algorithm 3), joined where their vertices are linked by mesh
// edges no sheet cuts, plus the regions of >= 4 vertices holding no uncut tet (a layer one tet
// thick between a boundary sheet and its surface). Zones with tets come first, by smallest tet.
// Cost: O(#T + #E + total sheet size).
DualStructure build_dual_structure(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                                   const std::vector<SheetRef>& sheets);

}  // namespace dualblock
