#pragma once
// Reader for legacy ASCII VTK unstructured grids, as written by GMDS and gmsh.
#include <filesystem>
#include <string>
#include <string_view>

#include "dualblock/core/error.h"
#include "dualblock/io/raw_mesh.h"

namespace dualblock {

// Reads "# vtk DataFile Version k / title / ASCII / DATASET UNSTRUCTURED_GRID".
// - POINTS, CELLS (legacy "count i0 i1 ..." or VTK 5 OFFSETS/CONNECTIVITY), CELL_TYPES: cells of type
//   10 (tetra) become `tets`; the others (quadratic tets included) are counted in ignored_cells.
// - POINT_DATA: SCALARS BND_VERTEX_COLOR / BND_CURVE_COLOR / BND_SURFACE_COLOR -> colors (a missing
//   one is filled with 0); VECTORS FF_X_POS/FF_Y_POS/FF_Z_POS, else quaternion_rep_X/Y/Z -> frame_axes
//   (all three or an error). CELL_DATA: SCALARS sing_tet -> sing_tet, for the kept tets only.
//   Other arrays, FIELD and METADATA blocks are skipped.
// Errors (input_error, "FILE:LINE: what"): missing/unreadable file, binary VTK, wrong keyword,
// truncation, count mismatches, non-numeric values, vertex index out of range. NaN is passed through.
// Never throws. Cost: one pass over the file held in memory.
Expected<RawTetMesh> read_vtk(const std::filesystem::path& path);
// The same on a text in memory, named `name` in messages.
Expected<RawTetMesh> parse_vtk_text(std::string_view text, const std::string& name);

}  // namespace dualblock
