#pragma once
// Hex mesh export: one entry point choosing the format from the file's extension.
//   .vtu   VTK XML UnstructuredGrid, appended raw binary (ParaView)     io/vtu_writer.h
//   .msh   gmsh 4.1 ASCII, an entity and a physical group per block and per surface  io/msh_writer.h
//   .mesh  MEDIT ASCII (MeshVersionFormatted 2)                         io/medit_hex_writer.h
//   .cgns  CGNS/HDF5, a structured zone per block with 1-to-1 connections  io/cgns_writer.h
//   .exo   Exodus II (netCDF), an element block per block, side sets per surface, node sets per curve  io/exodus_writer.h
#include <filesystem>
#include <string>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// What an export reads; nothing is owned. Only `mesh` is required.
struct HexMeshExport {
  const HexMesh* mesh = nullptr;
  // Per hex (#hexes): the scaled Jacobian, written as VTU cell data. Null: the array is absent
  // (the writers do not compute quality). Written by .vtu and .exo; ignored by the other formats.
  const std::vector<double>* scaled_jacobian = nullptr;
  // Names the surfaces by their source_tag (.msh physical names, CGNS families). Null: by index.
  const GeometryModel* geometry = nullptr;
};

// Writes `data` to `path` in the format of its extension (case-insensitive), atomically: on
// error no file is left at `path`. Errors name the path: an unknown extension (listing the known
// ones), an unwritable path, or a mesh whose arrays disagree (see check_hex_mesh).
Status export_hex_mesh(const std::filesystem::path& path, const HexMeshExport& data);

// The extensions export_hex_mesh knows, with the dot: {".vtu", ".msh", ".mesh", ".cgns", ".exo"}.
const std::vector<std::string>& hex_export_extensions();

// Shared by the writers. O(#hexes + #quads + block nodes).
// Checks that the arrays of `mesh` agree: hex_block per hex, node indices below #points,
// point_on empty or per point, blocks' node counts from their cells, quads' hexes and nodes.
// Errors name `path`.
Status check_hex_mesh(const std::filesystem::path& path, const HexMesh& mesh);

// "surface_<source_tag>" when `geometry` knows the surface and its tag is >= 0, else
// "surface_<index>"; "surface_unassigned" for an invalid id.
std::string hex_surface_name(SurfaceId surface, const GeometryModel* geometry);

}  // namespace dualblock
