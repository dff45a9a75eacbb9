#pragma once
// VTK XML UnstructuredGrid (.vtu) of a hex mesh, appended raw binary (UInt64 headers, little
// endian), readable by ParaView and VTK.
#include <filesystem>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// Cells: the hexes (VTK_HEXAHEDRON), Int32 connectivity. Cell data: `block` (Int32) and, when
// `scaled_jacobian` is not null (#hexes values), `scaled_jacobian` (Float64). Point data: `dim`
// (UInt8, the classification dimension 0..3) when mesh.point_on is filled.
// The file is built in memory (about 60 bytes per hex) and written atomically. O(#hexes).
Status write_hex_vtu(const std::filesystem::path& path, const HexMesh& mesh,
                     const std::vector<double>* scaled_jacobian);

}  // namespace dualblock
