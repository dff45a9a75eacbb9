#pragma once
// Legacy ASCII VTK output, readable by ParaView and by read_vtk.
#include <filesystem>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/core/error.h"
#include "dualblock/dual/dual_structure.h"
#include "dualblock/frame/frame_field.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {

// The tet mesh with, per vertex, the three frame axes as VECTORS FF_X_POS, FF_Y_POS, FF_Z_POS and
// the GMDS boundary colours (BND_VERTEX/CURVE/SURFACE_COLOR: entity index + 1, 0 when not on one);
// per tet, `sing_tet` (1 singular, 0 regular), `singularity_class` (0 regular, 1 line, 2 line end,
// 3 point) and `singular_line` (line index, -1 none). `graph` may be null (cell data omitted).
// Written atomically.
Status write_frame_field_vtk(const std::filesystem::path& path, const TetMesh& mesh, const GeometryModel& geometry,
                             const FrameField& field, const SingularityGraph* graph);

// The singular lines as polylines through their tets' centroids (cell data: line index, valence,
// 3-5 flag) and the singular points as vertices (cell data: point index, boundary flag).
Status write_singularity_graph_vtk(const std::filesystem::path& path, const TetMesh& mesh, const SingularityGraph& graph);

// Display surfaces of sheets (triangles; cell data: sheet id) in one file. Written atomically.
struct SheetSurfaceRef {
  std::uint32_t id = 0;
  const DualSheet* sheet = nullptr;
};
Status write_sheets_vtk(const std::filesystem::path& path, const std::vector<SheetSurfaceRef>& sheets);

// The tet mesh coloured by dual zone: cell data `zone` (zone index, -1 for tets in a sheet) and
// `sheet_pieces` (sheet pieces crossing the tet). Written atomically.
Status write_zones_vtk(const std::filesystem::path& path, const TetMesh& mesh, const DualStructure& dual);

// The blocks as linear hexahedra on their primal nodes: cell data `block` (index), `dual_node`
// and `min_corner_jacobian`. Written atomically.
Status write_blocks_vtk(const std::filesystem::path& path, const BlockStructure& blocks);

}  // namespace dualblock
